//! The run scheduler's clocks: the one place that moves a lockstep lane's plain Newmark run
//! along its time grid, counts its Newton work and decides when it is sampled, checked for
//! divergence and ended. The plain queue ([`super::run_newmark_queue`]) and the measuring
//! queue (`lyapunov::run_tangent_queue_carrying`, which carries runs on with their tangent
//! vectors) both drive their runs through it, so a run's samples, checks and statistics are
//! the same bit for bit whichever queue steps it.

use super::*;

/// Per-lane counters of the runs in a batch, as flat f64 arrays (step counts are exact in f64
/// below 2^53) so the per-step pass is a few vector operations; lanes are visited one by one
/// only at their events.
pub(crate) struct RunClocks<const L: usize> {
    /// Steps from the run's origin (t = t0 + k·dt exactly: no accumulated round-off in t).
    pub k: [f64; L],
    /// The run's time origin [s].
    pub t0: [f64; L],
    /// Steps to the lane's next sample (or divergence check), and to its run's end; infinite
    /// for a lane with no run.
    pub until_sample: [f64; L],
    pub remaining: [f64; L],
    /// Newton iterations and steps whose iteration hit the cap, since the lane was loaded.
    pub iterations: [f64; L],
    pub unconverged: [f64; L],
}

impl<const L: usize> RunClocks<L> {
    /// Clocks of L lanes without runs.
    pub fn idle() -> Self {
        RunClocks {
            k: [0.0; L],
            t0: [0.0; L],
            until_sample: [f64::INFINITY; L],
            remaining: [f64::INFINITY; L],
            iterations: [0.0; L],
            unconverged: [0.0; L],
        }
    }

    /// Starts lane l at step `k` of a run with origin `t0` [s]: `until_sample` and
    /// `remaining` steps to its next sample and its end (infinite: never).
    pub fn load(&mut self, l: usize, t0: f64, k: f64, until_sample: f64, remaining: f64) {
        (self.k[l], self.t0[l]) = (k, t0);
        (self.until_sample[l], self.remaining[l]) = (until_sample, remaining);
        (self.iterations[l], self.unconverged[l]) = (0.0, 0.0);
    }

    /// Lane l's run has ended: no more samples or end for it.
    pub fn stop(&mut self, l: usize) {
        (self.until_sample[l], self.remaining[l]) = (f64::INFINITY, f64::INFINITY);
    }

    /// Books one step of every lane and sets its time on the exact grid; true when a lane
    /// reached a sample or its end.
    #[inline(always)]
    pub fn tick(&mut self, state: &mut StateLanes<L>, dt: &[f64; L], rep: &StepReport<L>) -> bool {
        let mut any_event = false;
        for l in 0..L {
            self.k[l] += 1.0;
            state.t[l] = self.t0[l] + self.k[l] * dt[l];
            self.iterations[l] += rep.iterations[l] as f64;
            self.unconverged[l] += rep.unconverged[l] as u8 as f64;
            self.until_sample[l] -= 1.0;
            self.remaining[l] -= 1.0;
            any_event |= (self.until_sample[l] == 0.0) | (self.remaining[l] == 0.0);
        }
        any_event
    }

    /// Whether lane l is at a sample, and at its run's end, after this step.
    pub fn due(&self, l: usize) -> (bool, bool) {
        (self.until_sample[l] == 0.0, self.remaining[l] == 0.0)
    }

    /// The statistics of lane l's whole run: `before` (its part run elsewhere) plus the
    /// work booked here; its steps are counted from the run's origin.
    pub fn stats(&self, l: usize, before: &RunStats) -> RunStats {
        let (it, un) = (self.iterations[l] as u64, self.unconverged[l] as u64);
        RunStats {
            steps: self.k[l] as u64,
            evaluations: before.evaluations + it,
            newton_iterations: before.newton_iterations + it,
            newton_unconverged: before.newton_unconverged + un,
            ..RunStats::default()
        }
    }
}

/// Lane l's sample at a sample step or its end: checked for divergence where the run is
/// observed, so nothing non-finite or out of bounds is ever handed on (a blown-up state stays
/// blown up until the next check). Hands it to `observe` when `observed` and sound; at the
/// run's end (`last`) or on divergence returns the last state and the verdict.
pub(crate) fn lane_event<const L: usize>(
    state: &StateLanes<L>,
    rep: &StepReport<L>,
    l: usize,
    bound: f64,
    (observed, last): (bool, bool),
    observe: &mut dyn FnMut(&Sample),
) -> Option<(State, Result<(), Divergence>)> {
    let smp = lane_sample(state, rep, l);
    let verdict = check(smp.t, &smp, bound);
    if verdict.is_ok() && observed {
        observe(&smp);
    }
    (verdict.is_err() || last).then_some((
        State {
            t: smp.t,
            q: smp.q,
            v: smp.v,
        },
        verdict,
    ))
}

/// Puts `s` into lane l.
pub(crate) fn put_lane<const L: usize>(state: &mut StateLanes<L>, l: usize, s: &State) {
    state.t[l] = s.t;
    for i in 0..4 {
        state.q[i][l] = s.q[i];
        state.v[i][l] = s.v[i];
    }
}

/// Lane l's sample after a step: its state and the step's report.
pub(crate) fn lane_sample<const L: usize>(
    state: &StateLanes<L>,
    rep: &StepReport<L>,
    l: usize,
) -> Sample {
    Sample {
        t: state.t[l],
        q: std::array::from_fn(|i| state.q[i][l]),
        v: std::array::from_fn(|i| state.v[i][l]),
        delta: rep.delta[l],
        delta_dot: rep.delta_dot[l],
        mesh_force: rep.mesh_force[l],
    }
}
