//! The command line's arguments: one struct per command, and the groups they share (the
//! parameter set, the output policy, the size limits).

use anyhow::{bail, Result};
use clap::{Args, Parser, Subcommand};
use gearscope_core::files::WritePolicy;
use gearscope_core::lyapunov::LyapunovMethod;
use gearscope_core::model::ModelKind;
use gearscope_core::params::{Params, DEFAULT_OMEGA_RAD_S};
use gearscope_core::sim::CaseLimits;
use gearscope_core::solver::Method;
use gearscope_core::sweep::{SweepSpec, OMEGA};
use std::path::PathBuf;

/// A number flag as written: one that an f64 cannot hold (`1e-400`, `1e309`) is an error, not
/// 0 or infinity.
pub(crate) fn exact_f64(text: &str) -> Result<f64, String> {
    gearscope_core::params::parse_f64_exact(text).map_err(|why| format!("`{text}`: {why}"))
}

/// A speed ω [rad/s]: read exactly and checked against the registry's range, so every
/// command's `--omega` is refused in one place with one message.
pub(crate) fn omega_value(text: &str) -> Result<f64, String> {
    let x = exact_f64(text)?;
    gearscope_core::params::OMEGA
        .check(x)
        .map_err(|e| e.to_string())
}

#[derive(Parser)]
#[command(
    name = "gearscope",
    version,
    about = "Nonlinear dynamics of a 4-DOF lateral-torsional spur-gear pair"
)]
pub(crate) struct Cli {
    /// Without a subcommand the interactive window opens (`gearscope gui`).
    #[command(subcommand)]
    pub(crate) command: Option<Command>,
}

#[derive(Args, Clone, Default)]
pub(crate) struct ParamArgs {
    /// Parameter file (TOML, the sections and keys of `gearscope params`); default: built-in set.
    #[arg(long, conflicts_with = "preset")]
    pub(crate) params: Option<PathBuf>,
    /// A built-in set instead of a file: default, ks1990 (Kahraman and Singh's single-DOF
    /// pair, `--model sdof`), sdof-tvms (the same with k(t)), duffing (`--model duffing`).
    #[arg(long)]
    pub(crate) preset: Option<String>,
    /// Override one key, e.g. --set mesh.b=3e-5 (repeatable, applied in order).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub(crate) set: Vec<String>,
}

impl ParamArgs {
    pub(crate) fn load(&self) -> Result<Params> {
        let mut p = match (&self.params, &self.preset) {
            (Some(path), _) => Params::from_file(path)?,
            (None, Some(name)) => Params::preset(name)?,
            (None, None) => Params::default_set(),
        };
        p.apply_overrides(&self.set)?;
        Ok(p)
    }

    /// The built-in set, unchanged.
    pub(crate) fn is_default(&self) -> bool {
        self.params.is_none() && self.preset.is_none() && self.set.is_empty()
    }
}

/// What may happen to existing outputs (one policy for every command; README "Files").
#[derive(Args, Clone, Copy, Default)]
pub(crate) struct OutputArgs {
    /// Replace existing output files and directories (without it, an existing output is an
    /// error before any work starts).
    #[arg(long)]
    pub(crate) force: bool,
}

impl OutputArgs {
    pub(crate) fn policy(self) -> WritePolicy {
        WritePolicy { force: self.force }
    }
}

/// How much one case may take before it is refused (checked before any work starts).
#[derive(Args, Clone, Copy)]
pub(crate) struct LimitArgs {
    /// Most integration steps of one case.
    #[arg(value_parser = exact_f64, long, default_value_t = CaseLimits::DEFAULT_MAX_STEPS)]
    pub(crate) max_steps: f64,
    /// Most memory [GB] of one case's steady-window samples.
    #[arg(value_parser = exact_f64, long, default_value_t = CaseLimits::DEFAULT_MAX_MEMORY_BYTES / 1e9)]
    pub(crate) max_memory_gb: f64,
}

