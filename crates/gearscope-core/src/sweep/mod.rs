//! Parameter sweeps: bifurcation samples, waterfall spectra and impact regimes per point.
//!
//! Independent points run in parallel (rayon) and are collected in order, so the result does not
//! depend on the thread count. With `continue_state` each point starts from the previous point's
//! final state (to show jumps and hysteresis); that chain is sequential by nature.

use crate::analysis::{DeltaStats, Impact, Motion, Spectrum};
use crate::lyapunov::{
    run_cases_measured, settled_run_length, CaseLyapunov, LyapunovSettings, MotionClass,
};
use crate::model::ModelKind;
use crate::params::{echo_f64, ParamError, Params};
use crate::sim::{run_cases_with_progress, CaseError, CaseLimits, CaseResult, CaseSpec, Signal};
use crate::solver::BATCH_LANES;
use crate::solver::{IntegratorSettings, Method, Sample, State};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

mod points;

pub use points::{run_chain, run_independent};

/// The name that sweeps the driving-gear speed ω [rad/s] (every other name is a parameter key):
/// the registry's [`crate::params::OMEGA`].
pub const OMEGA: &str = crate::params::OMEGA.key;

/// The rule for a swept key (a sweep's or a map axis's): the refused key, what is allowed,
/// and whether the key is unknown (rather than known but not a number), or None.
pub(crate) fn swept_key_fault(key: &str) -> Option<(String, &'static str, bool)> {
    crate::params::numeric_quantity(key).is_none().then(|| {
        (
            key.to_string(),
            "`omega` or a numeric parameter key such as mesh.b, mesh.er (see `gearscope params`)",
            crate::params::quantity(key).is_none(),
        )
    })
}

