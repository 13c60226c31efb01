//! The `gearscope` command line.

use anyhow::{bail, Context, Result};
use clap::Parser;
use gearscope_core::files::{check_distinct, check_writable, commit_all, AtomicFile};
use gearscope_core::lyapunov::{measure_case, settled_run_length, LyapunovSettings};
use gearscope_core::output::{write_trajectory_row, TRAJECTORY_HEADER};
use gearscope_core::params::{Params, DEFAULT_PARAMS_TOML};
use gearscope_core::sim::{run_case, CaseLimits, CaseSpec};
use gearscope_core::solver::{IntegratorSettings, Method, State};
use gearscope_core::sweep::{run_sweep, SweepSpec};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod bench;
mod cli;
mod map_cmd;
mod slurm_cmd;
mod sweep_shards;

use cli::{
    Cli, Command, FigureArgs, GuiArgs, ModesArgs, ParamArgs, ReproduceArgs, SimulateArgs, SweepArgs,
};

/// Exit codes (README "Exit codes"): 0 done, 1 bad input or a refused/failed write, 2 a usage
/// error of the command line, 3 a run diverged (its outputs hold no numbers for it), 130
/// interrupted.
const EXIT_BAD_INPUT: u8 = 1;
const EXIT_USAGE: u8 = 2;
pub(crate) const EXIT_DIVERGED: u8 = 3;
const EXIT_INTERRUPTED: u8 = 130;

/// A message of at most a few lines: a value echoed from a huge input is cut, not printed whole.
fn clip_message(m: &str) -> String {
    const MAX: usize = 2000;
    if m.len() <= MAX {
        return m.to_string();
    }
    let mut end = MAX;
    while !m.is_char_boundary(end) {
        end -= 1;
    }
    format!("{} … ({} more bytes)", &m[..end], m.len() - end)
}

/// Batch runs allocate and free a few-MB sample buffer per case. glibc maps such blocks
/// afresh each time and returns freed heap to the kernel, so every case paid ~1,000 page
/// faults: a tenth of a sweep's CPU time went to the kernel. Keep them in the heap instead.
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn mallopt(param: std::ffi::c_int, value: std::ffi::c_int) -> std::ffi::c_int;
        }
        const M_TRIM_THRESHOLD: std::ffi::c_int = -1;
        const M_MMAP_THRESHOLD: std::ffi::c_int = -3;
        // SAFETY: mallopt only sets allocator tunables; called before any worker thread.
        unsafe {
            mallopt(M_MMAP_THRESHOLD, 32 << 20);
            mallopt(M_TRIM_THRESHOLD, 1 << 30);
        }
    }
}

