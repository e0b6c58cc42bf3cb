//! One long-lived thread that does the latest thing asked of it: the displayed frames are built
//! here. A request not yet started is replaced by a newer one (scrubbing skips the frames it
//! passes over), and the views keep showing the last finished result meanwhile.

use super::jobs::Wake;
use std::sync::mpsc;
use std::sync::{Arc, Condvar, Mutex};

/// What the worker hands back for the request keyed `K`.
#[derive(Debug)]
pub enum Built<K, O> {
    Done(K, O),
    /// The work panicked (a bug); the worker carries on with the next request.
    Failed(K),
}

struct Slot<K, I> {
    next: Option<(K, I)>,
    closed: bool,
}

type Shared<K, I> = Arc<(Mutex<Slot<K, I>>, Condvar)>;

/// The thread and its one-request mailbox; the thread stops when this is dropped.
pub struct LatestWorker<K: Send + 'static, I: Send + 'static, O: Send + 'static> {
    shared: Shared<K, I>,
    results: mpsc::Receiver<Built<K, O>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl<K: Send + 'static, I: Send + 'static, O: Send + 'static> LatestWorker<K, I, O> {
    /// Start the thread `name`, which runs `work` on each request; `wake` is called after
    /// each result is ready.
    pub fn new(name: &str, wake: Wake, work: impl Fn(I) -> O + Send + 'static) -> Self {
        let shared: Shared<K, I> = Arc::new((
            Mutex::new(Slot {
                next: None,
                closed: false,
            }),
            Condvar::new(),
        ));
        let (tx, results) = mpsc::channel();
        let inner = shared.clone();
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || serve(&inner, &tx, &wake, &work))
            .ok();
        LatestWorker {
            shared,
            results,
            thread,
        }
    }

    /// Ask for `input`'s result, replacing a request the worker has not started.
    pub fn request(&self, key: K, input: I) {
        let (lock, ready) = &*self.shared;
        lock.lock().unwrap_or_else(|p| p.into_inner()).next = Some((key, input));
        ready.notify_one();
    }

    /// Results finished since the last call, oldest first.
    pub fn poll(&self) -> Vec<Built<K, O>> {
        self.results.try_iter().collect()
    }

    /// Whether the thread is gone (it could not start): requests then never finish.
    pub fn is_dead(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }
}

fn serve<K, I, O>(
    shared: &Shared<K, I>,
    tx: &mpsc::Sender<Built<K, O>>,
    wake: &Wake,
    work: &impl Fn(I) -> O,
) {
    let (lock, ready) = &**shared;
    loop {
        let (key, input) = {
            let mut slot = lock.lock().unwrap_or_else(|p| p.into_inner());
            loop {
                if slot.closed {
                    return;
                }
                if let Some(next) = slot.next.take() {
                    break next;
                }
                slot = ready.wait(slot).unwrap_or_else(|p| p.into_inner());
            }
        };
        let out = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(input))) {
            Ok(o) => Built::Done(key, o),
            Err(_) => Built::Failed(key),
        };
        if tx.send(out).is_err() {
            return;
        }
        wake();
    }
}

impl<K: Send + 'static, I: Send + 'static, O: Send + 'static> Drop for LatestWorker<K, I, O> {
    fn drop(&mut self) {
        let (lock, ready) = &*self.shared;
        lock.lock().unwrap_or_else(|p| p.into_inner()).closed = true;
        ready.notify_all();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    fn collect<K, O>(w: &LatestWorker<K, u64, O>, n: usize) -> Vec<Built<K, O>>
    where
        K: Send + 'static,
        O: Send + 'static,
    {
        let t0 = Instant::now();
        let mut out = Vec::new();
        while out.len() < n {
            out.extend(w.poll());
            assert!(t0.elapsed() < Duration::from_secs(10), "no result");
            std::thread::sleep(Duration::from_millis(1));
        }
        out
    }

    #[test]
    fn one_thread_serves_every_request_and_skips_the_superseded() {
        let threads = Arc::new(Mutex::new(std::collections::HashSet::new()));
        let seen = threads.clone();
        let (gate_tx, gate) = mpsc::channel::<()>();
        let (started_tx, started) = mpsc::channel::<()>();
        let (gate, started_tx) = (Mutex::new(gate), Mutex::new(started_tx));
        let w = LatestWorker::new("test-worker", crate::jobs::no_wake(), move |x: u64| {
            seen.lock().unwrap().insert(std::thread::current().id());
            if x == 0 {
                // Hold the first request until the others are queued.
                let _ = started_tx.lock().unwrap().send(());
                let _ = gate.lock().unwrap().recv();
            }
            x * 10
        });
        w.request(0u32, 0);
        started.recv_timeout(Duration::from_secs(10)).unwrap();
        // While 0 runs, 1 and 2 arrive: 1 is replaced by 2 before it starts.
        w.request(1, 1);
        w.request(2, 2);
        gate_tx.send(()).unwrap();
        let got: Vec<(u32, u64)> = collect(&w, 2)
            .into_iter()
            .map(|b| match b {
                Built::Done(k, v) => (k, v),
                Built::Failed(k) => panic!("failed {k}"),
            })
            .collect();
        assert_eq!(got, [(0, 0), (2, 20)]);
        for k in 3..10u32 {
            w.request(k, k as u64);
            collect(&w, 1);
        }
        assert_eq!(
            threads.lock().unwrap().len(),
            1,
            "one thread for all requests"
        );
    }

    #[test]
    fn a_panic_fails_that_request_and_the_worker_lives_on() {
        let w = LatestWorker::new("test-worker", crate::jobs::no_wake(), |x: u64| {
            assert!(x != 7, "on purpose");
            x
        });
        w.request("bad", 7);
        assert!(matches!(collect(&w, 1).as_slice(), [Built::Failed("bad")]));
        w.request("good", 8);
        assert!(matches!(
            collect(&w, 1).as_slice(),
            [Built::Done("good", 8)]
        ));
        assert!(!w.is_dead());
    }
}
