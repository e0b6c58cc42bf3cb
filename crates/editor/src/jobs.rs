//! Work off the UI thread: a [`Job`] runs one closure on its own thread and is polled between
//! frames, so loading a file or measuring a clip never freezes the window.

use std::sync::mpsc;

/// A closure running on a thread; its result arrives once through [`Job::poll`].
pub struct Job<T> {
    rx: mpsc::Receiver<T>,
    /// Set by [`Job::poll`] when the thread ended without sending.
    lost: std::cell::Cell<bool>,
    /// What the job does, for the status line ("loading builtin:heavy").
    pub label: String,
    pub started: std::time::Instant,
}

impl<T: Send + 'static> Job<T> {
    /// Start `work` on a new thread; `wake` is called when it finishes (to repaint the UI).
    pub fn spawn(
        label: impl Into<String>,
        wake: impl Fn() + Send + 'static,
        work: impl FnOnce() -> T + Send + 'static,
    ) -> Job<T> {
        let (tx, rx) = mpsc::channel();
        let label = label.into();
        std::thread::Builder::new()
            .name(format!("tangent-job: {label}"))
            .spawn(move || {
                let out = work();
                let _ = tx.send(out);
                wake();
            })
            .expect("cannot start a thread");
        Job {
            rx,
            lost: std::cell::Cell::new(false),
            label,
            started: std::time::Instant::now(),
        }
    }

    /// The result, once; `None` while running, and when the thread ended without one (then
    /// [`Job::is_lost`] says so).
    pub fn poll(&self) -> Option<T> {
        match self.rx.try_recv() {
            Ok(v) => Some(v),
            Err(mpsc::TryRecvError::Disconnected) => {
                self.lost.set(true);
                None
            }
            Err(mpsc::TryRecvError::Empty) => None,
        }
    }

    /// The last [`Job::poll`] found the thread gone without a result (it panicked). Never
    /// consumes a result.
    pub fn is_lost(&self) -> bool {
        self.lost.get()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_delivers_its_result_once_and_wakes() {
        let woke = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let w = woke.clone();
        let job = Job::spawn(
            "add",
            move || w.store(true, std::sync::atomic::Ordering::SeqCst),
            || 2 + 2,
        );
        let t0 = std::time::Instant::now();
        let got = loop {
            if let Some(v) = job.poll() {
                break v;
            }
            assert!(t0.elapsed().as_secs() < 10, "job never finished");
            std::thread::sleep(std::time::Duration::from_millis(1));
        };
        assert_eq!(got, 4);
        assert!(job.poll().is_none());
        assert!(woke.load(std::sync::atomic::Ordering::SeqCst));
    }

    #[test]
    fn a_job_that_panics_is_lost_not_pending_forever() {
        let job: Job<u32> = Job::spawn("boom", || {}, || panic!("on purpose"));
        let t0 = std::time::Instant::now();
        while !job.is_lost() {
            assert!(job.poll().is_none());
            assert!(t0.elapsed().as_secs() < 10, "never noticed the panic");
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
    }
}
