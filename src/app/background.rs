//! One background job of the window (a sweep, a regime map): its work on a thread of its own
//! below the window's priority, inside a small rayon pool (so the live simulation and the UI
//! keep a core), with a cancel flag, a progress counter and a slot `S` that the work publishes
//! to and the window reads without waiting. A panic in the work is handed on as a message.

use super::priority::lower_current_thread;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Instant;

/// What the work of a job holds: its cancel flag, its progress counter and its slot.
pub struct Worker<S> {
    /// Set by the window to stop the work (the work looks at it between its pieces).
    pub cancel: Arc<AtomicBool>,
    /// Pieces done (read by the window for its progress bar).
    pub progress: Arc<AtomicUsize>,
    /// What the work publishes and the window reads.
    pub shared: Arc<S>,
    /// When the job's thread began (before its pool was built).
    pub started: Instant,
}

/// A job running in the background; dropping it cancels it without waiting.
pub struct BackgroundJob<S> {
    cancel: Arc<AtomicBool>,
    progress: Arc<AtomicUsize>,
    total: usize,
    shared: Arc<S>,
    handle: Option<JoinHandle<()>>,
}

impl<S: Send + Sync + 'static> BackgroundJob<S> {
    /// Starts `work` on a thread named `name` of its own, below the window's priority, in a
    /// pool of `threads` threads (`name-0`, … also below it; without a pool of its own the
    /// work still runs, on the global one), and hands its result to `finish` on that thread:
    /// `Err` with the panic's message where the work panicked. `total` pieces of work in all.
    pub fn start<R: Send + 'static>(
        name: &'static str,
        threads: usize,
        total: usize,
        shared: S,
        work: impl FnOnce(&Worker<S>) -> R + Send + 'static,
        finish: impl FnOnce(&Worker<S>, Result<R, String>) + Send + 'static,
    ) -> std::io::Result<BackgroundJob<S>> {
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Arc::new(AtomicUsize::new(0));
        let shared = Arc::new(shared);
        let (c2, p2, s2) = (cancel.clone(), progress.clone(), shared.clone());
        let handle = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                lower_current_thread();
                let worker = Worker {
                    cancel: c2,
                    progress: p2,
                    shared: s2,
                    started: Instant::now(),
                };
                // A panic (a bug) is reported as the job's result rather than leaving the
                // window waiting for a result that never comes.
                let guarded = || {
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&worker)))
                        .map_err(|p| panic_message(&*p))
                };
                let out = match rayon::ThreadPoolBuilder::new()
                    .num_threads(threads.max(1))
                    .thread_name(move |i| format!("{name}-{i}"))
                    .start_handler(|_| lower_current_thread())
                    .build()
                {
                    Ok(pool) => pool.install(guarded),
                    // Without a pool of its own the job still runs, on the global one.
                    Err(_) => guarded(),
                };
                finish(&worker, out);
            })?;
        Ok(BackgroundJob {
            cancel,
            progress,
            total,
            shared,
            handle: Some(handle),
        })
    }
}

impl<S> BackgroundJob<S> {
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Pieces done and in all (reads a counter only: safe to call from anywhere).
    pub fn progress(&self) -> (usize, usize) {
        (
            self.progress.load(Ordering::Relaxed).min(self.total),
            self.total,
        )
    }

    /// The slot the work publishes to.
    pub fn shared(&self) -> &S {
        &self.shared
    }

    /// Whether the thread has ended (with or without a result).
    pub fn is_finished(&self) -> bool {
        self.handle.as_ref().is_some_and(|h| h.is_finished())
    }
}

impl<S> Drop for BackgroundJob<S> {
    /// Cancels without waiting: the work stops at its next piece, off the window's thread.
    fn drop(&mut self) {
        self.cancel();
        drop(self.handle.take());
    }
}

/// The text of a panic payload (a &str or String message, else a placeholder).
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panic_messages_are_kept() {
        let p = std::panic::catch_unwind(|| panic!("boom {}", 7)).expect_err("panics");
        assert_eq!(panic_message(&*p), "boom 7");
        let p = std::panic::catch_unwind(|| std::panic::panic_any(42u8)).expect_err("panics");
        assert_eq!(panic_message(&*p), "a panic without a message");
    }
}
