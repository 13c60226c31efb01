//! The data behind each figure: which runs and sweeps it needs, computed once and shared
//! between figures (waterfall and bifurcation of the same sweep), and written as CSV.

use gearscope_core::analysis::Impact;
use gearscope_core::params::{
    common_period_s, revolutions_per_common_period, OperatingPoint, Params, Quantity, BACKLASH,
    ERROR_AMPLITUDE, OMEGA,
};
use gearscope_core::sim::{build_model, run_case, CaseResult, CaseSpec, Signal};
use gearscope_core::solver::{integrate, Divergence, IntegratorSettings, Method, Sample, State};
use gearscope_core::sweep::{run_sweep, SweepError, SweepPoint, SweepSpec};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The figures, named after the paper's (section 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum FigureKind {
    /// Fig. 2: the 2-DOF reference model (Eq. 16) against the 4-DOF model.
    Validation,
    /// Fig. 3: waterfall spectra against ω, lateral and torsional.
    WaterfallOmega,
    /// Fig. 4: bifurcation diagrams against ω.
    BifurcationOmega,
    /// Fig. 5: δ(t) with the ±b band at four speeds.
    ImpactOmega,
    /// Fig. 6–8: the same against the backlash b.
    WaterfallB,
    BifurcationB,
    ImpactB,
    /// Fig. 9–11: the same against the error amplitude e_r.
    WaterfallEr,
    BifurcationEr,
    ImpactEr,
    /// Phase portraits with Poincaré points at one speed.
    Phase,
    /// A still of the gear pair.
    Gears,
    /// Regime maps over ω × b and ω × e_r: impact type and motion type per cell.
    MapOmegaB,
    MapOmegaEr,
    /// The mesh stiffness k_m over two mesh cycles and its harmonics (the set's own shape,
    /// or the rectangular one of its gear geometry where its own is constant).
    Stiffness,
    /// Kahraman and Singh's single-DOF gear pair: the first-harmonic frequency response
    /// swept up and down, impact regimes shaded.
    KsFrc,
}

impl FigureKind {
    pub const ALL: [FigureKind; 16] = [
        FigureKind::Validation,
        FigureKind::WaterfallOmega,
        FigureKind::BifurcationOmega,
        FigureKind::ImpactOmega,
        FigureKind::WaterfallB,
        FigureKind::BifurcationB,
        FigureKind::ImpactB,
        FigureKind::WaterfallEr,
        FigureKind::BifurcationEr,
        FigureKind::ImpactEr,
        FigureKind::Phase,
        FigureKind::Gears,
        FigureKind::MapOmegaB,
        FigureKind::MapOmegaEr,
        FigureKind::Stiffness,
        FigureKind::KsFrc,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            FigureKind::Validation => "validation",
            FigureKind::WaterfallOmega => "waterfall-omega",
            FigureKind::BifurcationOmega => "bifurcation-omega",
            FigureKind::ImpactOmega => "impact-omega",
            FigureKind::WaterfallB => "waterfall-b",
            FigureKind::BifurcationB => "bifurcation-b",
            FigureKind::ImpactB => "impact-b",
            FigureKind::WaterfallEr => "waterfall-er",
            FigureKind::BifurcationEr => "bifurcation-er",
            FigureKind::ImpactEr => "impact-er",
            FigureKind::Phase => "phase",
            FigureKind::Gears => "gears",
            FigureKind::MapOmegaB => "map-omega-b",
            FigureKind::MapOmegaEr => "map-omega-er",
            FigureKind::Stiffness => "stiffness",
            FigureKind::KsFrc => "ks-frc",
        }
    }

    /// The figure of a name ([`FigureKind::name`]), if there is one.
    pub fn from_name(name: &str) -> Option<FigureKind> {
        FigureKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether the figure runs the parameter set's gear pair (at `--omega` or over the paper's
    /// sweeps, with `--method` and `--dt`): the stiffness figure runs nothing, and the
    /// Kahraman–Singh one runs its single-DOF oscillator with that model's own step.
    pub fn runs_gear_pair(&self) -> bool {
        !matches!(self, FigureKind::Stiffness | FigureKind::KsFrc)
    }

    /// The swept quantity of sweep-based figures.
    pub fn axis(&self) -> Option<&'static Quantity> {
        use FigureKind::*;
        match self {
            WaterfallOmega | BifurcationOmega | ImpactOmega => Some(&OMEGA),
            WaterfallB | BifurcationB | ImpactB => Some(&BACKLASH),
            WaterfallEr | BifurcationEr | ImpactEr => Some(&ERROR_AMPLITUDE),
            _ => None,
        }
    }
}

