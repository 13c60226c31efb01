//! The background sweep as the window holds it: the job running, the last two sweeps and
//! what the sweep panel says about them.

use crate::app::state::AppState;
use crate::app::sweep_worker::{sweep_threads, SweepJob, SweepOutcome, SweepStatus};
use std::sync::Arc;

#[derive(Default)]
pub(crate) struct SweepState {
    pub(crate) job: Option<SweepJob>,
    pub(crate) outcome: Option<Arc<SweepOutcome>>,
    /// The sweep before it (drawn under it when it swept the same parameter).
    pub(crate) previous: Option<Arc<SweepOutcome>>,
    pub(crate) generation: u64,
    pub(crate) message: String,
}

impl SweepState {
    /// Starts the background sweep of the state's settings; false (and why, in the message)
    /// when they are invalid or no thread could be started.
    pub(crate) fn start(&mut self, state: &AppState) -> bool {
        if let Err(e) = state.check_sweep() {
            self.message = e.to_string();
            return false;
        }
        let spec = state.sweep_spec();
        let job = SweepJob::start(state.params.clone(), spec, sweep_threads());
        super::keep_started(&mut self.job, &mut self.message, "sweep", job)
    }

    /// Takes the job's result once it is there (never waits) and ends the job.
    pub(crate) fn poll(&mut self) {
        let Some(job) = &self.job else { return };
        match job.take_status() {
            SweepStatus::Running { .. } => {}
            SweepStatus::Finished(o) => {
                self.message = format!("{} points in {:.1} s", o.points.len(), o.elapsed_s);
                self.previous = self.outcome.replace(o);
                self.generation += 1;
                self.job = None;
            }
            SweepStatus::Cancelled => {
                self.message = "cancelled".into();
                self.job = None;
            }
            SweepStatus::Failed(e) => {
                self.message = format!("failed: {e}");
                self.job = None;
            }
        }
    }
}
