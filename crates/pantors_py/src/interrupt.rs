//! Long calls that stop on Ctrl-C. The work runs on a helper thread with the GIL released; the
//! calling thread looks at Python's pending signals every [`SIGNAL_POLL`] and, when a handler
//! raises (KeyboardInterrupt for SIGINT), sets the core's stop flag, waits for the work to give
//! up (within `STOP_CHECK_STEPS` steps) and hands the exception back. A panic on the helper
//! thread becomes a RuntimeError, never a PanicException.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// How often the calling thread looks at Python's signals while the work runs.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// The work's result, and the exception a signal handler raised meanwhile (None if none did).
pub fn run_interruptibly<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<(T, Option<PyErr>)> {
    let stop = AtomicBool::new(false);
    let (joined, signal) = py.detach(|| {
        let (done, finished) = channel::<()>();
        std::thread::scope(|scope| {
            let handle = scope.spawn(|| {
                let out = work(&stop);
                // The receiver waits in this scope, so the send cannot fail.
                let _ = done.send(());
                out
            });
            let mut signal: Option<PyErr> = None;
            loop {
                match finished.recv_timeout(SIGNAL_POLL) {
                    Ok(()) | Err(RecvTimeoutError::Disconnected) => break,
                    Err(RecvTimeoutError::Timeout) => {
                        if signal.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            signal = Some(e);
                            stop.store(true, Ordering::Relaxed);
                        }
                    }
                }
            }
            (handle.join(), signal)
        })
    });
    match joined {
        Ok(out) => Ok((out, signal)),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in the pantors core (please report it): {what}"
            )))
        }
    }
}