/// How a waterfall's height and colour scale with amplitude.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum AmplitudeScale {
    /// Amplitude in its unit (the paper's look: one resonance dwarfs the rest).
    Linear,
    /// log10 of the amplitude, four decades below the largest peak.
    Log,
    /// Decibels re 1 µm (displacements) or 1 mrad (rotations), 60 dB below the largest peak.
    Db,
}

/// Where a waterfall is seen from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum WaterfallView {
    /// The colour map in print (`--size`), the 3-D view on screen.
    Auto,
    /// From the front right and above, frequency across and the parameter into depth.
    Paper,
    /// From straight above: a colour map of frequency against the parameter, nothing hidden.
    Top,
}

/// Draft: fast enough for CI; paper: the resolution of the paper's sweeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Quality {
    Draft,
    Paper,
}

/// The paper's sweep of one quantity (§3.2–3.4): its range, the four impact cases of
/// Fig. 5, 8 and 11 and the points at paper quality. The quantity itself (key, symbol, unit,
/// labels) is the registry's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperSweep {
    pub quantity: &'static Quantity,
    /// Sweep range.
    pub range: (f64, f64),
    /// The four impact cases.
    pub impact_cases: [f64; 4],
    /// Points at paper quality (draft: [`DRAFT_SWEEP_POINTS`]).
    pub paper_points: usize,
}

/// Points of every sweep at draft quality.
pub const DRAFT_SWEEP_POINTS: usize = 40;

/// The paper's sweeps: over ω, b and e_r.
pub const PAPER_SWEEPS: [PaperSweep; 3] = [
    PaperSweep {
        quantity: &OMEGA,
        range: (200.0, 6000.0),
        impact_cases: [850.0, 3850.0, 4500.0, 6000.0],
        paper_points: 200,
    },
    PaperSweep {
        quantity: &BACKLASH,
        range: (2e-5, 1e-4),
        impact_cases: [3e-5, 5.3e-5, 7.5e-5, 1e-4],
        paper_points: 161,
    },
    PaperSweep {
        quantity: &ERROR_AMPLITUDE,
        range: (0.0, 5.1e-5),
        impact_cases: [0.0, 1.05e-5, 2.5e-5, 5.1e-5],
        paper_points: 171,
    },
];

/// The sweep of `axis`: the paper's (one of [`PAPER_SWEEPS`]); for a quantity the paper does
/// not sweep, its slider span (0..1 without one) with the cases at its quarter points.
pub fn paper_sweep(axis: &'static Quantity) -> PaperSweep {
    if let Some(s) = PAPER_SWEEPS.iter().find(|s| s.quantity.key == axis.key) {
        return *s;
    }
    let (lo, hi) = axis.span.map_or((0.0, 1.0), |s| (s.min, s.max));
    PaperSweep {
        quantity: axis,
        range: (lo, hi),
        impact_cases: [0.25, 0.5, 0.75, 1.0].map(|f| lo + f * (hi - lo)),
        paper_points: 200,
    }
}

impl PaperSweep {
    /// Points of the sweep at quality `q`.
    pub fn points(&self, q: Quality) -> usize {
        match q {
            Quality::Paper => self.paper_points,
            Quality::Draft => DRAFT_SWEEP_POINTS,
        }
    }
}

