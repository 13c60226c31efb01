//! `gearscope bench`: integrator throughput and the reference ω sweep, side by side in one run.

use anyhow::{anyhow, bail, Result};
use clap::Args;
use gearscope_core::model::LateralTorsionalModel;
use gearscope_core::params::Params;
use gearscope_core::sim::CaseSpec;
use gearscope_core::solver::{integrate, IntegratorSettings, Method, State};
use gearscope_core::sweep::{run_sweep, SweepSpec};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Args)]
pub struct BenchArgs {
    /// Sweep points (the reference is 200 over 200–6000 rad/s).
    #[arg(long, default_value_t = 200)]
    points: usize,
    /// Run only every n-th of the sweep's points (from the first), e.g. to time a subset side
    /// by side with `bench/numba_reference.py --every n`.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    every: u64,
    /// Skip the sweep (integrator throughput only).
    #[arg(long)]
    no_sweep: bool,
    /// Time the plain and the λ sweep this many times, alternately (the machine's load drifts:
    /// each pair's ratio is taken side by side, and the median pair is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=99))]
    repeat: u64,
    /// Simulated time per integrator measurement [s] (at least one revolution).
    #[arg(value_parser = crate::cli::exact_f64, long, default_value_t = 0.02)]
    t_sim: f64,
    #[command(flatten)]
    limits: crate::cli::LimitArgs,
    /// Measure only this integrator.
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Instead: frame time of every figure view at 1280×800 on the current adapter.
    #[arg(long)]
    pub figures: bool,
}

