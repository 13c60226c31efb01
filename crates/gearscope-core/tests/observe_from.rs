//! A Newmark job that observes only from a given step hands exactly the samples a full run
//! hands from that step on, ends in the same state bit for bit, and still reports a run that
//! leaves its bound during the unobserved steps as diverged, within the sparse check interval.
mod common;

use gearscope_core::model::ModelKind;
use gearscope_core::sim::build_model;
use gearscope_core::solver::{run_newmark_batch, NewmarkJob, Sample, State, SPARSE_CHECK_FACTOR};

const DT: f64 = 2.5e-7;
const STEPS: u64 = 20_000;
const EVERY: u64 = 7;

/// Runs the same case in two lanes: observing everything, and from `from` on.
fn run_pair(omega: f64, from: u64, bound: f64) -> [(Vec<Sample>, State, bool); 2] {
    let p = common::defaults();
    let model = build_model(ModelKind::LateralTorsional, &p, omega).kernel_constants();
    let (mut all, mut part) = (Vec::new(), Vec::new());
    let mut obs_all = |s: &Sample| all.push(*s);
    let mut obs_part = |s: &Sample| part.push(*s);
    fn job<'a>(
        observe_from: u64,
        bound: f64,
        observe: &'a mut dyn FnMut(&Sample),
    ) -> NewmarkJob<'a> {
        NewmarkJob {
            initial: State::rest(),
            steps: STEPS,
            sample_every: EVERY,
            observe_from,
            bound,
            observe,
            final_state: State::rest(),
            stats: Default::default(),
            on_end: &|| {},
            continuation: None,
        }
    }
    let (res, finals) = {
        let mut jobs = [job(0, bound, &mut obs_all), job(from, bound, &mut obs_part)];
        let res = run_newmark_batch(&[model, model], &[DT, DT], &mut jobs);
        (res, [jobs[0].final_state, jobs[1].final_state])
    };
    [
        (all, finals[0], res[0].is_err()),
        (part, finals[1], res[1].is_err()),
    ]
}

#[test]
fn observing_from_a_step_hands_the_same_samples_from_it() {
    let from = 12_005 / EVERY * EVERY;
    let [(all, end_all, div_all), (part, end_part, div_part)] = run_pair(3850.0, from, 1.0);
    assert!(!div_all && !div_part);
    assert_eq!(
        end_all.q, end_part.q,
        "the state does not depend on what is observed"
    );
    assert_eq!(end_all.v, end_part.v);
    let t_from = from as f64 * DT;
    let expected: Vec<&Sample> = all.iter().filter(|s| s.t >= t_from - 0.5 * DT).collect();
    assert_eq!(part.len(), expected.len());
    for (a, b) in part.iter().zip(expected) {
        assert_eq!(a.t, b.t);
        assert_eq!(a.q, b.q);
        assert_eq!(a.delta, b.delta);
    }
    assert_eq!(
        part[0].t, t_from,
        "the first observed sample is at observe_from"
    );
}

#[test]
fn a_bound_left_in_the_unobserved_steps_is_still_divergence() {
    // A bound below the static mesh deflection (~5e-5 m): left within the first steps.
    let [(_, end_all, div_all), (part, end_part, div_part)] = run_pair(1000.0, STEPS, 1e-9);
    assert!(div_all && div_part, "both lanes report the divergence");
    assert!(part.is_empty(), "nothing is handed on");
    let late = end_part.t - end_all.t;
    assert!(
        (0.0..=(SPARSE_CHECK_FACTOR * EVERY) as f64 * DT * 1.000_001).contains(&late),
        "found {late:e} s later than a full check finds it"
    );
}
