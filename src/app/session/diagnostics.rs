//! What the window measures of itself: the recent frame times and the `--bench-ui` run
//! (whose steps are in `ui_bench.rs`).

use crate::app::state::ViewKind;
use std::time::Instant;

#[derive(Default)]
pub(crate) struct Diagnostics {
    /// The last frames' times [ms] (the read-outs show their mean).
    pub(crate) frame_times_ms: Vec<f64>,
    pub(crate) bench: Bench,
}

/// Measurements of `--bench-ui`.
#[derive(Default)]
pub(crate) struct Bench {
    pub(crate) enabled: bool,
    pub(crate) phase: BenchPhase,
    pub(crate) phase_frames: u64,
    pub(crate) run_frames_ms: Vec<f64>,
    pub(crate) change_at: Option<Instant>,
    pub(crate) change_generation: u64,
    pub(crate) first_visible_ms: Option<f64>,
    pub(crate) steady_visible_ms: Option<f64>,
    pub(crate) steady_sim_s: Option<f64>,
    pub(crate) sweep_frames_ms: Vec<f64>,
    pub(crate) sweep_started: Option<Instant>,
    pub(crate) sweep_s: Option<f64>,
    /// Points done of all when the sweep phase ended (to tell a slow sweep from a stuck one).
    pub(crate) sweep_done: Option<(usize, usize)>,
    pub(crate) report: Option<String>,
    /// Redraws of each view when the run phase started, and when that was.
    pub(crate) run_started: Option<(Instant, Vec<u64>)>,
    /// Each view's redraws per second over the run phase.
    pub(crate) run_redraw_rates: Vec<(ViewKind, f64)>,
}

#[derive(Default, Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum BenchPhase {
    #[default]
    Warmup,
    Run,
    Change,
    Sweep,
    Done,
}
