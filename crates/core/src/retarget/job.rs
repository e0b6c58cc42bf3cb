//! Work on a thread of its own that reports over a channel and stops when asked: the editor
//! polls it between frames ([`Job::try_recv`]), the CLI and tests wait for it. The solver's
//! ([`super::solver::SolverJob`]) and a long take's windows ([`super::windows::WindowsJob`]) are
//! its two kinds.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};

/// A thread sending events `E`, with a cancel flag it reads; cancelled when dropped.
pub struct Job<E> {
    events: mpsc::Receiver<E>,
    cancel: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl<E: Send + 'static> Job<E> {
    /// Run `work` on a thread named `name`; it sees the job's cancel flag and sends its events.
    /// Returns at once.
    pub fn spawn(
        name: &str,
        work: impl FnOnce(&AtomicBool, &mpsc::Sender<E>) + Send + 'static,
    ) -> std::io::Result<Job<E>> {
        let (tx, rx) = mpsc::channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let flag = cancel.clone();
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || work(&flag, &tx))?;
        Ok(Job {
            events: rx,
            cancel,
            thread: Some(thread),
        })
    }
}

impl<E> Job<E> {
    /// Ask the work to stop (how soon it does is the work's: see its kind).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// The next event, if one is waiting (never blocks).
    pub fn try_recv(&self) -> Option<E> {
        self.events.try_recv().ok()
    }

    /// The thread has ended (after its last event, or without it if it panicked).
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }

    /// Block until the thread ends, seeing every event; then join it.
    pub fn drain(mut self, mut on_event: impl FnMut(E)) {
        for e in self.events.iter() {
            on_event(e);
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl<E> Drop for Job<E> {
    fn drop(&mut self) {
        self.cancel();
    }
}