/// The rule for the ends of a swept range (a sweep's or a map axis's): both finite.
pub(crate) fn range_finite_fault(from: f64, to: f64) -> Option<(String, &'static str)> {
    (!(from.is_finite() && to.is_finite())).then(|| {
        (
            format!("{} .. {}", echo_f64(from), echo_f64(to)),
            "finite values",
        )
    })
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepSpec {
    /// `omega` or a parameter key such as `mesh.b`.
    pub param: String,
    pub from: f64,
    pub to: f64,
    pub points: usize,
    /// Run the points from `to` down to `from`.
    pub down: bool,
    /// Start each point from the previous point's final state.
    pub continue_state: bool,
    /// Speed [rad/s] when the swept parameter is not ω.
    pub omega: f64,
    pub model: ModelKind,
    pub integrator: IntegratorSettings,
    /// Each point runs for max(t_min, periods · Tc) [s].
    pub t_min: f64,
    pub periods: f64,
    pub transient_fraction: f64,
    /// Signals whose spectra are kept for the waterfall.
    pub waterfall_signals: Vec<Signal>,
    /// Highest frequency kept in the waterfall, in mesh orders (f / f_m).
    pub waterfall_max_mesh_order: f64,
    /// Also write every point's full spectra (to the waterfall's highest mesh order) as
    /// Arrow IPC, beside the waterfall CSV cropped to the plotted frequency.
    #[serde(default)]
    pub full_spectra: bool,
    /// The steady window holds at least this many common periods Tc (the transient keeps its
    /// length), so that a Tc section has that many points; 0: the run rules alone.
    #[serde(default)]
    pub section_periods: f64,
    /// Signals whose RMS is kept per point (the regime maps' `rms_*` columns).
    #[serde(default)]
    pub rms_signals: Vec<Signal>,
    /// Work and memory of each point (checked for every point before the sweep starts).
    #[serde(default)]
    pub limits: CaseLimits,
    /// Measure λ1 (and the motion type) at every point (Newmark only); None: the motion is
    /// told from the Poincaré section alone (periodic or undetermined).
    #[serde(default)]
    pub lyapunov: Option<LyapunovSettings>,
    /// Each point takes the model's own step for its speed ([`ModelKind::default_dt`]: the
    /// oscillators' 128 steps a period of the faster of the forcing and their own) instead of
    /// `integrator.dt`, which then only bounds what the checks assume.
    #[serde(default)]
    pub dt_per_point: bool,
}

impl SweepSpec {
    /// Speed of a sweep over another parameter [rad/s].
    pub const DEFAULT_OMEGA: f64 = 1000.0;
    /// The paper's step [s] and the adaptive method's tolerance.
    pub const DEFAULT_DT_S: f64 = 2.5e-7;
    pub const DEFAULT_RTOL: f64 = 1e-9;
    /// Each point runs max(t_min, periods · Tc).
    pub const DEFAULT_T_MIN_S: f64 = 0.1;
    pub const DEFAULT_PERIODS: f64 = 10.0;
    /// Share of each run discarded as transient (the paper's 60 %).
    pub const DEFAULT_TRANSIENT: f64 = 0.6;
    /// Highest waterfall frequency, in mesh orders.
    pub const DEFAULT_MAX_MESH_ORDER: f64 = 4.0;
    /// Most points in one sweep.
    pub const MAX_POINTS: usize = 100_000;

    /// A sweep of `param` (`omega` or a parameter key) over `from..=to` with every other
    /// setting at its documented default: the one place a sweep is assembled (the command
    /// line, the window and the benchmark override what they set).
    pub fn new(param: &str, from: f64, to: f64, points: usize) -> SweepSpec {
        SweepSpec {
            param: param.into(),
            from,
            to,
            points,
            down: false,
            continue_state: false,
            omega: Self::DEFAULT_OMEGA,
            model: ModelKind::LateralTorsional,
            integrator: IntegratorSettings {
                method: Method::Newmark,
                dt: Self::DEFAULT_DT_S,
                rtol: Self::DEFAULT_RTOL,
            },
            t_min: Self::DEFAULT_T_MIN_S,
            periods: Self::DEFAULT_PERIODS,
            transient_fraction: Self::DEFAULT_TRANSIENT,
            waterfall_signals: vec![Signal::Y1, Signal::Theta1, Signal::Delta],
            waterfall_max_mesh_order: Self::DEFAULT_MAX_MESH_ORDER,
            full_spectra: false,
            section_periods: 0.0,
            dt_per_point: false,
            rms_signals: Vec::new(),
            limits: CaseLimits::default(),
            lyapunov: None,
        }
    }

    /// An ω sweep with the defaults.
    pub fn omega_default(from: f64, to: f64, points: usize) -> SweepSpec {
        SweepSpec::new(OMEGA, from, to, points)
    }

    /// Checks every setting before any work starts: the swept name, the range, the run length,
    /// the integrator, and each point's parameters against `base` (so a point that would be
    /// invalid is refused now, not half-way through).
    pub fn validate(&self, base: &Params) -> Result<(), SweepError> {
        self.model.check_params(base)?;
        let bad = |name: &'static str, value: String, allowed: &str| {
            Err(SweepError::OutOfRange {
                name,
                value,
                allowed: allowed.into(),
            })
        };
        if let Some((key, allowed, unknown)) = swept_key_fault(&self.param) {
            if unknown {
                return Err(SweepError::UnknownKey {
                    name: "param".into(),
                    key,
                    allowed,
                });
            }
            return bad("param", key, allowed);
        }
        if self.points == 0 || self.points > Self::MAX_POINTS {
            return bad("points", self.points.to_string(), "1 to 100000");
        }
        if let Some(l) = &self.lyapunov {
            if !(l.settle_limit.is_finite() && (1.0..=1000.0).contains(&l.settle_limit)) {
                return bad(
                    "settle-limit",
                    echo_f64(l.settle_limit),
                    "1 to 1000 (times a point's run length; 1: never rerun)",
                );
            }
        }
        if let Some((value, allowed)) = range_finite_fault(self.from, self.to) {
            return bad("from/to", value, allowed);
        }
        // One rule for the direction: from <= to always, and `down` runs the points from `to`
        // to `from`.
        if self.from > self.to {
            return bad(
                "from/to",
                format!("{} .. {}", echo_f64(self.from), echo_f64(self.to)),
                "from <= to (the range is given low to high; --down runs it from `to` down to `from`)",
            );
        }
        if !(self.periods.is_finite()
            && self.periods >= 0.0
            && self.t_min.is_finite()
            && self.t_min >= 0.0
            && (self.periods > 0.0 || self.t_min > 0.0))
        {
            return bad(
                "periods/t-min",
                format!("{} / {}", echo_f64(self.periods), echo_f64(self.t_min)),
                "finite values >= 0 (not both zero)",
            );
        }
        if !(self.section_periods.is_finite() && (0.0..=10_000.0).contains(&self.section_periods)) {
            return bad(
                "section-points",
                echo_f64(self.section_periods),
                "0 to 10000 common periods",
            );
        }
        if !(0.0..1.0).contains(&self.transient_fraction) {
            return bad(
                "transient",
                echo_f64(self.transient_fraction),
                "a fraction in [0, 1)",
            );
        }
        if !(self.waterfall_max_mesh_order.is_finite() && self.waterfall_max_mesh_order > 0.0) {
            return bad(
                "max-mesh-order",
                echo_f64(self.waterfall_max_mesh_order),
                "a finite number of mesh orders > 0",
            );
        }
        // Checked even when ω is the swept name: the spec is written whole into sweep.json.
        crate::params::OMEGA.check(self.omega)?;
        // Each point alone, then all together: the lockstep queues keep every point's steady
        // samples until their queue ends, so the sweep's peak is their sum.
        let mut total_bytes = 0.0;
        for &v in &self.values() {
            let (p, omega) = point_params(base, self, v)?;
            total_bytes += self
                .case_spec(&p, omega, State::rest())
                .plan(&p)?
                .memory_bytes as f64;
        }
        if total_bytes > self.limits.max_memory_bytes {
            return Err(SweepError::Case(CaseError::TooLarge {
                what: format!(
                    "keeping the steady windows of {} points at once",
                    self.points
                ),
                estimate: format!("{:.2} GB of memory", total_bytes / 1e9),
                limit: format!("{:.2} GB", self.limits.max_memory_bytes / 1e9),
                hint: "fewer --points, a shorter --t-min/--periods, or raise --max-memory-gb",
            }));
        }
        Ok(())
    }

    /// The case of one point (parameters `p`, speed `omega`) started from `initial`.
    fn case_spec(&self, p: &Params, omega: f64, initial: State) -> CaseSpec {
        let tc = crate::params::common_period_s(p.gear.z1, p.gear.z2, omega);
        let base = self.t_min.max(self.periods * tc);
        let transient = self.transient_fraction * base;
        // A longer steady window where the section needs more common periods.
        let t_end = base.max(transient + self.section_periods.max(0.0) * tc);
        CaseSpec {
            model: self.model,
            omega,
            t_end,
            integrator: IntegratorSettings {
                dt: self.point_dt(omega),
                ..self.integrator
            },
            transient_fraction: if t_end > base {
                transient / t_end
            } else {
                self.transient_fraction
            },
            initial,
            sample_every_step: false,
            limits: self.limits,
        }
    }

    /// The step of a point at speed `omega` [s].
    pub fn point_dt(&self, omega: f64) -> f64 {
        if self.dt_per_point {
            self.model.default_dt(omega)
        } else {
            self.integrator.dt
        }
    }

    /// Every point's case, in run order (each point's parameters checked).
    pub fn point_cases(&self, base: &Params) -> Result<Vec<PointCase>, SweepError> {
        self.values()
            .iter()
            .map(|&v| {
                point_params(base, self, v).map(|(params, omega)| PointCase {
                    params,
                    omega,
                    value: v,
                })
            })
            .collect()
    }

    /// Memory a point's steady window holds while its queue runs [bytes].
    pub fn case_memory_bytes(&self, case: &PointCase) -> Result<f64, SweepError> {
        Ok(self
            .case_spec(&case.params, case.omega, State::rest())
            .plan(&case.params)?
            .memory_bytes as f64)
    }

    /// Steps of a point's run (its expected cost).
    pub fn case_steps(&self, case: &PointCase) -> f64 {
        self.case_spec(&case.params, case.omega, State::rest())
            .t_end
            / self.point_dt(case.omega)
    }

    /// Parameter values in run order.
    pub fn values(&self) -> Vec<f64> {
        let n = self.points.max(1);
        let mut v: Vec<f64> = (0..n)
            .map(|i| {
                if n == 1 {
                    self.from
                } else {
                    self.from + (self.to - self.from) * i as f64 / (n - 1) as f64
                }
            })
            .collect();
        if self.down {
            v.reverse();
        }
        v
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error("`{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        name: &'static str,
        value: String,
        allowed: String,
    },
    #[error("`{name}` = {key} is not a parameter key: allowed {allowed}")]
    UnknownKey {
        name: String,
        key: String,
        allowed: &'static str,
    },
    #[error("sweep cancelled")]
    Cancelled,
    /// The sweep's thread stopped on a bug (a panic), with its message.
    #[error("internal error in the sweep thread: {0}")]
    Internal(String),
}

/// Result of one sweep point.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    pub value: f64,
    pub omega: f64,
    pub f_r: f64,
    pub f_m: f64,
    pub b: f64,
    pub diverged: Option<String>,
    pub stats: DeltaStats,
    pub impact: Impact,
    pub impact_paper: Impact,
    pub motion: Motion,
    /// The motion in words, periods in common periods Tc where they are whole.
    pub motion_description: String,
    /// Distinct clusters among the Poincaré points.
    pub clusters: usize,
    /// The exponents and motion type, when measured (an error says why not).
    pub lyapunov: Option<Result<CaseLyapunov, String>>,
    /// The motion type: from λ1 and the section when measured, else period-n from the
    /// section or undetermined.
    pub motion_class: MotionClass,
    /// Once-per-revolution samples of the steady window.
    pub poincare: Vec<Sample>,
    /// Driving-gear revolutions in one common period Tc (z2 / gcd(z1, z2)).
    pub revs_per_common_period: u64,
    /// The static equilibrium of the point's parameters (q: y1, θ1, y2, θ2).
    pub static_q: [f64; 4],
    /// Spectra of `waterfall_signals`, cut at the waterfall's highest frequency.
    pub spectra: Vec<(Signal, Spectrum)>,
    /// RMS about the mean of each of `rms_signals` over the steady window (in the signal's
    /// unit).
    pub rms: Vec<(Signal, f64)>,
    /// Amplitude of δ [m] at the mesh frequency f_m and at the rotation frequency f_r (the
    /// window holds whole common periods, so both are bins of its spectrum; NaN if not).
    pub delta_amplitude_fm: f64,
    pub delta_amplitude_fr: f64,
    pub final_state: State,
    pub dt: f64,
}

