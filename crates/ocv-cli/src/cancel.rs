//! Ctrl-C: the first press sets a flag that long work polls (it then stops cleanly and
//! keeps what it has); the second quits at once — except while output files are being
//! committed ([`hold`]), which is then finished first, so that a second press never leaves
//! a new EXR beside a stale PNG.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Set while outputs are being written and renamed into place.
static WRITING: AtomicBool = AtomicBool::new(false);

/// Cleared when the commands run inside a program that handles Ctrl-C itself (Python).
static INSTALL: AtomicBool = AtomicBool::new(true);

/// Leaves Ctrl-C to the program that runs the commands: [`on_ctrl_c`] then installs no
/// handler (its flag stays clear; that program stops the work its own way).
pub fn leave_to_caller() {
    INSTALL.store(false, Ordering::SeqCst);
}

/// Installs the handler and returns its flag. `what` says what the first press does.
pub fn on_ctrl_c(what: &'static str) -> Arc<AtomicBool> {
    let cancel = Arc::new(AtomicBool::new(false));
    if !INSTALL.load(Ordering::SeqCst) {
        return cancel;
    }
    let flag = cancel.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            if WRITING.load(Ordering::SeqCst) {
                eprintln!("\nfinishing the output files first (they are written together)");
                return;
            }
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: {what} (Ctrl-C again to quit now)");
    });
    cancel
}

/// While the returned guard lives, a second Ctrl-C waits for it instead of quitting.
pub fn hold() -> impl Drop {
    struct Held;
    impl Drop for Held {
        fn drop(&mut self) {
            WRITING.store(false, Ordering::SeqCst);
        }
    }
    WRITING.store(true, Ordering::SeqCst);
    Held
}
