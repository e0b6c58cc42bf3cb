//! Work off the UI thread. [`Jobs`] runs closures on threads of their own, at most one per
//! kind (the state's loading, building perception, measuring, exporting; the window's file
//! dialog has a `Jobs` of its own), and hands every result back through one [`Jobs::poll`], so
//! results are applied in one place and a thread that died is reported the same way whatever
//! it was doing.

use std::sync::mpsc;
use std::sync::Arc;
use std::time::Instant;

/// Called when a job ends, to wake the UI (a repaint); a no-op in tests.
pub type Wake = Arc<dyn Fn() + Send + Sync>;

/// A wake that does nothing (tests poll instead).
pub fn no_wake() -> Wake {
    Arc::new(|| {})
}

/// A job in flight.
pub struct Running<K, T> {
    pub kind: K,
    /// What it does, for the status line ("loading builtin:clap onto builtin:heavy").
    pub label: String,
    pub started: Instant,
    rx: mpsc::Receiver<T>,
}

/// What [`Jobs::poll`] found.
#[derive(Debug)]
pub enum Outcome<K, T> {
    /// The job of this kind delivered its result.
    Done(K, T),
    /// The job of this kind ended without a result (its thread panicked); `label` says what it
    /// was doing.
    Lost(K, String),
}

/// At most one job per kind; a new job of a kind replaces the old one, whose result is then
/// dropped when it comes.
pub struct Jobs<K, T> {
    running: Vec<Running<K, T>>,
    wake: Wake,
}

/// Wakes the UI when dropped: after the result is sent, and also when the work panics, so the
/// UI always polls once more and sees the result or the loss.
struct WakeOnDrop(Wake);

impl Drop for WakeOnDrop {
    fn drop(&mut self) {
        (self.0)();
    }
}

impl<K: Copy + PartialEq, T: Send + 'static> Jobs<K, T> {
    pub fn new(wake: Wake) -> Self {
        Jobs {
            running: Vec::new(),
            wake,
        }
    }

    /// Start `work` on a new thread as the job of `kind`, replacing any job of that kind.
    /// The UI is woken once its result can be polled.
    pub fn start(
        &mut self,
        kind: K,
        label: impl Into<String>,
        work: impl FnOnce() -> T + Send + 'static,
    ) {
        self.forget(kind);
        let (tx, rx) = mpsc::channel();
        let label = label.into();
        let wake = WakeOnDrop(self.wake.clone());
        let spawned = std::thread::Builder::new()
            .name(format!("tangent-job: {label}"))
            .spawn(move || {
                // Locals drop in reverse: the sender goes first, then the wake, so the poll the
                // wake brings sees the result, or (after a panic) the job's end.
                let _wake = wake;
                let tx = tx;
                let _ = tx.send(work());
            });
        // A thread that cannot start is a lost job: `poll` reports it.
        drop(spawned);
        self.running.push(Running {
            kind,
            label,
            started: Instant::now(),
            rx,
        });
    }

    /// Drop the job of `kind`: its result, when it comes, is thrown away.
    pub fn forget(&mut self, kind: K) {
        self.running.retain(|r| r.kind != kind);
    }

    /// The job of `kind`, while it runs.
    pub fn get(&self, kind: K) -> Option<&Running<K, T>> {
        self.running.iter().find(|r| r.kind == kind)
    }

    pub fn is_running(&self, kind: K) -> bool {
        self.get(kind).is_some()
    }

    pub fn is_empty(&self) -> bool {
        self.running.is_empty()
    }

    /// The jobs in flight, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &Running<K, T>> {
        self.running.iter()
    }

    /// Every result that arrived and every job that died, in the order the jobs started;
    /// those jobs are no longer running.
    pub fn poll(&mut self) -> Vec<Outcome<K, T>> {
        let mut out = Vec::new();
        self.running.retain(|r| match r.rx.try_recv() {
            Ok(v) => {
                out.push(Outcome::Done(r.kind, v));
                false
            }
            Err(mpsc::TryRecvError::Disconnected) => {
                out.push(Outcome::Lost(r.kind, r.label.clone()));
                false
            }
            Err(mpsc::TryRecvError::Empty) => true,
        });
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum Kind {
        A,
        B,
    }

    fn counting() -> (Wake, Arc<AtomicUsize>) {
        let n = Arc::new(AtomicUsize::new(0));
        let m = n.clone();
        (
            Arc::new(move || {
                m.fetch_add(1, Ordering::SeqCst);
            }),
            n,
        )
    }

    /// Wait until the wake has been called `n` times.
    fn wait_for(woken: &AtomicUsize, n: usize) {
        let t0 = Instant::now();
        while woken.load(Ordering::SeqCst) < n {
            assert!(t0.elapsed() < Duration::from_secs(10), "never woken");
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    #[test]
    fn once_woken_the_result_is_there_and_comes_once() {
        let (wake, woken) = counting();
        let mut jobs: Jobs<Kind, u32> = Jobs::new(wake);
        jobs.start(Kind::A, "add", || 2 + 2);
        wait_for(&woken, 1);
        // The wake comes after the send: the first poll after it sees the result.
        let got = jobs.poll();
        assert!(
            matches!(got.as_slice(), [Outcome::Done(Kind::A, 4)]),
            "{got:?}"
        );
        assert!(jobs.poll().is_empty());
        assert!(jobs.is_empty());
    }

    #[test]
    fn a_job_that_panics_wakes_and_is_lost_not_pending_forever() {
        let (wake, woken) = counting();
        let mut jobs: Jobs<Kind, u32> = Jobs::new(wake);
        jobs.start(Kind::B, "boom", || panic!("on purpose"));
        wait_for(&woken, 1);
        let got = jobs.poll();
        assert!(
            matches!(got.as_slice(), [Outcome::Lost(Kind::B, label)] if label == "boom"),
            "{got:?}"
        );
    }

    #[test]
    fn a_new_job_of_a_kind_replaces_the_old_and_its_result_is_dropped() {
        let (wake, woken) = counting();
        let mut jobs: Jobs<Kind, u32> = Jobs::new(wake);
        let (go, gate) = mpsc::channel::<()>();
        jobs.start(Kind::A, "slow", move || {
            let _ = gate.recv();
            1
        });
        jobs.start(Kind::A, "fast", || 2);
        jobs.start(Kind::B, "other", || 3);
        assert_eq!(jobs.iter().count(), 2);
        wait_for(&woken, 2);
        let mut got: Vec<u32> = jobs
            .poll()
            .into_iter()
            .map(|o| match o {
                Outcome::Done(_, v) => v,
                Outcome::Lost(_, l) => panic!("lost {l}"),
            })
            .collect();
        got.sort();
        assert_eq!(got, [2, 3]);
        go.send(()).unwrap();
        wait_for(&woken, 3);
        assert!(
            jobs.poll().is_empty(),
            "the replaced job's result is dropped"
        );
    }
}
