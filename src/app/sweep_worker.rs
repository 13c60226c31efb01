//! Background sweeps: [`run_sweep`] on a thread of its own (with a small rayon pool, so the
//! live simulation and the UI keep a core), with progress and cancellation.

use gearscope_core::params::Params;
use gearscope_core::sweep::{run_sweep, run_sweep_observed, SweepError, SweepPoint, SweepSpec};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A finished sweep.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    pub spec: SweepSpec,
    pub params: Params,
    pub points: Vec<SweepPoint>,
    pub elapsed_s: f64,
}

#[derive(Debug, Clone)]
pub enum SweepStatus {
    Running { done: usize, total: usize },
    Finished(Arc<SweepOutcome>),
    Cancelled,
    Failed(String),
}

type SharedResult = Arc<Mutex<Option<Result<SweepOutcome, SweepError>>>>;
/// The points finished so far (published after each chunk, for a diagram that fills in).
type SharedPartial = Arc<Mutex<Option<Arc<SweepOutcome>>>>;

/// A sweep running in the background.
pub struct SweepJob {
    progress: Arc<AtomicUsize>,
    cancel: Arc<AtomicBool>,
    result: SharedResult,
    partial: SharedPartial,
    total: usize,
    pub started: Instant,
    handle: Option<std::thread::JoinHandle<()>>,
}

/// Threads a background sweep may use: all cores but one (the UI and the live simulation
/// share the remaining one), at least one.
pub fn sweep_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get().saturating_sub(1))
        .unwrap_or(1)
        .max(1)
}

impl SweepJob {
    pub fn start(params: Params, spec: SweepSpec, threads: usize) -> std::io::Result<SweepJob> {
        let progress = Arc::new(AtomicUsize::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let result: SharedResult = Arc::new(Mutex::new(None));
        let partial: SharedPartial = Arc::new(Mutex::new(None));
        let total = spec.points;
        let (p2, c2, r2, part2) = (
            progress.clone(),
            cancel.clone(),
            result.clone(),
            partial.clone(),
        );
        let handle = std::thread::Builder::new()
            .name("gearscope-sweep".into())
            .spawn(move || {
                super::priority::lower_current_thread();
                let t0 = Instant::now();
                let publish = |points: &[SweepPoint]| {
                    let so_far = Arc::new(SweepOutcome {
                        spec: spec.clone(),
                        params: params.clone(),
                        points: points.to_vec(),
                        elapsed_s: t0.elapsed().as_secs_f64(),
                    });
                    // Swapped under the lock, dropped after it: the UI's try_lock then
                    // hardly ever finds the slot busy.
                    let old = match part2.lock() {
                        Ok(mut g) => g.replace(so_far),
                        Err(p) => p.into_inner().replace(so_far),
                    };
                    drop(old);
                };
                let run = || run_in_chunks(&params, &spec, threads, &c2, &p2, &publish);
                // A panic (a bug) is reported as the sweep's result rather than leaving the UI
                // waiting for a result that never comes.
                let guarded = || {
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run))
                        .unwrap_or_else(|p| Err(SweepError::Internal(panic_message(&*p))))
                };
                let out = match rayon::ThreadPoolBuilder::new()
                    .num_threads(threads.max(1))
                    .thread_name(|i| format!("gearscope-sweep-{i}"))
                    .start_handler(|_| super::priority::lower_current_thread())
                    .build()
                {
                    Ok(pool) => pool.install(guarded),
                    // Without a pool of its own the sweep still runs, on the global one.
                    Err(_) => guarded(),
                };
                let out = out.map(|points| SweepOutcome {
                    spec: spec.clone(),
                    params: params.clone(),
                    points,
                    elapsed_s: t0.elapsed().as_secs_f64(),
                });
                match r2.lock() {
                    Ok(mut g) => *g = Some(out),
                    Err(p) => *p.into_inner() = Some(out),
                }
            })?;
        Ok(SweepJob {
            progress,
            cancel,
            result,
            partial,
            total,
            started: Instant::now(),
            handle: Some(handle),
        })
    }

    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// The points finished so far, once a chunk has finished (never blocks: None while the
    /// slot is busy).
    pub fn partial(&self) -> Option<Arc<SweepOutcome>> {
        self.partial.try_lock().ok().and_then(|g| g.clone())
    }

    /// Points done and in all (reads a counter only: safe to call from anywhere).
    pub fn progress(&self) -> (usize, usize) {
        (
            self.progress.load(Ordering::Relaxed).min(self.total),
            self.total,
        )
    }

    /// Where the sweep stands, taking the result once it is there: call it from one place
    /// (the app's poll), and [`SweepJob::progress`] everywhere else. Never blocks: a busy
    /// result slot reads as still running.
    pub fn take_status(&self) -> SweepStatus {
        let running = SweepStatus::Running {
            done: self.progress.load(Ordering::Relaxed).min(self.total),
            total: self.total,
        };
        let Ok(mut guard) = self.result.try_lock() else {
            return running;
        };
        match guard.take() {
            // Finished without a result: the thread died outside the guarded run.
            None if self.handle.as_ref().is_some_and(|h| h.is_finished()) => {
                SweepStatus::Failed("the sweep thread stopped without a result".into())
            }
            None => running,
            Some(Ok(o)) => SweepStatus::Finished(Arc::new(o)),
            Some(Err(SweepError::Cancelled)) => SweepStatus::Cancelled,
            Some(Err(e)) => SweepStatus::Failed(e.to_string()),
        }
    }
}

