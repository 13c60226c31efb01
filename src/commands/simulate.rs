//! `gearscope simulate`: one case, its trajectory CSV and its summary JSON.

use super::common::lyapunov_settings;
use crate::cli::SimulateArgs;
use crate::EXIT_DIVERGED;
use anyhow::{bail, Context, Result};
use gearscope_core::files::{check_distinct, check_writable, commit_all, AtomicFile};
use gearscope_core::lyapunov::{measure_case, settled_run_length};
use gearscope_core::model::ModelKind;
use gearscope_core::output::{
    default_trajectory_every, trajectory_row_finite, write_trajectory_row, TRAJECTORY_HEADER,
};
use gearscope_core::sim::{run_case, CaseLimits, CaseSpec};
use gearscope_core::solver::{Divergence, IntegratorSettings, State};
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// `--initial` for `model`: each key once, and no lateral coordinate for the 2-DOF model (it
/// holds them at 0, so a value given would be ignored).
fn parse_initial(text: &str, model: ModelKind) -> Result<State> {
    let mut s = State::rest();
    let mut given: Vec<(&str, &str)> = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .with_context(|| format!("--initial: `{part}` is not key=value"))?;
        if let Some((_, first)) = given.iter().find(|(key, _)| *key == k.trim()) {
            bail!(
                "--initial: `{}` is given twice (`{first}` and `{}`): give each key once",
                k.trim(),
                v.trim()
            );
        }
        given.push((k.trim(), v.trim()));
        if model == ModelKind::Torsional && ["y1", "y2", "dy1", "dy2"].contains(&k.trim()) {
            bail!(
                "--initial: `{}` is a lateral coordinate, which the 2-DOF model (--model 2dof) holds at 0: leave it out, or use --model 4dof",
                k.trim()
            );
        }
        let x = gearscope_core::params::parse_f64_exact(v)
            .map_err(|why| anyhow::anyhow!("--initial: `{}` = `{v}`: {why}", k.trim()))?;
        if !x.is_finite() {
            bail!(
                "--initial: `{}` = {x} is out of range: allowed a finite number",
                k.trim()
            );
        }
        let slot = match k.trim() {
            "y1" => &mut s.q[0],
            "theta1" => &mut s.q[1],
            "y2" => &mut s.q[2],
            "theta2" => &mut s.q[3],
            "dy1" => &mut s.v[0],
            "dtheta1" => &mut s.v[1],
            "dy2" => &mut s.v[2],
            "dtheta2" => &mut s.v[3],
            other => bail!("--initial: unknown key `{other}`; allowed y1, theta1, y2, theta2, dy1, dtheta1, dy2, dtheta2"),
        };
        *slot = x;
    }
    Ok(s)
}

