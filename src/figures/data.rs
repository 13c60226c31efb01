//! The data behind each figure: which runs and sweeps it needs, computed once and shared
//! between figures (waterfall and bifurcation of the same sweep), and written as CSV.

use gearscope_core::analysis::Impact;
use gearscope_core::params::{
    common_period_s, revolutions_per_common_period, OperatingPoint, Params, Quantity, BACKLASH,
    ERROR_AMPLITUDE, OMEGA,
};
use gearscope_core::sim::{run_case, CaseResult, CaseSpec, Signal};
use gearscope_core::solver::{Method, Sample};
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
}

impl FigureKind {
    pub const ALL: [FigureKind; 14] = [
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
        }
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
        }
    }
}

impl FigureSettings {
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

/// Lazily computed runs shared by the figures of one invocation.
pub struct FigureData<'a> {
    pub params: &'a Params,
    pub settings: FigureSettings,
    /// By the swept quantity's key.
    sweeps: HashMap<&'static str, Vec<SweepPoint>>,
    /// By the quantity's key and the value's bits.
    cases: HashMap<(&'static str, u64), CaseResult>,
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
            self.cases.insert(key, r);
        }
        Ok(&self.cases[&key])
    }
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
    WaterfallView::Paper
}