/// Settings shared by all figures.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FigureSettings {
    pub quality: Quality,
    /// Speed [rad/s] of the b and e_r sweeps and of the phase, gears and validation figures
    /// (the paper does not state the speed of its b and e_r sweeps).
    pub omega: f64,
    /// Time [s] of the gears still (after the transient).
    pub time: f64,
    pub method: Method,
    pub dt: f64,
    /// Factor on the dynamic displacements in the gears view (1: true scale).
    pub exaggeration: f64,
    /// Waterfall amplitude scale.
    #[serde(default = "default_amplitude")]
    pub amplitude: AmplitudeScale,
    #[serde(default = "default_view")]
    pub waterfall_view: WaterfallView,
    /// Highest waterfall frequency [Hz] (default: 1.3 f_m of the top speed for ω sweeps,
    /// 3 f_m otherwise).
    #[serde(default)]
    pub f_max_hz: Option<f64>,
    /// The bifurcation diagrams' Poincaré section.
    #[serde(default = "default_section")]
    pub section: gearscope_core::sweep::Section,
    /// Points of the section per parameter value (the sweeps' steady windows are lengthened
    /// to hold them); None: [`SECTION_POINTS_PAPER`] at paper quality,
    /// [`SECTION_POINTS_DRAFT`] at draft.
    #[serde(default)]
    pub section_points: Option<usize>,
    /// Measure λ1 at every point of the sweeps: the bifurcation diagrams gain a λ1 strip
    /// coloured by motion type.
    #[serde(default)]
    pub lyapunov: bool,
    /// Printed width [mm] the figure is laid out for (None: a screen figure). Below about
    /// 120 mm (one column) a figure drops or stacks panels to stay readable.
    #[serde(default)]
    pub print_width_mm: Option<f64>,
    /// Cells of the regime maps, [across (ω), up]; None: [`FigureSettings::DEFAULT_MAP_CELLS`]
    /// at the quality.
    #[serde(default)]
    pub map_cells: Option<[usize; 2]>,
}

impl Default for FigureSettings {
    fn default() -> Self {
        FigureSettings {
            quality: Quality::Draft,
            omega: 2000.0,
            time: 0.0,
            method: Method::Newmark,
            dt: 2.5e-7,
            exaggeration: 1.0,
            amplitude: default_amplitude(),
            waterfall_view: default_view(),
            f_max_hz: None,
            section: default_section(),
            section_points: None,
            lyapunov: false,
            print_width_mm: None,
            map_cells: None,
        }
    }
}

impl FigureSettings {
    /// Printed widths below this [mm] count as one column (85 mm journals, up to 120 mm).
    pub const ONE_COLUMN_MAX_MM: f64 = 120.0;

    /// The regime maps' cells at draft and paper quality. The paper draws no maps: 30 × 18
    /// resolves its regions (200 rad/s by 4.7 µm cells) and keeps `figure all --quality paper`
    /// under 90 s on 2 cores; `--map-cells 64x48` for a finer map.
    pub const DEFAULT_MAP_CELLS: [[usize; 2]; 2] = [[16, 8], [30, 18]];

    /// The regime maps' cells in force, [across, up].
    pub fn map_cells(&self) -> [usize; 2] {
        self.map_cells.unwrap_or(match self.quality {
            Quality::Draft => Self::DEFAULT_MAP_CELLS[0],
            Quality::Paper => Self::DEFAULT_MAP_CELLS[1],
        })
    }

    /// Whether the figure is laid out for one printed column.
    pub fn one_column(&self) -> bool {
        self.print_width_mm
            .is_some_and(|w| w < Self::ONE_COLUMN_MAX_MM)
    }

