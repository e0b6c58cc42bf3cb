//! Temporary files removed when the process is interrupted: [`write_atomic`] registers its
//! temporary file while it exists, and a handler for SIGINT, SIGTERM and SIGHUP
//! ([`install_signal_handlers`], called once by the binary) removes every registered file
//! before the process ends as the signal asks.
//!
//! The handler may only do what is async-signal-safe: it reads atomic pointers to C strings and
//! calls `unlink`. A registered path's C string is never freed (a few bytes per write), so the
//! handler can never read freed memory.
//!
//! [`write_atomic`]: super::output::write_atomic

use std::ffi::{c_char, CString};
use std::path::Path;
use std::ptr::null_mut;
use std::sync::atomic::{AtomicPtr, Ordering};

/// Writes in flight at once that are cleaned up on a signal; more still work, uncleaned.
const SLOTS: usize = 64;

static PENDING: [AtomicPtr<c_char>; SLOTS] = [const { AtomicPtr::new(null_mut()) }; SLOTS];

/// A temporary file removed if a signal ends the process while this lives.
pub struct Pending {
    slot: Option<usize>,
}

impl Pending {
    pub fn new(path: &Path) -> Pending {
        use std::os::unix::ffi::OsStrExt;
        let Ok(c) = CString::new(path.as_os_str().as_bytes()) else {
            return Pending { slot: None };
        };
        let ptr = c.into_raw();
        for (i, s) in PENDING.iter().enumerate() {
            if s.compare_exchange(null_mut(), ptr, Ordering::AcqRel, Ordering::Relaxed)
                .is_ok()
            {
                return Pending { slot: Some(i) };
            }
        }
        // Every slot taken: free it again, this write is not cleaned up on a signal.
        drop(unsafe { CString::from_raw(ptr) });
        Pending { slot: None }
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        if let Some(i) = self.slot {
            // Leaked on purpose (see the module doc).
            PENDING[i].store(null_mut(), Ordering::Release);
        }
    }
}

extern "C" fn on_signal(signal: libc::c_int) {
    for s in &PENDING {
        let p = s.load(Ordering::Acquire);
        if !p.is_null() {
            unsafe {
                libc::unlink(p);
            }
        }
    }
    unsafe {
        libc::signal(signal, libc::SIG_DFL);
        libc::raise(signal);
    }
}

/// Remove registered temporary files on SIGINT, SIGTERM and SIGHUP, then end as the signal
/// would have. A signal the process was started ignoring (`nohup`, a background job's SIGINT)
/// stays ignored.
pub fn install_signal_handlers() {
    for signal in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        unsafe {
            let mut old: libc::sigaction = std::mem::zeroed();
            if libc::sigaction(signal, std::ptr::null(), &mut old) != 0
                || old.sa_sigaction == libc::SIG_IGN
            {
                continue;
            }
            libc::signal(signal, on_signal as *const () as libc::sighandler_t);
        }
    }
}