impl LimitArgs {
    pub(crate) fn limits(self) -> Result<CaseLimits> {
        if !(self.max_steps.is_finite() && self.max_steps >= 1.0) {
            bail!(
                "--max-steps = {} is out of range: allowed a finite number >= 1",
                gearscope_core::params::echo_f64(self.max_steps)
            );
        }
        if !(self.max_memory_gb.is_finite() && self.max_memory_gb > 0.0) {
            bail!(
                "--max-memory-gb = {} is out of range: allowed a finite number > 0",
                gearscope_core::params::echo_f64(self.max_memory_gb)
            );
        }
        Ok(CaseLimits {
            max_steps: self.max_steps,
            max_memory_bytes: self.max_memory_gb * 1e9,
        })
    }
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Simulate one case and write the trajectory CSV and a summary JSON.
    Simulate(SimulateArgs),
    /// Sweep ω or any parameter: bifurcation, waterfall and impact-regime data.
    Sweep(SweepArgs),
    /// Print the parameter file (the built-in default, or the one given, validated).
    Params(ParamArgs),
    /// Derived quantities: speeds, frequencies, common period, static mesh force, linear modes.
    Modes(ModesArgs),
    /// The mesh stiffness over one mesh cycle: mean, min, max, harmonics and their source.
    Stiffness(StiffnessArgs),
    /// The gear geometry: radii, contact ratio and the ISO 6336-1 mean mesh stiffness.
    Geometry(GeometryArgs),
    /// The single-DOF (Kahraman–Singh) equivalent of a gear pair: m_e, k, b, ζ, F_m, F_a, Ω.
    SdofOf(SdofOfArgs),
    /// A periodic orbit by Newton shooting: its Floquet multipliers, stability, contact events.
    Orbit(OrbitArgs),
    /// Continue a branch of periodic orbits in ω or a key (pseudo-arclength, through folds):
    /// branch.csv, special_points.csv (folds, period doublings, Neimark–Sacker, grazings).
    Continue(ContinueArgs),
    /// Basins of attraction over a grid of two state coordinates: attractors, fractions ± SE,
    /// basins.csv/json, a figure.
    Basins(crate::commands::basins::BasinsArgs),
    /// Benchmark the integrators and the 200-point ω sweep.
    Bench(crate::commands::bench::BenchArgs),
    /// Render one of the paper's figures (or `all`) headlessly to PNG, with CSV and JSON beside it.
    Figure(FigureArgs),
    /// The paper's statements about its Figs. 2–11 beside what gearscope computes (Markdown).
    Reproduce(ReproduceArgs),
    /// The interactive window (the default): sliders, live views, sweeps, exports.
    Gui(GuiArgs),
    /// A regime map over two parameters: impact type, motion type, λ1, RMS per cell.
    Map(MapArgs),
    /// Join the shards of a map (`map --shard K/N`) into map.csv, map.json and the figures, or
    /// those of a sweep (`sweep --shard K/N`) into its files.
    Merge(MergeArgs),
    /// Run a map or a sweep on a Slurm cluster: a job array of shards and a dependent merge.
    #[command(subcommand)]
    Slurm(SlurmCommand),
}