pub fn run(a: BenchArgs) -> Result<ExitCode> {
    if a.figures {
        return figures();
    }
    let p = Params::default_set();
    let omega = 3000.0;
    let limits = check_t_sim(&a, &p, omega)?;
    let model = LateralTorsionalModel::new(&p, omega);
    println!(
        "gearscope bench: default parameters, omega = {omega} rad/s, {} threads ({})",
        rayon::current_num_threads(),
        if cfg!(debug_assertions) {
            "DEBUG build: numbers are not meaningful"
        } else {
            "release build"
        }
    );
    println!(
        "{:<10} {:>10} {:>14} {:>14} {:>16}",
        "method", "dt [s]", "steps/s", "evals/step", "sim s / wall s"
    );
    for (method, dt) in [
        (Method::Newmark, 2.5e-7),
        (Method::Rk4, 2.5e-7),
        (Method::Adaptive, 2.5e-7),
    ] {
        if a.method.is_some_and(|m| m != method) {
            continue;
        }
        let settings = IntegratorSettings {
            method,
            dt,
            rtol: 1e-9,
        };
        let mut s = State::rest();
        let t0 = Instant::now();
        let stats = integrate(
            &model,
            &settings,
            &mut s,
            a.t_sim,
            1_000_000_000,
            &mut |_| {},
        );
        let wall = t0.elapsed().as_secs_f64();
        match stats {
            Ok(st) => println!(
                "{:<10} {:>10.2e} {:>14.3e} {:>14.2} {:>16.4}",
                method.to_string(),
                dt,
                st.steps as f64 / wall,
                st.evaluations as f64 / st.steps.max(1) as f64,
                a.t_sim / wall
            ),
            Err(e) => println!("{method}: {e}"),
        }
    }
    if a.method.is_none_or(|m| m == Method::Newmark) {
        // The sweep kernel: BATCH_LANES cases in lockstep, per lane-step.
        let n = gearscope_core::solver::BATCH_LANES;
        let cases: Vec<(Params, gearscope_core::sim::CaseSpec)> = (0..n)
            .map(|i| {
                let mut spec = gearscope_core::sim::CaseSpec::new(
                    omega + i as f64,
                    a.t_sim,
                    Method::Newmark,
                    2.5e-7,
                );
                spec.transient_fraction = 0.99;
                spec.limits = limits;
                (p.clone(), spec)
            })
            .collect();
        let t0 = Instant::now();
        let results = gearscope_core::sim::run_cases(&cases);
        let wall = t0.elapsed().as_secs_f64();
        let steps: u64 = results
            .iter()
            .filter_map(|r| r.as_ref().ok())
            .map(|r| r.stats.steps)
            .sum();
        let evals: u64 = results
            .iter()
            .filter_map(|r| r.as_ref().ok())
            .map(|r| r.stats.evaluations)
            .sum();
        println!(
            "{:<10} {:>10.2e} {:>14.3e} {:>14.2} {:>16.4}   ({n} lanes in lockstep, per lane)",
            "newmark×".to_string() + &n.to_string(),
            2.5e-7,
            steps as f64 / wall,
            evals as f64 / steps.max(1) as f64,
            n as f64 * a.t_sim / wall
        );
        super::bench_mesh::kernel_rows(omega, a.t_sim, a.repeat.max(3), limits)?;
    }
    if !a.no_sweep {
        super::bench_mesh::sdof_sweep_row(a.repeat)?;
        let mut spec = SweepSpec::omega_default(200.0, 6000.0, a.points);
        spec.limits = limits;
        if a.every > 1 && a.points > 1 {
            // Every n-th of the evenly spaced values is itself evenly spaced.
            let n = a.every as usize;
            let last = (a.points - 1) / n * n;
            spec.to = 200.0 + 5800.0 * last as f64 / (a.points - 1) as f64;
            spec.points = last / n + 1;
        }
        // The same sweep with λ1, λ2 and the motion type at every point, run right after the
        // plain one (same sitting, same machine), and their ratio.
        let with_lyapunov = SweepSpec {
            lyapunov: Some(gearscope_core::lyapunov::LyapunovSettings {
                exponents: 2,
                ..Default::default()
            }),
            ..spec.clone()
        };
        let mut pairs = Vec::new();
        let (mut pts, mut classified) = (Vec::new(), Vec::new());
        let mut cpu_ratios = Vec::new();
        for _ in 0..a.repeat {
            let (t0, c0) = (Instant::now(), process_cpu_s());
            pts = run_sweep(&p, &spec, None, &|| {})?;
            let (wall, c1) = (t0.elapsed().as_secs_f64(), process_cpu_s());
            let t1 = Instant::now();
            classified = run_sweep(&p, &with_lyapunov, None, &|| {})?;
            pairs.push((wall, t1.elapsed().as_secs_f64()));
            if let (Some(c0), Some(c1), Some(c2)) = (c0, c1, process_cpu_s()) {
                cpu_ratios.push((c2 - c1) / (c1 - c0));
            }
        }
        let ratios: Vec<String> = pairs.iter().map(|(w, l)| format!("{:.2}", l / w)).collect();
        cpu_ratios.sort_by(f64::total_cmp);
        pairs.sort_by(|x, y| (x.1 / x.0).total_cmp(&(y.1 / y.0)));
        let (wall, wall_lyapunov) = pairs[pairs.len() / 2];
        let undetermined = classified
            .iter()
            .filter(|pt| pt.motion_class == gearscope_core::lyapunov::MotionClass::Undetermined)
            .count();
        let steps: f64 = pts
            .iter()
            .map(|pt| {
                let tc = 2.0 * std::f64::consts::PI / pt.omega * 3.0;
                (0.1f64).max(10.0 * tc) / pt.dt
            })
            .sum();
        println!(
            "sweep: {} points, omega 200..{:.0} rad/s, Newmark dt = 2.5e-7 s, t_end = max(0.1 s, 10 Tc): {:.2} s wall, {:.3e} steps ({:.3e} steps/s on {} threads)",
            pts.len(),
            spec.to,
            wall,
            steps,
            steps / wall,
            rayon::current_num_threads()
        );
        println!(
            "sweep with λ1, λ2 and the motion type at every point: {:.2} s wall, {:.2}× the plain sweep (median of {} pairs; ratios {}); {} of {} points undetermined",
            wall_lyapunov,
            wall_lyapunov / wall,
            pairs.len(),
            ratios.join(", "),
            undetermined,
            classified.len()
        );
        if let Some(r) = cpu_ratios.get(cpu_ratios.len() / 2) {
            // CPU time is what each sweep costs, whatever else the machine runs meanwhile.
            println!(
                "CPU time, λ sweep / plain sweep: {r:.2}× (median of {}; {})",
                cpu_ratios.len(),
                cpu_ratios
                    .iter()
                    .map(|r| format!("{r:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Checks `--t-sim` before any work as every command checks its runs: a finite time of at
/// least one revolution, within the cost limits (`CaseSpec::plan`, here of the lockstep
/// measurement, which keeps the most samples); returns the limits.
fn check_t_sim(a: &BenchArgs, p: &Params, omega: f64) -> Result<gearscope_core::sim::CaseLimits> {
    let limits = a.limits.limits()?;
    let t_rev = std::f64::consts::TAU / omega;
    if !(a.t_sim.is_finite() && a.t_sim >= t_rev) {
        bail!(
            "--t-sim = {} is out of range: allowed a finite time of at least one revolution ({t_rev:e} s at ω = {omega} rad/s)",
            gearscope_core::params::echo_f64(a.t_sim)
        );
    }
    let mut spec = CaseSpec::new(omega, a.t_sim, Method::Newmark, 2.5e-7);
    spec.transient_fraction = 0.99;
    spec.limits = limits;
    spec.plan(p).map_err(|e| {
        // The core's advice names simulate's --t-end; here the run length is --t-sim.
        let e = e.with_advice(
            "shorten --t-sim, or raise --max-steps",
            "shorten --t-sim, or raise --max-memory-gb",
        );
        anyhow!(
            "--t-sim = {} s: {e}",
            gearscope_core::params::echo_f64(a.t_sim)
        )
    })?;
    Ok(limits)
}

/// CPU time of this process so far [s] (user + system, all threads), where /proc says it.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let (utime, stime): (f64, f64) = (f.get(11)?.parse().ok()?, f.get(12)?.parse().ok()?);
    // Linux reports clock ticks of 1/100 s (USER_HZ) on every architecture it runs on.
    Some((utime + stime) / 100.0)
}

/// Median render + readback time of each figure view at 1280×800 (draft data, 7 frames).
fn figures() -> Result<ExitCode> {
    use gearscope::figures::{build, scene::SceneRenderer, FigureData, FigureKind, FigureSettings};
    use gearscope_render::{GpuContext, OffscreenTarget, PassFormat};
    let p = Params::default_set();
    let gpu = GpuContext::new_headless()?;
    let samples = gpu.recommended_sample_count();
    println!(
        "figure frame times at 1280×800, {samples}× MSAA, adapter {}",
        gpu.adapter_info()
    );
    let mut renderer = SceneRenderer::new(&gpu, PassFormat::figure(samples), 4)?;
    let target = OffscreenTarget::with_format(&gpu, [1280, 800], renderer.format())?;
    let mut data = FigureData::new(&p, FigureSettings::default());
    for kind in FigureKind::ALL {
        let fig = build(kind, &mut data)?;
        renderer.render_to_image(&gpu, &target, &fig.scene)?; // warm-up: uploads, shader caches
        let mut times: Vec<f64> = (0..7)
            .map(|_| {
                let t0 = Instant::now();
                renderer
                    .render_to_image(&gpu, &target, &fig.scene)
                    .map(|_| t0.elapsed().as_secs_f64() * 1e3)
            })
            .collect::<Result<_, _>>()?;
        times.sort_by(f64::total_cmp);
        println!(
            "{:<18} {:7.1} ms (median of 7; min {:.1}, max {:.1})",
            kind.name(),
            times[3],
            times[0],
            times[6]
        );
    }
    Ok(ExitCode::SUCCESS)
}