    /// Points a line across `width_fraction` of the figure's width needs for one a pixel
    /// column of the sharpest output it can be written at: [`MAX_LINE_DPI`] at the printed
    /// width, or [`MAX_SCREEN_WIDTH_PX`] for a screen figure.
    pub fn line_points(&self, width_fraction: f64) -> usize {
        let width_px = match self.print_width_mm {
            Some(mm) if mm.is_finite() && mm > 0.0 => mm / 25.4 * MAX_LINE_DPI,
            _ => MAX_SCREEN_WIDTH_PX,
        };
        (width_fraction.clamp(0.0, 1.0) * width_px).ceil() as usize
    }

    /// Run length of sweep points: max(t_min, periods · Tc).
    fn sweep_lengths(&self) -> (f64, f64) {
        match self.quality {
            Quality::Paper => (0.1, 10.0),
            Quality::Draft => (0.02, 4.0),
        }
    }
    /// Run length of single cases (impact, phase, validation).
    pub fn case_length(&self, omega: f64, p: &Params) -> f64 {
        let tc = common_period_s(p.gear.z1, p.gear.z2, omega);
        match self.quality {
            Quality::Paper => (0.1f64).max(10.0 * tc),
            Quality::Draft => (0.04f64).max(6.0 * tc),
        }
    }
}

/// The highest `--dpi` a printed figure takes: its lines get a point a pixel column at it.
pub const MAX_LINE_DPI: f64 = 1200.0;
/// The widest screen figure a line gets a point a pixel column for [px].
pub const MAX_SCREEN_WIDTH_PX: f64 = 8192.0;

/// Lazily computed runs shared by the figures of one invocation.
pub struct FigureData<'a> {
    pub params: &'a Params,
    pub settings: FigureSettings,
    /// By the swept quantity's key.
    sweeps: HashMap<&'static str, Vec<SweepPoint>>,
    /// By the quantity's key and the value's bits: the case's parameters and its run.
    cases: HashMap<(&'static str, u64), (Params, CaseResult)>,
}

impl<'a> FigureData<'a> {
    pub fn new(params: &'a Params, settings: FigureSettings) -> Self {
        FigureData {
            params,
            settings,
            sweeps: HashMap::new(),
            cases: HashMap::new(),
        }
    }

    /// The sweep over `axis` (run on first use).
    pub fn sweep(&mut self, axis: &'static Quantity) -> Result<&[SweepPoint], SweepError> {
        if !self.sweeps.contains_key(axis.key) {
            let paper = paper_sweep(axis);
            let (from, to) = paper.range;
            let mut spec = SweepSpec::omega_default(from, to, paper.points(self.settings.quality));
            spec.param = axis.key.into();
            spec.omega = self.settings.omega;
            spec.integrator.method = self.settings.method;
            spec.integrator.dt = self.settings.dt;
            let (t_min, periods) = self.settings.sweep_lengths();
            spec.t_min = t_min;
            spec.periods = periods;
            spec.waterfall_signals = vec![Signal::Y1, Signal::Theta1];
            // Windows long enough for the section's points (Tc holds z2/gcd revolutions).
            let revs =
                revolutions_per_common_period(self.params.gear.z1, self.params.gear.z2).max(1);
            spec.section_periods = match self.settings.section {
                gearscope_core::sweep::Section::Tc => self.settings.section_points() as f64,
                gearscope_core::sweep::Section::Revolution => {
                    (self.settings.section_points() as f64 / revs as f64).ceil()
                }
            };
            spec.waterfall_max_mesh_order = 3.0;
            if self.settings.lyapunov && spec.integrator.method == Method::Newmark {
                spec.lyapunov = Some(gearscope_core::lyapunov::LyapunovSettings {
                    exponents: 2,
                    ..Default::default()
                });
            }
            let pts = run_sweep(self.params, &spec, None, &|| {})?;
            self.sweeps.insert(axis.key, pts);
        }
        Ok(self
            .sweeps
            .get(axis.key)
            .map(|v| v.as_slice())
            .unwrap_or(&[]))
    }

    /// One case at `value` of `axis` (the other parameters at their set values).
    pub fn case(&mut self, axis: &'static Quantity, value: f64) -> Result<&CaseResult, SweepError> {
        Ok(self.case_with_params(axis, value)?.1)
    }