pub(crate) fn simulate(a: SimulateArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let dt = a.dt.unwrap_or(a.model.default_dt(a.omega));
    if a.every == Some(0) {
        bail!("--every = 0 is out of range: allowed an integer >= 1");
    }
    let mut spec = CaseSpec {
        model: a.model,
        omega: a.omega,
        t_end: a.t_end,
        integrator: IntegratorSettings {
            method: a.method,
            dt,
            rtol: a.rtol,
        },
        transient_fraction: a.transient,
        initial: match &a.initial {
            Some(t) => parse_initial(t, a.model)?,
            None => State::rest(),
        },
        sample_every_step: true,
        limits: CaseLimits::default(),
    };
    spec.limits = a.limits.limits()?;
    // Every check before any work: the run's size, the exponents' settings, then the outputs.
    let plan = spec.plan(&p)?;
    let lyapunov = lyapunov_settings(
        a.lyapunov && !a.no_lyapunov,
        a.lyapunov_method,
        a.lyapunov_time,
        &spec.integrator,
        &p,
        &spec.limits,
    )?;
    let policy = a.output.policy();
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    if let Some(out) = &a.out {
        outputs.push(("--out", out));
    }
    if let Some(summary) = &a.summary {
        outputs.push(("--summary", summary));
    }
    check_distinct(&outputs)?;
    for (_, path) in &outputs {
        check_writable(path, policy)?;
    }
    // A run ends on a whole revolution: say so when that lengthens it.
    let t_used = plan.window.total_steps as f64 * plan.grid.dt;
    if t_used - a.t_end > 0.5 * plan.grid.dt {
        eprintln!(
            "note: --t-end = {} s is run to {t_used} s, a whole number of revolutions ({} of 2π/ω = {:e} s)",
            gearscope_core::params::echo_f64(a.t_end),
            plan.window.total_steps / plan.grid.steps_per_rev().max(1),
            plan.grid.revolution()
        );
    }
    // Both outputs are opened before the work (their temporaries exist from the start) and
    // moved into place together at the end; the trajectory streams into its file as it is
    // computed (nothing of it is held).
    let mut csv = match &a.out {
        Some(out) => {
            let mut f = AtomicFile::create(out, policy)?;
            writeln!(f, "{TRAJECTORY_HEADER}")
                .with_context(|| format!("writing {}", out.display()))?;
            Some(f)
        }
        None => None,
    };
    let mut summary_file = match &a.summary {
        Some(path) => Some(AtomicFile::create(path, policy)?),
        None => None,
    };
    let every = match a.every {
        Some(n) => n,
        None if a.method == gearscope_core::solver::Method::Adaptive => 1,
        None => default_trajectory_every(p.gear.z1, a.omega, dt),
    };
    if let (Some(out), None, true) = (&a.out, a.every, every > 1) {
        let rows = (spec.t_end / (dt * every as f64)).ceil();
        eprintln!(
            "{}: every {every}th step ({} rows a mesh period, about {rows:.0} rows); --every 1 writes every step",
            out.display(),
            gearscope_core::output::TRAJECTORY_ROWS_PER_MESH_PERIOD
        );
    }
    let mut write_error: Option<std::io::Error> = None;
    // The time of the first sample with a non-finite value (the initial one is handed on
    // unchecked): the rows stop before it.
    let mut non_finite_at: Option<f64> = None;
    let mut result = run_case(&p, &spec, &mut |k, s| {
        if non_finite_at.is_some() {
            return;
        }
        if !trajectory_row_finite(s) {
            non_finite_at = Some(s.t);
            return;
        }
        if let Some(f) = csv.as_mut() {
            if k % every == 0 && write_error.is_none() {
                if let Err(e) = write_trajectory_row(f, s) {
                    write_error = Some(e);
                }
            }
        }
    })?;
    if let (Some(e), Some(out)) = (write_error, &a.out) {
        bail!("writing {}: {e}", out.display());
    }
    if let (Some(t), None) = (non_finite_at, &result.diverged) {
        result.diverged = Some(Divergence::NonFinite { t });
    }
    let mut summary = result.summary(8);
    let exponents = match (&lyapunov, &result.diverged) {
        (Some(settings), None) => Some(measure_case(&p, &spec, &result, settings)?),
        _ => None,
    };
    if let Some(l) = &exponents {
        // One verdict a run: the exponents' when they were measured.
        summary.set_measured_motion(&l.motion.name());
    }
    if let (Some(f), Some(path)) = (summary_file.as_mut(), &a.summary) {
        let mut json = summary.to_json();
        if let (Some(l), Some(obj)) = (&exponents, json.as_object_mut()) {
            let mut lj = l.to_json();
            // A run that ended still converging onto its orbit says how long it should be.
            if let (Some(t), Some(o)) = (settled_run_length(&result, l), lj.as_object_mut()) {
                o.insert("too_short_needs_t_end_s".into(), t.into());
            }
            obj.insert("lyapunov".into(), lj);
        }
        let json = serde_json::to_string_pretty(&json)?;
        f.write_all(json.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    commit_all(csv.into_iter().chain(summary_file).collect())?;
    if let Some(d) = &result.diverged {
        eprintln!(
            "omega = {} rad/s, dt = {:e} s: the run diverged ({d}); no statistics are reported{}",
            a.omega,
            summary.dt,
            if a.out.is_some() {
                "; the trajectory holds the rows up to the last finite state"
            } else {
                ""
            }
        );
        return Ok(ExitCode::from(EXIT_DIVERGED));
    }
    eprintln!(
        "omega = {} rad/s, dt = {:e} s, {} steps; steady window {:.4}..{:.4} s ({} Tc): delta {:e}..{:e} m, impact {} (paper's definition: {}); section {}",
        a.omega,
        summary.dt,
        result.stats.steps,
        summary.window_start,
        summary.t_end,
        summary.window_common_periods,
        summary.delta.delta_min,
        summary.delta.delta_max,
        summary.impact.as_str(),
        summary.impact_paper.as_str(),
        summary.section_motion
    );
    if let Some(l) = &exponents {
        eprintln!(
            "Lyapunov ({:?}, {:.4} s measured): λ1 = {:.4e} ± {:.1e} 1/s ({:.4} per Tc)",
            l.method,
            l.measured_s,
            l.exponents_per_s[0],
            l.uncertainty_per_s[0],
            l.exponents_per_s[0] * l.common_period_s,
        );
        if let Some(t) = settled_run_length(&result, l) {
            eprintln!(
                "the run ended still converging onto its orbit (λ1 < 0, section not closed): run it with --t-end {t:.4} or longer to classify it"
            );
        }
    }
    eprintln!(
        "motion {} (from the {})",
        summary.motion, summary.motion_basis
    );
    Ok(ExitCode::SUCCESS)
}