fn main() -> ExitCode {
    // Ctrl-C or a termination signal: remove the temporary files of unfinished outputs (the
    // targets keep what they held), then exit.
    let _ = ctrlc::set_handler(|| {
        gearscope_core::files::remove_temporaries();
        eprintln!("gearscope: interrupted; unfinished outputs removed");
        std::process::exit(i32::from(EXIT_INTERRUPTED));
    });
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            // A value that does not parse is bad input (1), like an out-of-range one; a flag
            // that does not exist or is missing is a usage error (2).
            return if e.kind() == clap::error::ErrorKind::ValueValidation {
                ExitCode::from(EXIT_BAD_INPUT)
            } else if e.use_stderr() {
                ExitCode::from(EXIT_USAGE)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.command.unwrap_or(Command::Gui(GuiArgs::default())) {
        Command::Gui(a) => gui(a),
        Command::Simulate(a) => simulate(a),
        Command::Sweep(a) => {
            keep_freed_memory();
            sweep(a)
        }
        Command::Params(a) => print_params(a),
        Command::Modes(a) => modes(a),
        Command::Bench(a) => {
            if a.figures {
                quiet_xdg_runtime_dir();
            }
            bench::run(a)
        }
        Command::Figure(a) => figure(a),
        Command::Reproduce(a) => reproduce(a),
        Command::Map(a) => {
            keep_freed_memory();
            map_cmd::map(a)
        }
        Command::Merge(a) => map_cmd::merge(a),
        Command::Slurm(cli::SlurmCommand::Map(a)) => slurm_cmd::slurm_map(a),
        Command::Slurm(cli::SlurmCommand::Sweep(a)) => slurm_cmd::slurm_sweep(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", clip_message(&format!("{e:#}")));
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}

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

fn simulate(a: SimulateArgs) -> Result<ExitCode> {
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
        summary.delta_min,
        summary.delta_max,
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

/// The exponents' settings of `--lyapunov …`, checked before any work (None without it).
/// The binary's commit (build.rs), for sidecars.
pub(crate) fn figures_commit() -> &'static str {
    gearscope::figures::COMMIT
}

/// `template` with the run rules of the command line: run length, integrator, model, λ.
pub(crate) fn run_rules(
    a: &cli::RunRuleArgs,
    p: &Params,
    template: SweepSpec,
) -> Result<SweepSpec> {
    let spec = SweepSpec {
        omega: a.omega,
        model: a.model,
        integrator: IntegratorSettings {
            method: a.method,
            dt: a.dt,
            rtol: a.rtol,
        },
        t_min: a.t_min,
        periods: a.periods,
        transient_fraction: a.transient,
        limits: a.limits.limits()?,
        ..template
    };
    Ok(SweepSpec {
        // λ1 and λ2: what the classifier needs.
        // On unless turned off, for the model and method the exponents are defined for; asked
        // for explicitly elsewhere, it is refused with the reason.
        lyapunov: lyapunov_settings(
            !a.no_lyapunov
                && (a.lyapunov
                    || (spec.integrator.method == Method::Newmark
                        && p.options.mesh_damping_in_backlash)),
            a.lyapunov_method,
            a.lyapunov_time,
            &spec.integrator,
            p,
            &spec.limits,
        )?
        .map(|l| LyapunovSettings {
            exponents: 2,
            settle_limit: a.settle_limit,
            ..l
        }),
        ..spec
    })
}

fn lyapunov_settings(
    on: bool,
    method: gearscope_core::lyapunov::LyapunovMethod,
    time: Option<f64>,
    integrator: &IntegratorSettings,
    p: &Params,
    limits: &CaseLimits,
) -> Result<Option<LyapunovSettings>> {
    if !on {
        return Ok(None);
    }
    if integrator.method != Method::Newmark {
        bail!(
            "--lyapunov measures the exponents of the Newmark trajectory: use --method newmark (not {})",
            integrator.method
        );
    }
    if !p.options.mesh_damping_in_backlash {
        bail!("--lyapunov needs options.mesh_damping_in_backlash = true: without mesh damping in the gap the vector field jumps at δ = ±b, and the exponents would need saltation matrices, which gearscope does not apply");
    }
    if let Some(t) = time {
        if !(t.is_finite() && t > 0.0 && t / integrator.dt <= limits.max_steps) {
            bail!("--lyapunov-time = {t} is out of range: allowed a finite time > 0 s of at most --max-steps steps");
        }
    }
    Ok(Some(LyapunovSettings {
        method,
        measure_s: time,
        ..LyapunovSettings::default()
    }))
}

fn sweep(a: SweepArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let spec = sweep_shards::sweep_spec_of(&a, &p)?;
    // Every check before any work (and before anything is created on disk).
    spec.validate(&p)?;
    if let Some(shard) = &a.shard {
        return sweep_shards::sweep_shard(&a, &p, &spec, shard);
    }
    // The output set is opened (and locked) before the work, so a second sweep into the same
    // directory is refused at once.
    let set = gearscope_core::files::OutputSet::create(&a.out, a.output.policy(), "sweep.json")?;
    let bar = indicatif::ProgressBar::new(spec.points as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} points ({eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let start = std::time::Instant::now();
    let points = run_sweep(&p, &spec, None, &|| bar.inc(1))?;
    bar.finish_and_clear();
    gearscope_core::output::write_sweep(set, &spec, &points)?;
    let diverged = points.iter().filter(|x| x.diverged.is_some()).count();
    eprintln!(
        "{} points of {} in {:.2} s -> {}{}",
        points.len(),
        spec.param,
        start.elapsed().as_secs_f64(),
        a.out.display(),
        if diverged > 0 {
            format!(" ({diverged} diverged: marked in points.csv, without statistics, and left out of the other files)")
        } else {
            String::new()
        }
    );
    Ok(if diverged > 0 {
        ExitCode::from(EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    })
}

fn print_params(a: ParamArgs) -> Result<ExitCode> {
    if a.params.is_none() && a.set.is_empty() {
        print!("{DEFAULT_PARAMS_TOML}");
    } else {
        print!("{}", a.load()?.to_toml_string());
    }
    Ok(ExitCode::SUCCESS)
}

fn modes(a: ModesArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    if !(a.omega.is_finite() && a.omega > 0.0) {
        bail!(
            "--omega = {} is out of range: allowed a finite speed > 0 rad/s",
            a.omega
        );
    }
    let f = gearscope_core::model::Forcing::new(&p, a.omega);
    let tau = 2.0 * std::f64::consts::PI;
    let revs = p.gear.z2 / gearscope_core::analysis::gcd(p.gear.z1, p.gear.z2);
    let tc = tau / a.omega * revs as f64;
    let st = gearscope_core::linear::static_equilibrium(&p);
    let modes = gearscope_core::linear::natural_modes(&p);
    if a.json {
        let j = serde_json::json!({
            "omega1": a.omega, "omega2": f.omega2, "f_r": a.omega / tau, "f_m": f.omega_mesh / tau,
            "common_period": tc, "revolutions_per_common_period": revs,
            "static": st, "modes": modes,
        });
        println!("{}", serde_json::to_string_pretty(&j)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "omega1 = {:.6} rad/s   omega2 = {:.6} rad/s",
        a.omega, f.omega2
    );
    println!(
        "f_r = {:.6} Hz   f_m = z1 f_r = {:.6} Hz",
        a.omega / tau,
        f.omega_mesh / tau
    );
    println!("common period Tc = {tc:.6e} s ({revs} driving-gear revolutions)");
    println!(
        "static equilibrium (drive-flank contact, rho = 0): mesh force {:.3} N, delta = {:.4e} m, y1 = {:.4e} m, theta1 = {:.4e} rad, y2 = {:.4e} m, theta2 = {:.4e} rad",
        st.mesh_force, st.delta, st.q[0], st.q[1], st.q[2], st.q[3]
    );
    println!("linearised natural modes (rho = 0, teeth in contact):");
    println!(
        "  {:>12} {:>12} {:>14}   shape [y1, rb1*theta1, y2, rb2*theta2]",
        "rad/s", "Hz", "z1*omega1 at"
    );
    for m in &modes {
        println!(
            "  {:>12.2} {:>12.2} {:>11.1} rad/s   [{:+.3}, {:+.3}, {:+.3}, {:+.3}]",
            m.omega,
            m.hz,
            m.mesh_resonance_speed,
            m.shape[0],
            m.shape[1] * p.gear.rb1,
            m.shape[2],
            m.shape[3] * p.gear.rb2
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn figure(a: FigureArgs) -> Result<ExitCode> {
    use gearscope::figures::{
        build, render_figure, scene::SceneRenderer, FigureData, FigureFiles, FigureKind,
        FigureSettings, ImageFormat,
    };
    let p = a.params.load()?;
    let kinds: Vec<FigureKind> = if a.name == "all" {
        FigureKind::ALL.to_vec()
    } else {
        match FigureKind::ALL.iter().find(|k| k.name() == a.name) {
            Some(k) => vec![*k],
            None => bail!(
                "unknown figure `{}`; allowed: {}, all",
                a.name,
                FigureKind::ALL
                    .iter()
                    .map(|k| k.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    };
    for (name, v, lo, hi) in [
        ("--width", a.width, 64, 8192),
        ("--height", a.height, 64, 8192),
    ] {
        if !(lo..=hi).contains(&v) {
            bail!("{name} = {v} is out of range: allowed {lo} to {hi} pixels");
        }
    }
    // Formats: --format, else the one figure's --out extension, else PNG.
    let mut formats: Vec<ImageFormat> = Vec::new();
    for f in &a.format {
        if !formats.contains(f) {
            formats.push(*f);
        }
    }
    // One figure into a file (not a directory) names its format by the extension.
    let single_file = a.name != "all" && !a.out.is_dir();
    let out_format = single_file.then(|| ImageFormat::of_path(&a.out)).flatten();
    if single_file && out_format.is_none() {
        bail!(
            "--out {}: a figure is written as a .png, .svg or .pdf file (its .csv and .json go beside it) or into a directory",
            a.out.display()
        );
    }
    match (out_format, formats.is_empty()) {
        (Some(f), true) => formats.push(f),
        (Some(f), false) if !formats.contains(&f) => bail!(
            "--out {} is a .{} file but --format asks for {}: name a file of one of them, or a directory",
            a.out.display(),
            f.extension(),
            formats.iter().map(|f| f.extension()).collect::<Vec<_>>().join(", ")
        ),
        (None, true) => formats.push(ImageFormat::Png),
        _ => {}
    }
    let print = match &a.size {
        Some(text) => Some(gearscope::figures::PrintSize::parse(text, a.dpi, a.footer)?),
        // A vector figure has a physical size: the two-column one unless told (and then
        // every format of the run has it, so they share one layout).
        None if formats.iter().any(|f| f.is_vector()) => {
            if formats.contains(&ImageFormat::Png) {
                eprintln!(
                    "note: a vector format without --size: every format at two-column size (170x105mm; the PNG at 300 dpi, not --width × --height)"
                );
            }
            Some(gearscope::figures::PrintSize::parse(
                "two-column",
                a.dpi,
                a.footer,
            )?)
        }
        None => None,
    };
    if !(a.omega.is_finite() && a.omega > 0.0) {
        bail!(
            "--omega = {} is out of range: allowed a finite speed > 0 rad/s",
            a.omega
        );
    }
    if !(a.time.is_finite() && a.time >= 0.0) {
        bail!(
            "--time = {} is out of range: allowed a finite time >= 0 s",
            a.time
        );
    }
    if !(a.exaggeration.is_finite() && (1.0..=1000.0).contains(&a.exaggeration)) {
        bail!(
            "--exaggeration = {} is out of range: allowed 1 to 1000",
            a.exaggeration
        );
    }
    if let Some(n) = a.section_points {
        if !(1..=1000).contains(&n) {
            bail!("--section-points = {n} is out of range: allowed 1 to 1000 points per parameter value");
        }
    }
    if let Some(f) = a.f_max {
        if !(f.is_finite() && f > 0.0) {
            bail!("--f-max = {f} is out of range: allowed a finite frequency > 0 Hz");
        }
    }
    if !(a.dt.is_finite() && a.dt > 0.0) {
        bail!(
            "--dt = {} is out of range: allowed a finite step > 0 s",
            a.dt
        );
    }
    let policy = a.output.policy();
    // Where the files go, checked before any work: `all` writes one set (a directory, complete
    // or not at all); one figure writes NAME.<format> with NAME.csv and NAME.json beside it.
    let single_stem: Option<PathBuf> = if a.name == "all" {
        if a.out.is_dir() && !policy.force {
            bail!("{} exists: pass --force to replace it", a.out.display());
        }
        if a.out.exists() && !a.out.is_dir() {
            bail!(
                "--out {} is not a directory (figure all writes one)",
                a.out.display()
            );
        }
        None
    } else {
        let stem = if a.out.is_dir() {
            // An existing directory: the figure goes in as NAME.<format>.
            a.out.join(&a.name)
        } else {
            // Every other check has passed: the folder may be created now.
            if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
            }
            a.out.with_extension("")
        };
        let paths = FigureFiles::paths(&stem, &formats);
        let names: Vec<String> = paths
            .iter()
            .map(|p| {
                let ext = p.extension().map(|e| e.to_string_lossy().to_uppercase());
                format!("the {}", ext.unwrap_or_default())
            })
            .collect();
        let named: Vec<(&str, &Path)> = names
            .iter()
            .zip(&paths)
            .map(|(n, p)| (n.as_str(), p.as_path()))
            .collect();
        check_distinct(&named)?;
        for f in &paths {
            check_writable(f, policy)?;
        }
        Some(stem)
    };
    // The GPU only for PNG: vector figures need no adapter.
    let mut raster = if formats.contains(&ImageFormat::Png) {
        quiet_xdg_runtime_dir();
        let gpu = gearscope_render::GpuContext::new_headless()?;
        if a.verbose {
            eprintln!("adapter: {}", gpu.adapter_info());
        }
        let format = gearscope_render::PassFormat::figure(gpu.recommended_sample_count());
        let renderer = SceneRenderer::new(&gpu, format, 4)?;
        Some((gpu, renderer))
    } else {
        None
    };
    let settings = FigureSettings {
        quality: a.quality,
        omega: a.omega,
        time: a.time,
        method: a.method,
        dt: a.dt,
        exaggeration: a.exaggeration,
        amplitude: if a.log_amplitude {
            gearscope::figures::AmplitudeScale::Log
        } else {
            a.amplitude
        },
        waterfall_view: a.view,
        f_max_hz: a.f_max,
        section: a.section,
        section_points: a.section_points,
        lyapunov: a.lyapunov,
    };
    let mut data = FigureData::new(&p, settings);
    let start = std::time::Instant::now();
    let mut set = match single_stem {
        None => Some(gearscope_core::files::OutputSet::create(
            &a.out,
            policy,
            "figures.json",
        )?),
        Some(_) => None,
    };
    for kind in &kinds {
        let t0 = std::time::Instant::now();
        let fig =
            build(*kind, &mut data).with_context(|| format!("computing figure {}", kind.name()))?;
        let compute = t0.elapsed().as_secs_f64();
        let files = render_figure(
            raster.as_mut().map(|(g, r)| (&*g, r)),
            &fig,
            &data,
            [a.width, a.height],
            print,
            &formats,
        )
        .with_context(|| format!("rendering figure {}", kind.name()))?;
        match (&mut set, &single_stem) {
            (Some(set), _) => files.write_into(set, kind.name())?,
            (None, Some(stem)) => files.write(stem, policy)?,
            (None, None) => unreachable!("either a set or one file"),
        }
        if a.verbose {
            eprintln!(
                "{:<18} compute {compute:7.2} s  render {:6.1} ms",
                kind.name(),
                files.render_s * 1e3,
            );
        }
    }
    if let Some(set) = set {
        let manifest = serde_json::json!({
            "figures": kinds.iter().map(|k| k.name()).collect::<Vec<_>>(),
            "version": env!("CARGO_PKG_VERSION"),
            "commit": gearscope::figures::COMMIT,
        });
        set.commit(manifest)?;
    }
    eprintln!(
        "{} figure(s) in {:.1} s -> {}",
        kinds.len(),
        start.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `gearscope reproduce`: the comparison with the paper, written as one Markdown file.
fn reproduce(a: ReproduceArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let policy = a.output.policy();
    check_writable(&a.out, policy)?;
    let start = std::time::Instant::now();
    let reports = gearscope::reproduce::compare(&p, a.quality)?;
    let quality = match a.quality {
        gearscope::figures::Quality::Paper => "paper",
        gearscope::figures::Quality::Draft => "draft",
    };
    let command = if a.params.is_default() {
        format!("gearscope reproduce --quality {quality}")
    } else {
        format!("gearscope reproduce --quality {quality} (with other parameters)")
    };
    let text = gearscope::reproduce::markdown(&reports, a.quality, &command, a.params.is_default());
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    gearscope_core::files::write_file(&a.out, policy, |w| w.write_all(text.as_bytes()))?;
    let rows: Vec<_> = reports.iter().flat_map(|r| &r.rows).collect();
    let agree = rows
        .iter()
        .filter(|r| r.verdict == gearscope::reproduce::Verdict::Agree)
        .count();
    eprintln!(
        "{} statements, {agree} agree, in {:.1} s -> {}",
        rows.len(),
        start.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Mesa's window-system code complains when XDG_RUNTIME_DIR is unset (as in CI); give it a
/// private directory so the complaint does not hide real messages.
fn quiet_xdg_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("gearscope-xdg-{}", std::process::id()));
    if std::fs::create_dir_all(&dir).is_ok() {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

/// `gearscope gui`: the window, with the remembered state unless automated or told not to.
fn gui(a: GuiArgs) -> Result<ExitCode> {
    use gearscope::app::script::{check_script, parse_script};
    use gearscope::app::state::{load_state, state_file_path, SliderKey};
    let automated = a.frames.is_some() || a.bench_ui;
    if a.screenshot.is_some() && a.frames.is_none() {
        bail!("--screenshot needs --frames N (the screenshot is taken after the last frame)");
    }
    if a.frames == Some(0) {
        bail!("--frames = 0 is out of range: allowed 1 or more");
    }
    let state_file = if a.no_state { None } else { state_file_path() };
    let mut messages = Vec::new();
    let (mut state, msg) = match (&state_file, automated) {
        // Automated runs start from the defaults so that they are reproducible.
        (Some(path), false) => load_state(path),
        _ => (Default::default(), None),
    };
    messages.extend(msg);
    if a.params.params.is_some() || !a.params.set.is_empty() {
        state.params = a.params.load()?;
        if let Some(p) = &a.params.params {
            state.last_params_file = Some(p.clone());
        }
    }
    if let Some(w) = a.omega {
        state
            .set_slider(SliderKey::Omega, w)
            .map_err(|e| anyhow::anyhow!("--omega: {e}"))?;
    }
    if a.bench_ui {
        state.layout.window_size_px = [1280, 800];
    }
    let script = a
        .script
        .iter()
        .map(|s| parse_script(s))
        .collect::<Result<Vec<_>, _>>()?;
    check_script(&state, &script).context("--script")?;
    if let Some(frames) = a.frames {
        if let Some(late) = script.iter().find(|s| s.frame >= frames) {
            bail!(
                "--script: frame={} is never reached: --frames {frames} runs frames 0 to {}",
                late.frame,
                frames.saturating_sub(1)
            );
        }
    }
    let write_policy = a.output.policy();
    if let Some(path) = &a.screenshot {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        check_writable(path, write_policy)?;
    }
    quiet_xdg_runtime_dir();
    let opts = gearscope::app::GuiOptions {
        state,
        state_file: if automated { None } else { state_file },
        frames: a.frames,
        screenshot: a.screenshot,
        script,
        bench: a.bench_ui,
        messages,
        write_policy,
    };
    if let Some(report) = gearscope::app::run(opts)? {
        print!("{report}");
    }
    Ok(ExitCode::SUCCESS)
}
