//! Background sweeps: [`run_sweep`] as a [`BackgroundJob`] (a thread of its own with a small
//! rayon pool, so the live simulation and the UI keep a core), with progress, cancellation and
//! the points so far.

use super::background::BackgroundJob;
use gearscope_core::params::Params;
use gearscope_core::sweep::{run_sweep, run_sweep_observed, SweepError, SweepPoint, SweepSpec};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

pub use super::background::panic_message;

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

/// What a sweep's thread publishes: the points finished so far (after each chunk, for a
/// diagram that fills in) and, at the end, the result. Two slots, so that the window's reads
/// of the one never wait on the other.
struct SweepSlots {
    result: Mutex<Option<Result<SweepOutcome, SweepError>>>,
    partial: Mutex<Option<Arc<SweepOutcome>>>,
}

/// A sweep running in the background.
pub struct SweepJob {
    job: BackgroundJob<SweepSlots>,
    pub started: Instant,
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
        let total = spec.points;
        let slots = SweepSlots {
            result: Mutex::new(None),
            partial: Mutex::new(None),
        };
        // The result's copies (the work keeps its own).
        let (spec_out, params_out) = (spec.clone(), params.clone());
        let job = BackgroundJob::start(
            "gearscope-sweep",
            threads,
            total,
            slots,
            move |w| {
                let publish = |points: &[SweepPoint]| {
                    let so_far = Arc::new(SweepOutcome {
                        spec: spec.clone(),
                        params: params.clone(),
                        points: points.to_vec(),
                        elapsed_s: w.started.elapsed().as_secs_f64(),
                    });
                    // Swapped under the lock, dropped after it: the UI's try_lock then
                    // hardly ever finds the slot busy.
                    let old = match w.shared.partial.lock() {
                        Ok(mut g) => g.replace(so_far),
                        Err(p) => p.into_inner().replace(so_far),
                    };
                    drop(old);
                };
                run_in_chunks(&params, &spec, threads, &w.cancel, &w.progress, &publish)
            },
            move |w, out: Result<Result<Vec<SweepPoint>, SweepError>, String>| {
                // A panic (a bug) is the sweep's result, an internal error.
                let out = out.unwrap_or_else(|m| Err(SweepError::Internal(m)));
                let out = out.map(|points| SweepOutcome {
                    spec: spec_out,
                    params: params_out,
                    points,
                    elapsed_s: w.started.elapsed().as_secs_f64(),
                });
                match w.shared.result.lock() {
                    Ok(mut g) => *g = Some(out),
                    Err(p) => *p.into_inner() = Some(out),
                }
            },
        )?;
        Ok(SweepJob {
            job,
            started: Instant::now(),
        })
    }

    pub fn cancel(&self) {
        self.job.cancel();
    }

    /// The points finished so far, once a chunk has finished (never blocks: None while the
    /// slot is busy).
    pub fn partial(&self) -> Option<Arc<SweepOutcome>> {
        self.job
            .shared()
            .partial
            .try_lock()
            .ok()
            .and_then(|g| g.clone())
    }

    /// Points done and in all (reads a counter only: safe to call from anywhere).
    pub fn progress(&self) -> (usize, usize) {
        self.job.progress()
    }

    /// Where the sweep stands, taking the result once it is there: call it from one place
    /// (the app's poll), and [`SweepJob::progress`] everywhere else. Never blocks: a busy
    /// result slot reads as still running.
    pub fn take_status(&self) -> SweepStatus {
        let (done, total) = self.job.progress();
        let running = SweepStatus::Running { done, total };
        let Ok(mut guard) = self.job.shared().result.try_lock() else {
            return running;
        };
        match guard.take() {
            // Finished without a result: the thread died outside the guarded run.
            None if self.job.is_finished() => {
                SweepStatus::Failed("the sweep thread stopped without a result".into())
            }
            None => running,
            Some(Ok(o)) => SweepStatus::Finished(Arc::new(o)),
            Some(Err(SweepError::Cancelled)) => SweepStatus::Cancelled,
            Some(Err(e)) => SweepStatus::Failed(e.to_string()),
        }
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
}
