//! `gearscope simulate`: one case, its trajectory CSV and its summary JSON.

use super::common::lyapunov_settings;
use crate::cli::SimulateArgs;
use crate::EXIT_DIVERGED;
use anyhow::{bail, Context, Result};
use gearscope_core::files::{check_distinct, check_writable, commit_all, AtomicFile};
use gearscope_core::lyapunov::{measure_case, settled_run_length};
use gearscope_core::output::{write_trajectory_row, TRAJECTORY_HEADER};
use gearscope_core::sim::{run_case, CaseLimits, CaseSpec};
use gearscope_core::solver::{IntegratorSettings, State};
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

fn parse_initial(text: &str) -> Result<State> {
    let mut s = State::rest();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .with_context(|| format!("--initial: `{part}` is not key=value"))?;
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
    if a.every == 0 {
        bail!("--every = 0 is out of range: allowed an integer >= 1");
    }
    let mut spec = CaseSpec {
        model: a.model,
        omega: a.omega,
        t_end: a.t_end,
        integrator: IntegratorSettings {
            method: a.method,
            dt: a.dt,
            rtol: a.rtol,
        },
        transient_fraction: a.transient,
        initial: match &a.initial {
            Some(t) => parse_initial(t)?,
            None => State::rest(),
        },
        sample_every_step: true,
        limits: CaseLimits::default(),
    };
    spec.limits = a.limits.limits()?;
    // Every check before any work: the run's size, the exponents' settings, then the outputs.
    spec.plan(&p)?;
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
    let every = a.every;
    let mut write_error: Option<std::io::Error> = None;
    let result = run_case(&p, &spec, &mut |k, s| {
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
    let summary = result.summary(8);
    let exponents = match (&lyapunov, &result.diverged) {
        (Some(settings), None) => Some(measure_case(&p, &spec, &result, settings)?),
        _ => None,
    };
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
        "omega = {} rad/s, dt = {:e} s, {} steps; steady window {:.4}..{:.4} s ({} Tc): delta {:e}..{:e} m, impact {} (paper's definition: {}), {}",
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
        summary.motion
    );
    if let Some(l) = &exponents {
        eprintln!(
            "Lyapunov ({:?}, {:.4} s measured): λ1 = {:.4e} ± {:.1e} 1/s ({:.4} per Tc); motion {}",
            l.method,
            l.measured_s,
            l.exponents_per_s[0],
            l.uncertainty_per_s[0],
            l.exponents_per_s[0] * l.common_period_s,
            l.motion.name()
        );
        if let Some(t) = settled_run_length(&result, l) {
            eprintln!(
                "the run ended still converging onto its orbit (λ1 < 0, section not closed): run it with --t-end {t:.4} or longer to classify it"
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
