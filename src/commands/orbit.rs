//! `gearscope orbit` (one periodic orbit by shooting, its multipliers and contact events) and
//! `gearscope continue` (a branch of them by pseudo-arclength continuation, with its special
//! points).

use crate::cli::{ContinueArgs, OrbitArgs, OrbitCommon};
use crate::EXIT_DIVERGED;
use anyhow::{bail, Context, Result};
use gearscope_core::files::{check_writable, AtomicFile, OutputSet};
use gearscope_core::live::model_kind;
use gearscope_core::model::ModelKind;
use gearscope_core::output::num;
use gearscope_core::params::Params;
use gearscope_core::periodic::{
    self, BranchPoint, BranchSpec, Guess, Orbit, OrbitSettings, PeriodicError, ShootingSettings,
};
use gearscope_core::solver::State;
use serde_json::{json, Value};
use std::io::Write;
use std::process::ExitCode;

/// The model: the flag's, else the one the set is for.
fn kind_of(flag: Option<ModelKind>, p: &Params) -> ModelKind {
    flag.unwrap_or_else(|| model_kind(p))
}

fn settings(c: &OrbitCommon, p: &Params, omega: f64) -> OrbitSettings {
    OrbitSettings {
        kind: kind_of(c.model, p),
        omega,
        periods: c.periods,
        dt_max_s: c.dt,
        shooting: ShootingSettings {
            tolerance: c.tolerance,
            segments: c.segments,
            ..ShootingSettings::default()
        },
    }
}

/// `--guess simulate | FILE` (an orbit.json's `state0`).
fn guess_of(c: &OrbitCommon) -> Result<Guess> {
    match c.guess.as_str() {
        "simulate" => Ok(Guess::Simulate {
            periods: c.transient_periods,
        }),
        path => {
            let text = std::fs::read_to_string(path).with_context(|| {
                format!("--guess: reading `{path}` (an orbit.json, or `simulate`)")
            })?;
            let v: Value = serde_json::from_str(&text)
                .with_context(|| format!("--guess: `{path}` is not JSON"))?;
            let s: State = serde_json::from_value(v["state0"].clone()).with_context(|| {
                format!("--guess: `{path}` has no `state0` with t, q and v (write one with `gearscope orbit --out`)")
            })?;
            Ok(Guess::State(s))
        }
    }
}

/// The state as the trajectory CSV names it.
fn named_state(s: &State) -> Value {
    json!({
        "t": s.t,
        "q": s.q, "v": s.v,
        "y1": s.q[0], "theta1": s.q[1], "y2": s.q[2], "theta2": s.q[3],
        "dy1": s.v[0], "dtheta1": s.v[1], "dy2": s.v[2], "dtheta2": s.v[3],
    })
}

fn orbit_json(o: &Orbit, p: &Params, s: &OrbitSettings) -> Result<Value> {
    let mut v = serde_json::to_value(o)?;
    if let Some(obj) = v.as_object_mut() {
        obj.insert("state0".into(), named_state(&o.state0));
        obj.insert("model".into(), json!(s.kind.name()));
        obj.insert("omega".into(), json!(s.omega));
        obj.insert("periods".into(), json!(s.periods));
        obj.insert("mu_max".into(), json!(o.mu_max()));
        obj.insert("contact_class".into(), json!(o.contact_class()));
        obj.insert("contact_signature".into(), json!(o.contact_signature()));
        obj.insert("params".into(), serde_json::to_value(p)?);
    }
    Ok(v)
}

fn exit_for(e: &PeriodicError) -> ExitCode {
    match e {
        PeriodicError::Diverged { .. } => ExitCode::from(EXIT_DIVERGED),
        _ => ExitCode::from(1),
    }
}

pub(crate) fn orbit(a: OrbitArgs) -> Result<ExitCode> {
    let p = a.common.params.load()?;
    let kind = kind_of(a.common.model, &p);
    let omega = a.omega.unwrap_or(kind.default_omega());
    let s = settings(&a.common, &p, omega);
    let guess = guess_of(&a.common)?;
    let policy = a.common.output.policy();
    if let Some(out) = &a.out {
        check_writable(out, policy)?;
    }
    let started = std::time::Instant::now();
    let o = match periodic::orbit(&p, &s, &guess) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(exit_for(&e));
        }
    };
    let wall = started.elapsed().as_secs_f64();
    let v = orbit_json(&o, &p, &s)?;
    if let Some(out) = &a.out {
        let mut f = AtomicFile::create(out, policy)?;
        f.write_all(serde_json::to_string_pretty(&v)?.as_bytes())?;
        f.commit()?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "period-{} orbit of the {} model at omega = {omega}: T = {:.6e} s, {} steps of {:.4e} s, {} segment(s)",
        s.periods,
        kind.name(),
        o.period_s,
        o.steps_per_period,
        o.dt_s,
        o.segments
    );
    println!(
        "Newton: residual {:.3e} (scaled) after {} iterations, {:.2} s",
        o.residual, o.newton_iterations, wall
    );
    println!(
        "{}: {} multiplier(s) outside the unit circle, |mu|max = {:.6e}",
        if o.stable { "stable" } else { "unstable" },
        o.n_unstable,
        o.mu_max()
    );
    println!(
        "  {:>3} {:>14} {:>14} {:>12} {:>14}",
        "i", "Re mu", "Im mu", "|mu|", "ln|mu|/T [1/s]"
    );
    for (i, (m, l)) in o
        .multipliers
        .iter()
        .zip(&o.floquet_exponents_per_s)
        .enumerate()
    {
        println!(
            "  {:>3} {:>14.6e} {:>14.6e} {:>12.6e} {:>14.6e}",
            i + 1,
            m[0],
            m[1],
            m[0].hypot(m[1]),
            l
        );
    }
    println!(
        "delta: min {:.6e} m, max {:.6e} m, first harmonic {:.6e} m; contact {} ({} separation(s), {} back-flank hit(s) a period)",
        o.delta_min_m,
        o.delta_max_m,
        o.delta_a1_m,
        o.contact_class(),
        o.separations,
        o.back_flank_hits
    );
    println!(
        "margins: min delta - b = {:.4e} m, min delta + b = {:.4e} m",
        o.separation_margin_m, o.back_flank_margin_m
    );
    const SHOWN: usize = 12;
    for e in o.events.iter().take(SHOWN) {
        println!("  t/T = {:.6}  {:?}", e.phase, e.kind);
    }
    if o.events.len() > SHOWN {
        println!(
            "  … {} more contact events (all of them in --out / --json)",
            o.events.len() - SHOWN
        );
    }
    println!(
        "Liouville: ln|det M| = {:.6e}, integral of tr(df/dv) = {:.6e} (relative difference {:.2e})",
        o.liouville.ln_det_monodromy, o.liouville.integral_of_trace, o.liouville.relative_difference
    );
    Ok(ExitCode::SUCCESS)
}

