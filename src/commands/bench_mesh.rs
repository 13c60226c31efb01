//! `gearscope bench` rows of issue #23: the lockstep kernel with a time-varying mesh stiffness
//! (and transmission-error harmonics) against the constant stiffness, side by side, and the
//! 500-point single-DOF sweep up and down.

use anyhow::Result;
use gearscope_core::mesh::StiffnessKind;
use gearscope_core::model::ModelKind;
use gearscope_core::params::Params;
use gearscope_core::sim::{run_cases, CaseLimits, CaseSpec};
use gearscope_core::solver::{Method, BATCH_LANES};
use gearscope_core::sweep::{run_sweep, SweepSpec};
use std::time::Instant;

/// The stiffness variants timed, each a change of the default set.
fn variants(p: &Params) -> Vec<(&'static str, Params)> {
    let with = |f: &dyn Fn(&mut Params)| {
        let mut q = p.clone();
        f(&mut q);
        q
    };
    vec![
        ("constant", p.clone()),
        (
            "rectangular",
            with(&|q| {
                q.mesh_stiffness.kind = StiffnessKind::Rectangular;
                q.mesh_stiffness.contact_ratio = 1.6;
            }),
        ),
        (
            "fourier×5",
            with(&|q| {
                q.mesh_stiffness.kind = StiffnessKind::Fourier;
                q.mesh_stiffness.cos = vec![0.2, -0.05, 0.03, -0.02, 0.01];
                q.mesh_stiffness.sin = vec![0.05, 0.02, -0.01, 0.005, 0.002];
            }),
        ),
        (
            // The table's own shape as a series: the same dynamics, another evaluation.
            "fourier×1",
            with(&|q| {
                q.mesh_stiffness.kind = StiffnessKind::Fourier;
                q.mesh_stiffness.cos = vec![0.3];
                q.mesh_stiffness.sin = vec![0.0];
            }),
        ),
        (
            "table×64",
            with(&|q| {
                q.mesh_stiffness.kind = StiffnessKind::Table;
                q.mesh_stiffness.table_phase = (0..64).map(|i| i as f64 / 64.0).collect();
                q.mesh_stiffness.table_k = (0..64)
                    .map(|i| 7e8 * (1.0 + 0.3 * (std::f64::consts::TAU * i as f64 / 64.0).cos()))
                    .collect();
            }),
        ),
        (
            "rect+TE×3",
            with(&|q| {
                q.mesh_stiffness.kind = StiffnessKind::Rectangular;
                q.mesh_stiffness.contact_ratio = 1.6;
                q.transmission_error.amplitude = vec![5e-6, 2e-6, 1e-6];
                q.transmission_error.phase = vec![0.3, 0.1, -0.4];
            }),
        ),
    ]
}

/// Wall time of BATCH_LANES lockstep cases of `p` for `t_sim` seconds [s], their steps and
/// their evaluations of the equations.
fn lockstep_wall(p: &Params, omega: f64, t_sim: f64, limits: CaseLimits) -> (f64, u64, u64) {
    let cases: Vec<(Params, CaseSpec)> = (0..BATCH_LANES)
        .map(|i| {
            let mut spec = CaseSpec::new(omega + i as f64, t_sim, Method::Newmark, 2.5e-7);
            spec.transient_fraction = 0.99;
            spec.limits = limits;
            (p.clone(), spec)
        })
        .collect();
    let t0 = Instant::now();
    let results = run_cases(&cases);
    let wall = t0.elapsed().as_secs_f64();
    let ok = || results.iter().filter_map(|r| r.as_ref().ok());
    let steps = ok().map(|r| r.stats.steps).sum();
    let evaluations = ok().map(|r| r.stats.evaluations).sum();
    (wall, steps, evaluations)
}

/// The kernel with each stiffness variant against the constant one: `repeat` rounds, each
/// timing every variant once in turn, and the median of each variant's per-round ratio.
pub(crate) fn kernel_rows(omega: f64, t_sim: f64, repeat: u64, limits: CaseLimits) -> Result<()> {
    let p = Params::default_set();
    let variants = variants(&p);
    for (_, q) in &variants {
        q.validate()?;
    }
    let mut ratios: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut ns: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut evals_per_step = vec![0.0; variants.len()];
    for _ in 0..repeat {
        let mut base = f64::NAN;
        for (i, (_, q)) in variants.iter().enumerate() {
            let (wall, steps, evaluations) = lockstep_wall(q, omega, t_sim, limits);
            evals_per_step[i] = evaluations as f64 / steps.max(1) as f64;
            let per_step_ns = wall / steps.max(1) as f64 * 1e9;
            if i == 0 {
                base = per_step_ns;
            }
            ratios[i].push(per_step_ns / base);
            ns[i].push(per_step_ns);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "mesh stiffness in the lockstep kernel ({BATCH_LANES} lanes, per lane-step, median of {repeat} rounds, each variant timed right after the constant one):"
    );
    for (i, (name, _)) in variants.iter().enumerate() {
        let r = median(&mut ratios[i]);
        let t = median(&mut ns[i]);
        println!(
            "  {name:<12} {t:>8.1} ns   {r:>5.2}× constant   {:.2} evaluations a step",
            evals_per_step[i]
        );
    }
    Ok(())
}

/// The 500-point single-DOF sweep (ks1990) up and down with continued states.
pub(crate) fn sdof_sweep_row(repeat: u64) -> Result<()> {
    let p = Params::preset("ks1990")?;
    let mut times = Vec::new();
    let mut points = 0;
    for _ in 0..repeat {
        let t0 = Instant::now();
        // Up and down run at once, one chain each (a chain is sequential by nature).
        let (up, down) = rayon::join(
            || run_sweep(&p, &sdof_sweep(false), None, &|| {}),
            || run_sweep(&p, &sdof_sweep(true), None, &|| {}),
        );
        points = up?.len() + down?.len();
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let spec = sdof_sweep(false);
    println!(
        "sdof sweep (ks1990, Omega {}..{}, 500 points up and 500 down, continued states, 128 steps a period of max(Omega, 1), {} periods a point, no λ): {:.2} s wall (median of {}; {} points)",
        spec.from,
        spec.to,
        spec.periods,
        times[times.len() / 2],
        times.len(),
        points
    );
    Ok(())
}

fn sdof_sweep(down: bool) -> SweepSpec {
    let mut spec = SweepSpec::new("omega", 0.4, 1.6, 500);
    spec.model = ModelKind::Sdof;
    spec.continue_state = true;
    spec.down = down;
    spec.integrator.dt = ModelKind::Sdof.default_dt(1.6);
    spec.dt_per_point = true;
    spec.t_min = ModelKind::Sdof.default_t_min();
    spec.periods = ModelKind::Sdof.default_periods();
    spec.lyapunov = None;
    spec
}