/// What `orbit` and `continue` share.
#[derive(Args)]
pub(crate) struct OrbitCommon {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// The model (default: the one the set is for: 4dof, or sdof/duffing for a reduced set).
    #[arg(long, value_enum)]
    pub(crate) model: Option<ModelKind>,
    /// The orbit's period in forcing periods Tc (the common period of mesh and shafts; 2π/Ω
    /// for the reduced models).
    #[arg(long, default_value_t = 1)]
    pub(crate) periods: usize,
    /// Newton's start: `simulate` (a run from the static equilibrium, or rest) or an
    /// orbit.json whose `state0` is taken.
    #[arg(long, default_value = "simulate")]
    pub(crate) guess: String,
    /// Orbit periods the `simulate` guess runs first.
    #[arg(long, default_value_t = 60)]
    pub(crate) transient_periods: usize,
    /// Multiple-shooting segments (default: from the growth of one period, ≤ 10³ a segment).
    #[arg(long)]
    pub(crate) segments: Option<usize>,
    /// Largest step [s] (default: the model's, as `simulate`; whole steps a period).
    #[arg(value_parser = exact_f64, long)]
    pub(crate) dt: Option<f64>,
    /// Newton converges when the largest residual entry (scaled units) is below this.
    #[arg(value_parser = exact_f64, long, default_value_t = 1e-8)]
    pub(crate) tolerance: f64,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

#[derive(Args)]
pub(crate) struct OrbitArgs {
    #[command(flatten)]
    pub(crate) common: OrbitCommon,
    /// Driving-gear speed ω [rad/s] (Ω for sdof and duffing); default 1000 (1).
    #[arg(value_parser = omega_value, long)]
    pub(crate) omega: Option<f64>,
    /// Write the orbit (state0, period_s, residual, multipliers, stable, events, …) as JSON.
    #[arg(long, value_name = "orbit.json")]
    pub(crate) out: Option<PathBuf>,
    /// Print that JSON instead of the table.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args)]
pub(crate) struct ContinueArgs {
    #[command(flatten)]
    pub(crate) common: OrbitCommon,
    /// `omega` or a parameter key (mesh.b, mesh.er, …).
    #[arg(long, default_value = OMEGA)]
    pub(crate) param: String,
    /// Where the branch starts (its first orbit is found there) …
    #[arg(value_parser = exact_f64, long, allow_negative_numbers = true)]
    pub(crate) from: f64,
    /// … and the end it continues towards (through folds, wherever the branch turns).
    #[arg(value_parser = exact_f64, long, allow_negative_numbers = true)]
    pub(crate) to: f64,
    /// Speed [rad/s] when the parameter is not ω.
    #[arg(value_parser = omega_value, long)]
    pub(crate) omega: Option<f64>,
    /// Largest arclength step, in units of the range (default 0.01).
    #[arg(value_parser = exact_f64, long)]
    pub(crate) ds_max: Option<f64>,
    #[arg(long, default_value_t = 5000)]
    pub(crate) max_points: usize,
    /// Output directory: branch.csv, special_points.csv, branch.json.
    #[arg(long)]
    pub(crate) out: PathBuf,
}

#[derive(Args, Default)]
pub(crate) struct GuiArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Driving-gear speed ω [rad/s] to start at (default: the remembered one, else 2000); for
    /// a reduced set (--preset ks1990, duffing) Ω, default 1.
    #[arg(value_parser = omega_value, long)]
    pub(crate) omega: Option<f64>,
    /// Run this many frames, then exit (automation).
    #[arg(long)]
    pub(crate) frames: Option<u64>,
    /// Save the whole window as PNG after the last frame (needs --frames).
    #[arg(long, value_name = "FILE.png")]
    pub(crate) screenshot: Option<PathBuf>,
    /// A scripted change, e.g. --script "frame=30:mesh.b=3e-5,omega=3000" (repeatable).
    #[arg(long, value_name = "frame=N:KEY=VALUE[,KEY=VALUE]")]
    pub(crate) script: Vec<String>,
    /// Measure responsiveness (frame times, slider change to new steady state, frames while
    /// a sweep runs) at 1280×800, print it and exit.
    #[arg(long)]
    pub(crate) bench_ui: bool,
    /// Neither read nor write the remembered window state.
    #[arg(long)]
    pub(crate) no_state: bool,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

#[derive(Args)]
pub(crate) struct FigureArgs {
    /// validation, waterfall-omega, bifurcation-omega, impact-omega, waterfall-b, bifurcation-b,
    /// impact-b, waterfall-er, bifurcation-er, impact-er, phase, gears, map-omega-b,
    /// map-omega-er, stiffness, ks-frc, or all.
    pub(crate) name: String,
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Output file NAME.png, NAME.svg or NAME.pdf (one figure; an existing directory takes
    /// NAME.<format>) or directory (`all`). The CSV and JSON go beside it.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Image formats, comma-separated: png, svg, pdf (default: the --out file's extension,
    /// else png). A vector format without --size is set at two-column size (170x105mm).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub(crate) format: Vec<gearscope::figures::ImageFormat>,
    /// Width [px] of a screen-sized figure (without --size).
    #[arg(long, default_value_t = 1280)]
    pub(crate) width: u32,
    /// Height [px] of a screen-sized figure (without --size).
    #[arg(long, default_value_t = 800)]
    pub(crate) height: u32,
    /// Printed size: WIDTHxHEIGHTmm (e.g. 170x110mm), `one-column` (85x60mm) or `two-column`
    /// (170x105mm). Text is then set in points (7 pt ticks) and the PNG has --dpi pixels per
    /// inch; the run settings go to the JSON sidecar (and under the plot with --footer).
    #[arg(long, conflicts_with_all = ["width", "height"])]
    pub(crate) size: Option<String>,
    /// Pixels per inch of a --size PNG.
    #[arg(value_parser = exact_f64, long, default_value_t = 300.0, requires = "size")]
    pub(crate) dpi: f64,
    /// Print the run settings under a --size figure too.
    #[arg(long, requires = "size")]
    pub(crate) footer: bool,
    /// No figure title, and no room kept for it (for journals that set the caption
    /// themselves); the JSON sidecar keeps the title and says it was left out. A printed
    /// figure's option: with --size, or a vector format (two-column by default).
    #[arg(long)]
    pub(crate) no_title: bool,
    #[arg(long, value_enum, default_value_t = gearscope::figures::Quality::Draft)]
    pub(crate) quality: gearscope::figures::Quality,
    /// Speed [rad/s] of the b and e_r sweeps and of the phase, gears and validation figures.
    #[arg(value_parser = omega_value, long, default_value_t = DEFAULT_OMEGA_RAD_S)]
    pub(crate) omega: f64,
    /// Time [s] of the gears still (default: the end of the run).
    #[arg(value_parser = exact_f64, long, default_value_t = 0.0)]
    pub(crate) time: f64,
    #[arg(long, value_enum, default_value_t = Method::Newmark)]
    pub(crate) method: Method,
    #[arg(value_parser = exact_f64, long, default_value_t = 2.5e-7)]
    pub(crate) dt: f64,
    /// Factor on the dynamic displacements in the gears view (1: true scale).
    #[arg(value_parser = exact_f64, long, default_value_t = 1.0)]
    pub(crate) exaggeration: f64,
    /// Waterfall amplitude scale: `db` (re 1 µm or 1 mrad, 60 dB range), `log` (4 decades)
    /// or `linear`.
    #[arg(long, value_enum, default_value_t = gearscope::figures::AmplitudeScale::Db)]
    pub(crate) amplitude: gearscope::figures::AmplitudeScale,
    /// The same as `--amplitude log` (kept for scripts).
    #[arg(long, conflicts_with = "amplitude")]
    pub(crate) log_amplitude: bool,
    /// Waterfall view: `auto` (the colour map in print, 3-D on screen), `paper` (3-D, front
    /// right, above) or `top` (a colour map, nothing hidden).
    #[arg(long, value_enum, default_value_t = gearscope::figures::WaterfallView::Auto)]
    pub(crate) view: gearscope::figures::WaterfallView,
    /// Highest waterfall frequency [Hz].
    #[arg(value_parser = exact_f64, long)]
    pub(crate) f_max: Option<f64>,
    /// Poincaré section of the bifurcation diagrams: `tc` (once per common period, the
    /// stroboscopic map of the forcing) or `revolution`.
    #[arg(long, value_enum, default_value_t = gearscope_core::sweep::Section::Tc)]
    pub(crate) section: gearscope_core::sweep::Section,
    /// Section points per parameter value (each sweep point's steady window is lengthened
    /// to hold them; 1 to 1000; default 30 at paper quality, 10 at draft).
    #[arg(long)]
    pub(crate) section_points: Option<usize>,
    /// Cells of the regime maps (`map-omega-b`, `map-omega-er`), NXxNY: ω across, the other
    /// parameter up; 2 to 256 each (default 16x8 at draft quality, 30x18 at paper; 64x48 for
    /// a finer map takes about 5.7× as long).
    #[arg(long, value_name = "NXxNY")]
    pub(crate) map_cells: Option<String>,
    /// Measure λ1 at every sweep point (Newmark): the bifurcation figures gain a strip of λ1
    /// coloured by motion type (slower: see README "Lyapunov exponents").
    #[arg(long)]
    pub(crate) lyapunov: bool,
    /// Print the adapter and per-figure timings.
    #[arg(long)]
    pub(crate) verbose: bool,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

#[derive(Args)]
pub(crate) struct ReproduceArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Where to write the report (Markdown); without it the report goes to standard output.
    /// The maintainer regenerates the committed one with `--out docs/REPRODUCTION.md --force`.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = gearscope::figures::Quality::Paper)]
    pub(crate) quality: gearscope::figures::Quality,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

#[derive(Args)]
pub(crate) struct SimulateArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Driving-gear speed ω1 [rad/s].
    #[arg(value_parser = omega_value, long)]
    pub(crate) omega: f64,
    /// Run length [s].
    #[arg(value_parser = exact_f64, long)]
    pub(crate) t_end: f64,
    /// Step [s] (Newmark, RK4), or output sampling interval (adaptive). Shortened slightly so
    /// that a revolution is a whole number of steps. Default 2.5e-7 s; for sdof and duffing
    /// (in 1/ω_n) 128 steps a period of the faster of Ω and 1.
    #[arg(value_parser = exact_f64, long)]
    pub(crate) dt: Option<f64>,
    #[arg(long, value_enum, default_value_t = Method::Newmark)]
    pub(crate) method: Method,
    /// Relative tolerance of the adaptive method.
    #[arg(value_parser = exact_f64, long, default_value_t = 1e-9)]
    pub(crate) rtol: f64,
    #[arg(long, value_enum, default_value_t = ModelKind::LateralTorsional)]
    pub(crate) model: ModelKind,
    /// Initial state, e.g. y1=1e-6,theta1=0,dy1=0 (keys y1 theta1 y2 theta2 dy1 dtheta1 dy2 dtheta2); default rest.
    #[arg(long)]
    pub(crate) initial: Option<String>,
    /// Share of the run discarded as transient.
    #[arg(value_parser = exact_f64, long, default_value_t = 0.6)]
    pub(crate) transient: f64,
    /// Trajectory CSV.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Write every N-th step to the trajectory CSV (default: 32 rows a mesh period for the
    /// fixed-step methods, every step for the adaptive one; 1: every step).
    #[arg(long)]
    pub(crate) every: Option<u64>,
    /// Summary JSON (steady-window statistics, impact classes, spectral peaks).
    #[arg(long)]
    pub(crate) summary: Option<PathBuf>,
    /// Measure the Lyapunov exponents along the run (after its transient) and classify the
    /// motion: the summary gains a `lyapunov` object (Newmark only).
    #[arg(long, conflicts_with = "no_lyapunov")]
    pub(crate) lyapunov: bool,
    /// Do not measure them (the default for `simulate`).
    #[arg(long)]
    pub(crate) no_lyapunov: bool,
    /// Time measured for the exponents after the transient [s] (default: the length of the
    /// steady window).
    #[arg(value_parser = exact_f64, long)]
    pub(crate) lyapunov_time: Option<f64>,
    /// `tangent` (every exponent, from the Newmark step's tangent map) or `two-trajectories`
    /// (λ1 alone, Benettin's estimate).
    #[arg(long, value_enum, default_value_t = LyapunovMethod::Tangent)]
    pub(crate) lyapunov_method: LyapunovMethod,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
    #[command(flatten)]
    pub(crate) limits: LimitArgs,
}

#[derive(Args)]
pub(crate) struct SweepArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// `omega` or a parameter key (mesh.b, mesh.er, …).
    #[arg(long, default_value = OMEGA)]
    pub(crate) param: String,
    #[arg(value_parser = exact_f64, long)]
    pub(crate) from: f64,
    #[arg(value_parser = exact_f64, long)]
    pub(crate) to: f64,
    #[arg(long, default_value_t = 100)]
    pub(crate) points: usize,
    /// Run from `to` down to `from`.
    #[arg(long)]
    pub(crate) down: bool,
    /// Start each point from the previous point's final state (sequential).
    #[arg(long)]
    pub(crate) continue_state: bool,
    /// Highest frequency of the spectra in mesh orders f/f_m (waterfall.csv keeps what the
    /// waterfall figure plots; --full-spectra writes them whole).
    #[arg(value_parser = exact_f64, long, default_value_t = SweepSpec::DEFAULT_MAX_MESH_ORDER)]
    pub(crate) max_mesh_order: f64,
    /// Also write every point's full spectra as Arrow IPC (spectra.arrow: pandas
    /// `read_feather`, polars `read_ipc`).
    #[arg(long)]
    pub(crate) full_spectra: bool,
    #[command(flatten)]
    pub(crate) run: RunRuleArgs,
    /// Compute only shard K of N (K from 0): a deterministic share of the points, balanced by
    /// their run lengths, written to DIR.shards; `gearscope merge DIR` writes DIR from the
    /// shards, the same files as one run.
    #[arg(long, value_name = "K/N")]
    pub(crate) shard: Option<String>,
    /// Output directory (written as one set: complete or not at all).
    #[arg(long)]
    pub(crate) out: PathBuf,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

/// How each point of a sweep (or cell of a map) is run.
#[derive(Args)]
pub(crate) struct RunRuleArgs {
    /// Speed [rad/s] when ω is not swept (default 1000; Ω = 1 for sdof and duffing).
    #[arg(value_parser = omega_value, long)]
    pub(crate) omega: Option<f64>,
    #[arg(long, value_enum, default_value_t = Method::Newmark)]
    pub(crate) method: Method,
    /// Step [s] (default 2.5e-7; for sdof and duffing, in 1/ω_n, each point's own: 128 steps
    /// a period of the faster of its Ω and 1).
    #[arg(value_parser = exact_f64, long)]
    pub(crate) dt: Option<f64>,
    #[arg(value_parser = exact_f64, long, default_value_t = SweepSpec::DEFAULT_RTOL)]
    pub(crate) rtol: f64,
    #[arg(long, value_enum, default_value_t = ModelKind::LateralTorsional)]
    pub(crate) model: ModelKind,
    /// Minimum run length per point [s] (default 0.1; none for sdof and duffing).
    #[arg(value_parser = exact_f64, long)]
    pub(crate) t_min: Option<f64>,
    /// Minimum run length per point in common periods Tc (default 10; 60 for sdof and
    /// duffing).
    #[arg(value_parser = exact_f64, long)]
    pub(crate) periods: Option<f64>,
    #[arg(value_parser = exact_f64, long, default_value_t = SweepSpec::DEFAULT_TRANSIENT)]
    pub(crate) transient: f64,
    /// Measure λ1 and λ2 at every point and classify its motion (periodic, quasi-periodic,
    /// chaotic); fills `lle`, `lle_uncertainty`, `motion`, `period`. On by default for Newmark
    /// with mesh damping in the gap (the model the exponents are defined for); it costs about
    /// 1.5× the plain sweep end to end (README "Lyapunov exponents").
    #[arg(long, conflicts_with = "no_lyapunov")]
    pub(crate) lyapunov: bool,
    /// The motion from the Poincaré section alone (period-N or undetermined).
    #[arg(long)]
    pub(crate) no_lyapunov: bool,
    /// A point that ends still converging onto its orbit (λ1 < 0, section not closed) is run
    /// again as long as its measured decay rate says, when that is at most this many times
    /// its run length (1: never).
    #[arg(value_parser = exact_f64, long, default_value_t = gearscope_core::lyapunov::LyapunovSettings::DEFAULT_SETTLE_LIMIT)]
    pub(crate) settle_limit: f64,
    /// Time measured per point after its transient [s] (default: its steady window).
    #[arg(value_parser = exact_f64, long)]
    pub(crate) lyapunov_time: Option<f64>,
    #[arg(long, value_enum, default_value_t = LyapunovMethod::Tangent)]
    pub(crate) lyapunov_method: LyapunovMethod,
    #[command(flatten)]
    pub(crate) limits: LimitArgs,
}

/// A regime map over two parameters.
#[derive(Args)]
pub(crate) struct MapArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// x axis: `omega` or a numeric parameter key.
    #[arg(long, default_value = OMEGA)]
    pub(crate) x: String,
    #[arg(value_parser = exact_f64, long)]
    pub(crate) x_from: f64,
    #[arg(value_parser = exact_f64, long)]
    pub(crate) x_to: f64,
    #[arg(long, default_value_t = 64)]
    pub(crate) nx: usize,
    /// Geometric spacing of x.
    #[arg(long)]
    pub(crate) x_log: bool,
    /// y axis: `omega` or a numeric parameter key such as mesh.b.
    #[arg(long)]
    pub(crate) y: String,
    #[arg(value_parser = exact_f64, long)]
    pub(crate) y_from: f64,
    #[arg(value_parser = exact_f64, long)]
    pub(crate) y_to: f64,
    #[arg(long, default_value_t = 64)]
    pub(crate) ny: usize,
    /// Geometric spacing of y.
    #[arg(long)]
    pub(crate) y_log: bool,
    /// Start each cell from its neighbour's final state along x (`up`: from lower x, `down`:
    /// from higher x), following coexisting branches as `sweep --continue-state` does; rows
    /// then run one after the other, cell by cell.
    #[arg(long, value_enum, default_value_t = gearscope_core::map::Continuation::None)]
    pub(crate) continuation: gearscope_core::map::Continuation,
    #[command(flatten)]
    pub(crate) run: RunRuleArgs,
    /// Compute only shard K of N (K from 0): a deterministic share of the cells, balanced by
    /// expected cost, written to DIR/parts; `gearscope merge DIR` joins the shards.
    #[arg(long, value_name = "K/N")]
    pub(crate) shard: Option<String>,
    /// Leave out the PNG figures (map.csv and map.json only).
    #[arg(long)]
    pub(crate) no_figures: bool,
    /// Output directory. The same command resumes an interrupted map: only missing cells are
    /// computed (remove the directory to start over).
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Replace a map of another spec in the output directory, and allow more than 90 000
    /// cells. Finished cells of this same map are kept.
    #[arg(long)]
    pub(crate) force: bool,
}

#[derive(Args)]
pub(crate) struct MergeArgs {
    /// The map directory the shards wrote into.
    pub(crate) dir: PathBuf,
    /// Leave out the PNG figures.
    #[arg(long)]
    pub(crate) no_figures: bool,
}

#[derive(Subcommand)]
pub(crate) enum SlurmCommand {
    /// A map as a Slurm job array (`--shard $SLURM_ARRAY_TASK_ID/N`) and a merge job that runs
    /// after all of them (`--dependency=afterok`).
    Map(SlurmMapArgs),
    /// A sweep as a Slurm job array (`sweep --shard $SLURM_ARRAY_TASK_ID/N`) and a merge job.
    Sweep(SlurmSweepArgs),
}

/// What every Slurm submission takes.
#[derive(Args)]
pub(crate) struct SlurmArgs {
    /// Array tasks (shards).
    #[arg(long, default_value_t = 8)]
    pub(crate) array: usize,
    /// Write the scripts and print the sbatch commands, without submitting.
    #[arg(long)]
    pub(crate) dry_run: bool,
    /// Submit only the shards that have not finished (and the merge after them).
    #[arg(long)]
    pub(crate) missing_only: bool,
    /// Extra sbatch options for every job (e.g. "--partition=main --time=02:00:00").
    #[arg(long, default_value = "", allow_hyphen_values = true)]
    pub(crate) sbatch_options: String,
}

#[derive(Args)]
pub(crate) struct SlurmSweepArgs {
    #[command(flatten)]
    pub(crate) sweep: SweepArgs,
    #[command(flatten)]
    pub(crate) slurm: SlurmArgs,
}

#[derive(Args)]
pub(crate) struct SlurmMapArgs {
    #[command(flatten)]
    pub(crate) map: MapArgs,
    #[command(flatten)]
    pub(crate) slurm: SlurmArgs,
}

#[derive(Args)]
pub(crate) struct StiffnessArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Harmonics to list (1 to 64).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub(crate) harmonics: u32,
    /// Print JSON instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args)]
pub(crate) struct SdofOfArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Driving-gear speed [rad/s] (gives Ω).
    #[arg(value_parser = omega_value, long, default_value_t = DEFAULT_OMEGA_RAD_S)]
    pub(crate) omega: f64,
    /// Print JSON instead of text.
    #[arg(long, conflicts_with = "toml")]
    pub(crate) json: bool,
    /// Print the equivalent as an `[sdof]` parameter file (for `--model sdof --params`).
    #[arg(long)]
    pub(crate) toml: bool,
}

#[derive(Args)]
pub(crate) struct GeometryArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args)]
pub(crate) struct ModesArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// Driving-gear speed [rad/s] for the speed-dependent quantities.
    #[arg(value_parser = omega_value, long, default_value_t = DEFAULT_OMEGA_RAD_S)]
    pub(crate) omega: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}
