//! A guard around third-party parsing: a panic inside it becomes an error that names the file,
//! never a crash. Tangent checks what it knows the `gltf` crate assumes
//! ([`super::gltf_check`]); this catches what it does not know.
//!
//! A panic prints its message from the process's panic hook before it can be caught. Binaries
//! call [`install_quiet_hook`] once, so that a panic inside a guard is not printed (its text
//! goes into the error instead) while every other panic still is.

use std::cell::{Cell, RefCell};
use std::panic::{self, AssertUnwindSafe};

thread_local! {
    /// How many guards this thread is inside.
    static DEPTH: Cell<usize> = const { Cell::new(0) };
    /// The message and place of the last panic caught by a guard on this thread.
    static LAST: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Run `f`; a panic inside it comes back as `Err(message)` (the panic's text and place).
/// `f` must not leave shared state half-changed when it panics: the guards here wrap parsers
/// that build their result from their input alone.
pub fn catch<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    DEPTH.with(|d| d.set(d.get() + 1));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    DEPTH.with(|d| d.set(d.get() - 1));
    result.map_err(|payload| {
        LAST.with(|l| l.borrow_mut().take()).unwrap_or_else(|| {
            payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into())
        })
    })
}

/// Keep panics inside [`catch`] quiet (their message is kept for the error); every other panic
/// goes to the hook that was installed before. Call once, at the start of a binary.
pub fn install_quiet_hook() {
    let previous = panic::take_hook();
    panic::set_hook(Box::new(move |info| {
        if DEPTH.with(|d| d.get()) > 0 {
            let message = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            let at = info
                .location()
                .map(|l| format!(" at {}:{}", l.file(), l.line()))
                .unwrap_or_default();
            LAST.with(|l| *l.borrow_mut() = Some(format!("{message}{at}")));
        } else {
            previous(info);
        }
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_becomes_an_error_and_outside_nothing_changes() {
        install_quiet_hook();
        let e = catch(|| -> u32 { panic!("index out of bounds") }).unwrap_err();
        assert!(e.contains("index out of bounds"), "{e}");
        assert_eq!(catch(|| 7), Ok(7));
        DEPTH.with(|d| assert_eq!(d.get(), 0));
    }
}