impl Drop for SweepJob {
    /// Cancels without waiting: the thread stops at its next chunk, off the UI thread.
    fn drop(&mut self) {
        self.cancel();
        drop(self.handle.take());
    }
}

/// Runs independent points in chunks of one lockstep batch per thread, so that a cancel
/// takes effect within one chunk (run_sweep looks at the flag only between its queues), and
/// hands the points so far to `publish` after each chunk. A chain of continued states runs in
/// one piece and is published after each point.
fn run_in_chunks(
    params: &Params,
    spec: &SweepSpec,
    threads: usize,
    cancel: &AtomicBool,
    progress: &AtomicUsize,
    publish: &dyn Fn(&[SweepPoint]),
) -> Result<Vec<SweepPoint>, SweepError> {
    let tick = || {
        progress.fetch_add(1, Ordering::Relaxed);
    };
    if spec.continue_state || spec.points < 2 {
        // One chain: it hands on each point's state, and is shown point by point.
        return run_sweep_observed(params, spec, Some(cancel), &tick, &mut |pts| publish(pts));
    }
    let values = spec.values();
    let chunk = gearscope_core::solver::BATCH_LANES * threads.max(1);
    let mut out = Vec::with_capacity(values.len());
    for part in values.chunks(chunk) {
        if cancel.load(Ordering::Relaxed) {
            return Err(SweepError::Cancelled);
        }
        let (first, last) = (part[0], part[part.len() - 1]);
        let sub = SweepSpec {
            from: first,
            to: last,
            points: part.len(),
            down: false,
            ..spec.clone()
        };
        let mut pts = run_sweep(params, &sub, Some(cancel), &tick)?;
        // Evenly spaced sub-ranges reproduce the values up to rounding: keep the exact ones.
        for (p, &v) in pts.iter_mut().zip(part) {
            p.value = v;
        }
        out.extend(pts);
        publish(&out);
    }
    Ok(out)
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

    /// Runs a short sweep through `run_in_chunks`: the values of each publication, the
    /// values of the result, and the progress count.
    fn published_runs(spec: SweepSpec, threads: usize) -> (Vec<Vec<f64>>, Vec<f64>, usize) {
        let spec = SweepSpec {
            t_min: 2e-3,
            periods: 1.0,
            ..spec
        };
        let published = Mutex::new(Vec::<Vec<f64>>::new());
        let publish = |pts: &[SweepPoint]| {
            let values = pts.iter().map(|p| p.value).collect();
            published.lock().expect("not poisoned").push(values);
        };
        let (cancel, progress) = (AtomicBool::new(false), AtomicUsize::new(0));
        let params = Params::default_set();
        let out =
            run_in_chunks(&params, &spec, threads, &cancel, &progress, &publish).expect("runs");
        let values = out.iter().map(|p| p.value).collect();
        let published = published.into_inner().expect("not poisoned");
        (published, values, progress.load(Ordering::Relaxed))
    }

    /// A diagram fills in chunk by chunk: each publication extends the last, and the final
    /// result is the last one published.
    #[test]
    fn partial_results_grow_by_chunks_to_the_result() {
        let (published, values, done) =
            published_runs(SweepSpec::omega_default(1000.0, 5000.0, 20), 1);
        let lane = gearscope_core::solver::BATCH_LANES;
        let lens: Vec<usize> = published.iter().map(|v| v.len()).collect();
        assert_eq!(lens, vec![lane, 2 * lane, 20]);
        for w in published.windows(2) {
            assert_eq!(w[1][..w[0].len()], w[0][..]);
        }
        assert_eq!(published.last(), Some(&values));
        assert_eq!(done, 20);
    }

    /// A chain of continued states is shown point by point, and runs in the requested
    /// direction.
    #[test]
    fn a_continued_chain_is_published_point_by_point() {
        let spec = SweepSpec {
            continue_state: true,
            down: true,
            ..SweepSpec::omega_default(1000.0, 3000.0, 4)
        };
        let (published, values, done) = published_runs(spec, 2);
        let lens: Vec<usize> = published.iter().map(|v| v.len()).collect();
        assert_eq!(lens, vec![1, 2, 3, 4]);
        assert!(
            values.windows(2).all(|w| w[0] > w[1]),
            "downward: {values:?}"
        );
        assert_eq!(published.last(), Some(&values));
        assert_eq!(done, 4);
    }

    #[test]
    fn panic_messages_are_kept() {
        let p = std::panic::catch_unwind(|| panic!("boom {}", 7)).expect_err("panics");
        assert_eq!(panic_message(&*p), "boom 7");
        let p = std::panic::catch_unwind(|| std::panic::panic_any(42u8)).expect_err("panics");
        assert_eq!(panic_message(&*p), "a panic without a message");
    }
}