/// branch.csv's header for the main coordinate's name (`delta` or `x`).
fn branch_header(key: &str, main: &str) -> String {
    format!(
        "s,{key},stable,n_unstable,mu_max,{main}_a1,{main}_max,{main}_min,{main}_rms,contact,contact_class,residual,liouville_difference,segments"
    )
}

fn branch_row(p: &BranchPoint) -> String {
    let n = num;
    [
        n(p.s),
        n(p.param),
        u8::from(p.stable).to_string(),
        p.n_unstable.to_string(),
        n(p.mu_max),
        n(p.amplitude_a1),
        n(p.main_max),
        n(p.main_min),
        n(p.main_rms),
        p.contact.clone(),
        p.contact_class.to_string(),
        n(p.residual),
        n(p.liouville_difference),
        p.segments.to_string(),
    ]
    .join(",")
}

pub(crate) fn continue_branch(a: ContinueArgs) -> Result<ExitCode> {
    let p = a.common.params.load()?;
    let kind = kind_of(a.common.model, &p);
    if a.param != "omega" && gearscope_core::params::field_spec(&a.param).is_none() {
        bail!(
            "--param: `{}` is not a parameter key; allowed `omega` or a key of `gearscope params` (e.g. mesh.b)",
            a.param
        );
    }
    let omega = a.omega.unwrap_or(kind.default_omega());
    let s = settings(&a.common, &p, omega);
    let guess = guess_of(&a.common)?;
    let mut spec = BranchSpec::new(&a.param, a.from, a.to);
    spec.periods = a.common.periods;
    spec.shooting = s.shooting;
    spec.max_points = a.max_points;
    if let Some(ds) = a.ds_max {
        spec.ds_max = ds;
        spec.ds = spec.ds.min(ds);
    }
    let set = OutputSet::create(&a.out, a.common.output.policy(), "branch.json")?;
    let bar = super::progress::bar(0, "branch points");
    let started = std::time::Instant::now();
    let result = periodic::branch(
        &p,
        &s,
        &spec,
        &guess,
        &mut |pt| {
            bar.inc(1);
            bar.set_message(format!("{} = {:.6}", spec.param, pt.param));
        },
        // Ctrl-C ends the process (removing the set's temporaries): nothing to poll.
        &|| false,
    );
    bar.finish_and_clear();
    let (start, branch) = match result {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(exit_for(&e));
        }
    };
    let wall = started.elapsed().as_secs_f64();
    let main = if kind.is_reduced() { "x" } else { "delta" };
    let mut set = set;
    set.write("branch.csv", |w| {
        writeln!(w, "{}", branch_header(&spec.param, main))?;
        for pt in &branch.points {
            writeln!(w, "{}", branch_row(pt))?;
        }
        Ok(())
    })?;
    set.write("special_points.csv", |w| {
        writeln!(
            w,
            "kind,label,{},{main}_a1,test_function,multipliers",
            spec.param
        )?;
        for sp in &branch.special {
            // Each multiplier as re:im, separated by spaces (one field).
            let mu: Vec<String> = sp
                .multipliers
                .iter()
                .map(|m| format!("{}:{}", num(m[0]), num(m[1])))
                .collect();
            writeln!(
                w,
                "{},{},{},{},{},{}",
                sp.kind.name(),
                sp.label,
                num(sp.param),
                num(sp.amplitude_a1),
                num(sp.test_function),
                mu.join(" ")
            )?;
        }
        Ok(())
    })?;
    let manifest = json!({
        "spec": spec,
        "model": kind.name(),
        "omega": omega,
        "start": orbit_json(&start, &p, &s)?,
        "stop": branch.stop,
        "points": branch.points,
        "special_points": branch.special,
        "timings": { "wall_s": wall, "corrector_iterations": branch.corrector_iterations },
    });
    set.commit(manifest)?;
    let unstable = branch.points.iter().filter(|x| !x.stable).count();
    println!(
        "{} points ({} unstable), {} special point(s), {:?}, in {:.1} s: {}",
        branch.points.len(),
        unstable,
        branch.special.len(),
        branch.stop,
        wall,
        a.out.display()
    );
    for sp in &branch.special {
        println!(
            "  {:<4} {:<16} {} = {:.6}  {main}_a1 = {:.6e}",
            sp.label,
            sp.kind.name(),
            spec.param,
            sp.param,
            sp.amplitude_a1
        );
    }
    Ok(ExitCode::SUCCESS)
}