/// Runs the sweep; `progress` is called once per finished point (from any thread).
pub fn run_sweep(
    base: &Params,
    spec: &SweepSpec,
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepPoint>, SweepError> {
    run_sweep_observed(base, spec, cancel, progress, &mut |_| {})
}

/// [`run_sweep`], handing a chain of continued states (`continue_state`) the points finished
/// so far after each one (for a diagram that fills in; independent points are not handed).
pub fn run_sweep_observed(
    base: &Params,
    spec: &SweepSpec,
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
    chain_so_far: &mut dyn FnMut(&[SweepPoint]),
) -> Result<Vec<SweepPoint>, SweepError> {
    spec.validate(base)?;
    let cases = spec.point_cases(base)?;
    if spec.continue_state {
        run_chain(spec, &cases, cancel, progress, chain_so_far)
    } else {
        run_independent(spec, &cases, cancel, progress)
            .into_iter()
            .collect()
    }
}

/// One point of a sweep or a cell of a map: its parameters, its speed ω [rad/s] and the value
/// it is reported under.
#[derive(Debug, Clone)]
pub struct PointCase {
    pub params: Params,
    pub omega: f64,
    pub value: f64,
}

/// Which once-per-revolution samples make a Poincaré section.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Section {
    /// Once per common period Tc = 2π/ω · z2/gcd(z1, z2), at t = k·Tc: the stroboscopic map
    /// of the periodic forcing (mesh error, load and drive all repeat every Tc), so a
    /// period-1 motion is one point.
    #[cfg_attr(feature = "clap", value(name = "tc"))]
    Tc,
    /// Once per driving-gear revolution (Tc holds several: every period-1 orbit is then
    /// that many branches).
    Revolution,
}

impl Section {
    pub fn describe(&self) -> &'static str {
        match self {
            Section::Tc => "once per common period Tc (the stroboscopic map of the forcing)",
            Section::Revolution => "once per driving-gear revolution 2*pi/omega1",
        }
    }
}

impl SweepPoint {
    /// The Poincaré points of `section` (samples of the steady window at t = k·Tc, or at every
    /// revolution).
    pub fn section(&self, section: Section) -> Vec<&Sample> {
        let revs = self.revs_per_common_period.max(1);
        self.poincare
            .iter()
            .filter(|s| match section {
                Section::Revolution => true,
                Section::Tc => {
                    // The samples sit on whole revolutions of φ1 = ω t.
                    let k = (s.t * self.omega / std::f64::consts::TAU).round() as u64;
                    k.is_multiple_of(revs)
                }
            })
            .collect()
    }
}

/// Parameters and speed of one point: the swept quantity set on the base point, whichever it is.
fn point_params(base: &Params, spec: &SweepSpec, value: f64) -> Result<(Params, f64), SweepError> {
    let mut point = crate::params::OperatingPoint {
        params: base.clone(),
        omega: spec.omega,
    };
    point.set(&spec.param, value)?;
    Ok((point.params, point.omega))
}