    /// [`Self::case`] with the parameters it ran with (to re-integrate part of it, see
    /// [`integration_steps`]).
    pub fn case_with_params(
        &mut self,
        axis: &'static Quantity,
        value: f64,
    ) -> Result<(&Params, &CaseResult), SweepError> {
        let key = (axis.key, value.to_bits());
        if !self.cases.contains_key(&key) {
            let mut op = OperatingPoint {
                params: self.params.clone(),
                omega: self.settings.omega,
            };
            op.set(axis.key, value)?;
            let (p, omega) = (op.params, op.omega);
            let t_end = self.settings.case_length(omega, &p);
            let mut spec = CaseSpec::new(omega, t_end, self.settings.method, self.settings.dt);
            spec.sample_every_step = false;
            let r = run_case(&p, &spec, &mut |_, _| {})?;
            self.cases.insert(key, (p, r));
        }
        let (p, r) = &self.cases[&key];
        Ok((p, r))
    }
}

/// A stretch of a case at every integration step (the analysis keeps every `grid.stride`-th).
#[derive(Debug, Clone)]
pub struct IntegrationSteps {
    /// Every step, from the recorded steady sample at or before the asked start to the one at
    /// or after its end.
    pub samples: Vec<Sample>,
    /// The largest |δ| difference [m] between these steps and the recorded samples at the
    /// same times: how closely the re-integration retraces the analysed run.
    pub max_deviation_m: f64,
}

/// Every integration step of `r` (run with parameters `p`) over `from_s`..`to_s` [s]: the case
/// re-integrated from its recorded steady sample at or before `from_s`, with its model, method
/// and step, to the recorded sample at or after `to_s`. The run itself keeps only the analysis
/// samples (`sample_every_step` would change its spectra); restarted from a recorded state the
/// integrator retraces it to within its Newton tolerance (reported as `max_deviation_m`).
pub fn integration_steps(
    p: &Params,
    r: &CaseResult,
    from_s: f64,
    to_s: f64,
) -> Result<IntegrationSteps, Divergence> {
    let steady = &r.steady;
    let Some(last) = steady.len().checked_sub(1) else {
        return Ok(IntegrationSteps {
            samples: Vec::new(),
            max_deviation_m: 0.0,
        });
    };
    let i0 = steady.partition_point(|s| s.t <= from_s).saturating_sub(1);
    let i1 = steady.partition_point(|s| s.t < to_s).min(last).max(i0);
    let start = &steady[i0];
    let mut state = State {
        t: start.t,
        q: start.q,
        v: start.v,
    };
    let settings = IntegratorSettings {
        dt: r.grid.dt,
        ..r.spec.integrator
    };
    let model = build_model(r.spec.model, p, r.spec.omega);
    let steps = (i1 - i0) * r.grid.stride.max(1) as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    integrate(&*model, &settings, &mut state, steady[i1].t, 1, &mut |s| {
        samples.push(*s)
    })?;
    // Compared by time, not index: a method may or may not hand its start on.
    let max_deviation_m = steady[i0..=i1]
        .iter()
        .filter_map(|rec| {
            let k = samples.partition_point(|s| s.t < rec.t - 0.5 * r.grid.dt);
            samples
                .get(k)
                .filter(|s| (s.t - rec.t).abs() <= 0.5 * r.grid.dt)
                .map(|s| (s.delta - rec.delta).abs())
        })
        .fold(0.0, f64::max);
    Ok(IntegrationSteps {
        samples,
        max_deviation_m,
    })
}

/// The last `revolutions` driving-gear revolutions of a steady window.
pub fn tail_revolutions(r: &CaseResult, revolutions: u64) -> &[Sample] {
    let n = (r.grid.samples_per_rev * revolutions) as usize + 1;
    let s = &r.steady;
    &s[s.len().saturating_sub(n)..]
}

/// One-line description of a case's impact regime for titles.
pub fn impact_title(r: &CaseResult) -> String {
    let a = r.steady();
    let (c, paper) = (a.impact, a.impact_paper);
    let mut t = c.describe().to_string();
    if paper != c {
        t.push_str(&format!(" (paper's rule: {})", paper.describe()));
    }
    if r.diverged.is_some() {
        t = "diverged".into();
    }
    t
}

/// Colour index of an impact class (for legends and markers).
pub fn impact_index(i: Impact) -> usize {
    match i {
        Impact::None => 0,
        Impact::Single => 1,
        Impact::Double => 2,
    }
}

fn default_amplitude() -> AmplitudeScale {
    AmplitudeScale::Db
}

/// Section points per parameter value at paper quality: enough that a chaotic motion reads
/// as a cloud; at draft quality fewer (the draft set is for checks and CI).
pub const SECTION_POINTS_PAPER: usize = 30;
pub const SECTION_POINTS_DRAFT: usize = 10;

impl FigureSettings {
    /// The section points per parameter value in force.
    pub fn section_points(&self) -> usize {
        self.section_points.unwrap_or(match self.quality {
            Quality::Draft => SECTION_POINTS_DRAFT,
            Quality::Paper => SECTION_POINTS_PAPER,
        })
    }
}

fn default_section() -> gearscope_core::sweep::Section {
    gearscope_core::sweep::Section::Tc
}

fn default_view() -> WaterfallView {
    WaterfallView::Auto
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `figure NAME` finds every kind by its name, and no two kinds share one; the kinds that
    /// run no gear pair are exactly the two of issue #23 (they take no `--dt`).
    #[test]
    fn every_kind_is_found_by_its_own_name() {
        let names: std::collections::HashSet<&str> =
            FigureKind::ALL.iter().map(|k| k.name()).collect();
        assert_eq!(names.len(), FigureKind::ALL.len());
        for kind in FigureKind::ALL {
            assert_eq!(FigureKind::from_name(kind.name()), Some(kind));
        }
        assert_eq!(FigureKind::from_name("ks-frc"), Some(FigureKind::KsFrc));
        assert_eq!(FigureKind::from_name("all"), None);
        let no_gear_pair: Vec<FigureKind> = FigureKind::ALL
            .into_iter()
            .filter(|k| !k.runs_gear_pair())
            .collect();
        assert_eq!(no_gear_pair, [FigureKind::Stiffness, FigureKind::KsFrc]);
    }

    /// Re-integrated from a recorded state, a stretch holds every step from the recorded
    /// sample at or before its start to the one at or after its end, and retraces the
    /// analysed run at every recorded sample (a restart at the wrong time or state would be
    /// off by a sizeable part of b).
    #[test]
    fn re_integrated_steps_retrace_the_recorded_samples() {
        let p = Params::default_set();
        let spec = CaseSpec::new(2000.0, 0.01, Method::Newmark, 2.5e-7);
        let r = run_case(&p, &spec, &mut |_, _| {}).expect("the case runs");
        assert!(r.grid.stride > 1, "the analysis keeps every step");
        let s = &r.steady;
        let dt = r.grid.dt;
        let steps = integration_steps(&p, &r, s[10].t + 0.3 * dt, s[40].t - 0.3 * dt)
            .expect("the stretch runs");
        assert_eq!(steps.samples.len() as u64, 30 * r.grid.stride + 1);
        let (first, last) = (&steps.samples[0], &steps.samples[steps.samples.len() - 1]);
        assert!((first.t - s[10].t).abs() < 1e-3 * dt && (last.t - s[40].t).abs() < 1e-3 * dt);
        assert!(steps
            .samples
            .windows(2)
            .all(|w| ((w[1].t - w[0].t) - dt).abs() < 1e-6 * dt));
        assert!(
            steps.max_deviation_m < 1e-3 * r.b,
            "{:e} m off the recorded samples (b = {:e} m)",
            steps.max_deviation_m,
            r.b
        );
    }
}
