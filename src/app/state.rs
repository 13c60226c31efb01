//! The app's state as plain data: parameters, slider values, view toggles, layout and the
//! remembered window state, with validation and the export-path rules. The slider ↔ parameter
//! mapping and the checks of typed values are in `sliders.rs`, re-exported here with the
//! presets and the state's files, so `state::…` names all of it. Nothing here touches a
//! window, so all of it is unit-tested (`tests/gui_state.rs`, `tests/gui_reduced_models.rs`).
//!
//! The parameter set decides what the speed, the step and the sliders are: the gear pair's ω
//! [rad/s] and dt [s], or a reduced model's Ω and dt in τ = ω_n t ([`AppState::use_params`]).
//! Only the gear pair's settings are remembered: while a reduced set runs they are kept aside
//! and saved in its place ([`AppState::remembered`]).

use gearscope_core::live::model_kind;
use gearscope_core::params::{
    OperatingPoint, ParamError, Params, Quantity, BACKLASH, ERROR_AMPLITUDE, OMEGA,
};
use gearscope_core::solver::{IntegratorSettings, Method};
use gearscope_core::sweep::SweepSpec;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Serde of the swept quantity in a saved state: written as its registry key (`omega`,
/// `mesh.b`, `mesh.er`); read from the key or from the variant name of the enum it replaced
/// (`Omega`, `Backlash`, `ErrorAmplitude`), so older window-state files still load. Anything
/// else is an error naming the value and what is allowed.
mod sweep_param_serde {
    use super::{sweepable_keys, Quantity, BACKLASH, ERROR_AMPLITUDE, OMEGA, SWEEPABLE};
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(q: &&'static Quantity, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(q.key)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<&'static Quantity, D::Error> {
        let name = String::deserialize(d)?;
        let key = match name.as_str() {
            "Omega" => OMEGA.key,
            "Backlash" => BACKLASH.key,
            "ErrorAmplitude" => ERROR_AMPLITUDE.key,
            other => other,
        };
        SWEEPABLE.into_iter().find(|q| q.key == key).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown sweep parameter `{name}`: expected {}",
                sweepable_keys()
            ))
        })
    }
}

/// Which views are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ViewKind {
    Gears,
    Delta,
    Phase,
    Spectrum,
    Waterfall,
    Bifurcation,
}

impl ViewKind {
    pub const ALL: [ViewKind; 6] = [
        ViewKind::Gears,
        ViewKind::Delta,
        ViewKind::Phase,
        ViewKind::Spectrum,
        ViewKind::Waterfall,
        ViewKind::Bifurcation,
    ];
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn title(self) -> &'static str {
        match self {
            ViewKind::Gears => "gear pair",
            ViewKind::Delta => "δ(t)",
            ViewKind::Phase => "phase portrait",
            ViewKind::Spectrum => "spectrum",
            ViewKind::Waterfall => "waterfall",
            ViewKind::Bifurcation => "bifurcation",
        }
    }
    /// File-name stem of exports.
    pub fn file_stem(self) -> &'static str {
        match self {
            ViewKind::Gears => "gears",
            ViewKind::Delta => "delta",
            ViewKind::Phase => "phase",
            ViewKind::Spectrum => "spectrum",
            ViewKind::Waterfall => "waterfall",
            ViewKind::Bifurcation => "bifurcation",
        }
    }
}

/// What an export writes (into the export directory, never over an existing file).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportRequest {
    /// One view as PNG at the export size.
    View(ViewKind),
    /// The whole window (every visible view) as one PNG at the export size.
    Window,
    /// The live waterfall as PNG and its CSV.
    WaterfallPngCsv,
    /// The current trajectory and the steady-window spectrum as CSV.
    TrajectoryCsv,
}

impl ExportRequest {
    /// `window`, `waterfall` (PNG + CSV), `trajectory` (CSVs) or `view:NAME` with NAME one
    /// of the views' file stems (gears, delta, phase, spectrum, waterfall, bifurcation).
    pub fn parse(text: &str) -> Result<ExportRequest, StateError> {
        let t = text.trim();
        let bad = || StateError::OutOfRange {
            name: "export".into(),
            value: t.into(),
            allowed: "window, waterfall, trajectory or view:NAME (NAME: gears, delta, phase, \
                      spectrum, waterfall, bifurcation)"
                .into(),
        };
        match t {
            "window" => Ok(ExportRequest::Window),
            "waterfall" => Ok(ExportRequest::WaterfallPngCsv),
            "trajectory" => Ok(ExportRequest::TrajectoryCsv),
            _ => {
                let name = t.strip_prefix("view:").ok_or_else(bad)?;
                ViewKind::ALL
                    .into_iter()
                    .find(|v| v.file_stem() == name)
                    .map(ExportRequest::View)
                    .ok_or_else(bad)
            }
        }
    }
}

/// Sizes of the window's parts, remembered between runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Layout {
    /// Side panel width [points].
    pub side_panel_width: f32,
    /// Share of the view area taken by the top row (0.15..0.85).
    pub row_split: f32,
    /// Relative width of each view within its row (indexed by [`ViewKind::index`]).
    pub weights: [f32; 6],
    /// Inner window size [physical pixels].
    pub window_size_px: [u32; 2],
}

impl Default for Layout {
    fn default() -> Self {
        Layout {
            side_panel_width: 300.0,
            row_split: 0.5,
            weights: [1.0; 6],
            window_size_px: [1280, 800],
        }
    }
}

impl Layout {
    pub const MIN_WEIGHT: f32 = 0.15;

    /// Moves the separator between views `a` and `b` of one row by `share` of their combined
    /// width, keeping both at least [`Self::MIN_WEIGHT`] of it.
    pub fn drag_separator(&mut self, a: ViewKind, b: ViewKind, share: f32) {
        let (wa, wb) = (self.weights[a.index()], self.weights[b.index()]);
        let sum = wa + wb;
        if !(sum > 0.0 && share.is_finite()) {
            return;
        }
        let fa = (wa / sum + share).clamp(Self::MIN_WEIGHT, 1.0 - Self::MIN_WEIGHT);
        self.weights[a.index()] = fa * sum;
        self.weights[b.index()] = (1.0 - fa) * sum;
    }

    pub fn set_row_split(&mut self, split: f32) {
        if split.is_finite() {
            self.row_split = split.clamp(0.15, 0.85);
        }
    }

    /// Splits the visible views into the top and bottom rows (first half on top).
    pub fn rows(visible: &[ViewKind]) -> (Vec<ViewKind>, Vec<ViewKind>) {
        let top = visible.len().div_ceil(2);
        (visible[..top].to_vec(), visible[top..].to_vec())
    }
}

/// Settings of the background sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SweepSettings {
    /// The swept quantity, one of [`SWEEPABLE`] (saved as its key).
    #[serde(with = "sweep_param_serde")]
    pub param: &'static Quantity,
    pub from: f64,
    pub to: f64,
    pub points: usize,
    /// Minimum run length per point [s] (each point runs max(t_min, 10 Tc)).
    pub t_min_s: f64,
    /// From `to` down to `from` instead of up.
    pub down: bool,
    /// Each point starts from the previous point's final state (jumps and hysteresis show;
    /// the points then run one after another).
    pub continue_state: bool,
    /// Measure λ1 at every point (the bifurcation view gains its λ1 strip; slower).
    pub lyapunov: bool,
}

impl Default for SweepSettings {
    fn default() -> Self {
        SweepSettings {
            param: &OMEGA,
            from: 200.0,
            to: 6000.0,
            points: 60,
            t_min_s: 0.05,
            down: false,
            continue_state: false,
            lyapunov: false,
        }
    }
}

impl SweepSettings {
    /// Checks the range against the swept parameter's slider range and the point count.
    pub fn validate(&self) -> Result<(), StateError> {
        check_slider(self.param, self.from)?;
        check_slider(self.param, self.to)?;
        if !(2..=2000).contains(&self.points) {
            return Err(StateError::OutOfRange {
                name: "points".into(),
                value: self.points.to_string(),
                allowed: "2 to 2000".into(),
            });
        }
        if !(self.t_min_s.is_finite() && self.t_min_s > 0.0 && self.t_min_s <= 10.0) {
            return Err(StateError::OutOfRange {
                name: "t_min".into(),
                value: gearscope_core::params::echo_f64(self.t_min_s),
                allowed: "more than 0 and at most 10 s".into(),
            });
        }
        Ok(())
    }
}

/// Resolution and folder of exports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ExportSettings {
    pub dir: PathBuf,
    pub width_px: u32,
    pub height_px: u32,
    /// Views and the window as SVG and PDF too, beside the PNG: the same layout, the page
    /// the export size at the screen's typography (1 pt a pixel up to 1280 × 800, more pixels
    /// a point beyond, so 1920 × 1200 px is a 1280 × 800 pt page).
    pub vector: bool,
}

impl Default for ExportSettings {
    fn default() -> Self {
        ExportSettings {
            dir: PathBuf::from("gearscope-export"),
            width_px: 1920,
            height_px: 1200,
            vector: false,
        }
    }
}

impl ExportSettings {
    pub fn validate(&self) -> Result<(), StateError> {
        for (name, v) in [("width", self.width_px), ("height", self.height_px)] {
            if !(64..=8192).contains(&v) {
                return Err(StateError::OutOfRange {
                    name: name.into(),
                    value: v.to_string(),
                    allowed: "64 to 8192 pixels".into(),
                });
            }
        }
        Ok(())
    }
}

/// Everything the app remembers and the UI edits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AppState {
    pub params: Params,
    /// Driving-gear speed ω1 [rad/s]; for a reduced set Ω (non-dimensional).
    pub omega: f64,
    /// Integrator of the live simulation and of the background sweeps.
    pub method: Method,
    /// Integration step requested [s] (shortened so that a revolution is whole steps); the
    /// adaptive method's output grid. For a reduced set in τ = ω_n t.
    pub dt_s: f64,
    /// Relative tolerance of the adaptive method.
    pub rtol: f64,
    /// The gear animation runs this many times slower than real time.
    pub time_dilation: f64,
    /// Factor on the dynamic displacements in the gears view.
    pub exaggeration: f64,
    pub views: [bool; 6],
    pub layout: Layout,
    pub last_params_file: Option<PathBuf>,
    pub export: ExportSettings,
    pub sweep: SweepSettings,
    /// Measure λ1 live (Newmark; the simulation runs a few times slower).
    pub lyapunov: bool,
    /// The gear pair's settings while a reduced set runs (never saved as such: see
    /// [`AppState::remembered`]).
    #[serde(skip)]
    pub stashed_gear: Option<Box<GearSettings>>,
}

impl Default for AppState {
    fn default() -> Self {
        AppState {
            params: Params::default_set(),
            omega: gearscope_core::params::DEFAULT_OMEGA_RAD_S,
            method: Method::Newmark,
            dt_s: 2.5e-7,
            rtol: 1e-9,
            time_dilation: 400.0,
            exaggeration: 50.0,
            views: [true; 6],
            layout: Layout::default(),
            last_params_file: None,
            export: ExportSettings::default(),
            sweep: SweepSettings::default(),
            lyapunov: false,
            stashed_gear: None,
        }
    }
}

/// Range of the integration step [s] offered in the UI.
pub const DT_RANGE_S: (f64, f64) = (2e-8, 2e-6);
/// Range of a reduced model's step in τ = ω_n t (the window starts at the model's step for
/// the top of the Ω slider, 2π/384 ≈ 0.016; 0.1 still gives 20 steps a period at Ω = 3).
pub const REDUCED_DT_RANGE: (f64, f64) = (1e-4, 0.1);
/// Range of the adaptive method's relative tolerance offered in the UI.
pub const RTOL_RANGE: (f64, f64) = (1e-12, 1e-5);
/// Range of the time dilation and of the exaggeration.
pub const DILATION_RANGE: (f64, f64) = (1.0, 100_000.0);
pub const EXAGGERATION_RANGE: (f64, f64) = (1.0, 1000.0);

impl AppState {
    /// The step range of the set in use: [`DT_RANGE_S`] [s], or [`REDUCED_DT_RANGE`] [τ].
    pub fn dt_range(&self) -> (f64, f64) {
        self.dt_bounds().1
    }

    fn dt_bounds(&self) -> Bounds {
        if self.params.reduced.is_some() {
            REDUCED_DT_BOUNDS
        } else {
            DT_BOUNDS
        }
    }

    /// The parameters and the speed, as one point the registry's keys are set on.
    pub fn operating_point(&self) -> OperatingPoint {
        OperatingPoint {
            params: self.params.clone(),
            omega: self.omega,
        }
    }

    /// The current value of a quantity (a slider's: ω, b, e_r); NaN for an unknown key.
    pub fn slider_value(&self, q: &Quantity) -> f64 {
        self.operating_point().get(q.key).unwrap_or(f64::NAN)
    }

    /// Sets a slider's value: checked against the slider range, then set by
    /// [`OperatingPoint::set`] (for parameters, [`Params::set_f64`]'s checks). On error nothing
    /// changes.
    pub fn set_slider(&mut self, q: &Quantity, value: f64) -> Result<(), StateError> {
        let value = check_slider(q, value)?;
        let mut op = self.operating_point();
        op.set(q.key, value)?;
        self.params = op.params;
        self.omega = op.omega;
        Ok(())
    }

    /// Sets the slider at position `u` (0..1).
    pub fn set_slider_position(&mut self, q: &Quantity, u: f64) -> Result<(), StateError> {
        let span = slider_span(q)?;
        self.set_slider(q, from_position(&span, u))
    }

    /// Sets any key of the parameter file from typed text (`true`/`false` for options).
    /// Validated as a whole; on error nothing changes.
    pub fn set_param_text(&mut self, key: &str, text: &str) -> Result<(), StateError> {
        let mut p = self.params.clone();
        p.apply_overrides(&[format!("{key}={}", text.trim())])?;
        self.params = p;
        Ok(())
    }

    /// Applies `key=value` (a parameter key, or `omega`), as `--set` and `--script` do; a
    /// slider's short name ([`slider_for`]: `b`, `f_alt`, …) stands for its key.
    pub fn apply_assignment(&mut self, text: &str) -> Result<(), StateError> {
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| ParamError::BadOverride {
                text: text.into(),
                reason: "expected key=value, e.g. mesh.b=3e-5 or omega=3000".into(),
            })?;
        let key = key.trim();
        let key = slider_for(&self.params, key).map_or(key, |q| q.key);
        match key {
            k if k == OMEGA.key => {
                let speed = speed_quantity(&self.params);
                self.set_slider(speed, parse_number(value)?)
            }
            "sweep.param" | "sweep.from" | "sweep.to" | "sweep.points" | "sweep.t_min"
            | "sweep.down" | "sweep.continue" | "sweep.lyapunov" => {
                self.set_sweep_text(key, value.trim())
            }
            "export.dir" => {
                if value.trim().is_empty() {
                    return Err(StateError::OutOfRange {
                        name: key.into(),
                        value: String::new(),
                        allowed: "a directory path".into(),
                    });
                }
                self.export.dir = PathBuf::from(value.trim());
                Ok(())
            }
            "export.width" | "export.height" => {
                let v = parse_number(value)?;
                if !(v.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&v)) {
                    return Err(StateError::OutOfRange {
                        name: key.into(),
                        value: value.trim().into(),
                        allowed: "a whole number of pixels, 64 to 8192".into(),
                    });
                }
                let px = v as u32;
                let mut e = self.export.clone();
                if key == "export.width" {
                    e.width_px = px;
                } else {
                    e.height_px = px;
                }
                e.validate()?;
                self.export = e;
                Ok(())
            }
            "export.vector" => {
                self.export.vector = match value.trim() {
                    "true" => true,
                    "false" => false,
                    v => {
                        return Err(StateError::OutOfRange {
                            name: key.into(),
                            value: v.into(),
                            allowed: "true or false".into(),
                        })
                    }
                };
                Ok(())
            }
            "dt" => self.set_dt(parse_number(value)?),
            "lyapunov" => {
                self.lyapunov = match value.trim() {
                    "true" => true,
                    "false" => false,
                    other => {
                        return Err(StateError::OutOfRange {
                            name: "lyapunov".into(),
                            value: other.into(),
                            allowed: "true or false".into(),
                        })
                    }
                };
                Ok(())
            }
            "rtol" => self.set_rtol(parse_number(value)?),
            "method" => {
                self.method = Method::from_name(value).ok_or_else(|| StateError::OutOfRange {
                    name: "method".into(),
                    value: value.trim().into(),
                    allowed: "newmark, rk4 or adaptive".into(),
                })?;
                Ok(())
            }
            _ => self.set_param_text(key, value),
        }
    }

    /// One sweep setting from text (the script's `sweep.KEY=VALUE`); the whole setting is
    /// checked when the sweep starts.
    fn set_sweep_text(&mut self, key: &str, value: &str) -> Result<(), StateError> {
        let flag = |v: &str| match v {
            "true" => Ok(true),
            "false" => Ok(false),
            _ => Err(StateError::OutOfRange {
                name: key.into(),
                value: v.into(),
                allowed: "true or false".into(),
            }),
        };
        let sw = &mut self.sweep;
        match key {
            "sweep.param" => {
                sw.param = sliders(&self.params)
                    .into_iter()
                    .find(|q| q.key == value)
                    .ok_or_else(|| StateError::OutOfRange {
                        name: key.into(),
                        value: value.into(),
                        allowed: sweepable_keys_for(&self.params),
                    })?
            }
            "sweep.from" => sw.from = parse_number(value)?,
            "sweep.to" => sw.to = parse_number(value)?,
            "sweep.t_min" => sw.t_min_s = parse_number(value)?,
            "sweep.points" => {
                sw.points = value.parse().map_err(|_| StateError::OutOfRange {
                    name: key.into(),
                    value: value.into(),
                    allowed: "a whole number, 2 to 2000".into(),
                })?
            }
            "sweep.down" => sw.down = flag(value)?,
            "sweep.lyapunov" => sw.lyapunov = flag(value)?,
            _ => sw.continue_state = flag(value)?,
        }
        Ok(())
    }

    /// The integrator settings of the live simulation and the sweeps.
    /// The sweep that the sweep panel describes, at the window's speed and integrator (check it
    /// with [`SweepSpec::validate`]).
    pub fn sweep_spec(&self) -> SweepSpec {
        let s = &self.sweep;
        let model = model_kind(&self.params);
        let base = SweepSpec::new(s.param.key, s.from, s.to, s.points);
        SweepSpec {
            model,
            // A reduced model's points run whole forcing periods (its own default).
            periods: if model.is_reduced() {
                model.default_periods()
            } else {
                base.periods
            },
            omega: self.omega,
            t_min: s.t_min_s,
            down: s.down,
            continue_state: s.continue_state,
            integrator: self.integrator(),
            waterfall_signals: vec![gearscope_core::sim::Signal::Delta],
            lyapunov: (s.lyapunov && self.method == Method::Newmark).then(|| {
                gearscope_core::lyapunov::LyapunovSettings {
                    exponents: 2,
                    ..Default::default()
                }
            }),
            ..base
        }
    }

    /// Checks the sweep the panel describes: the panel's own limits (slider ranges, at most
    /// 2000 points), then the sweep itself ([`SweepSpec::validate`]).
    pub fn check_sweep(&self) -> Result<(), StateError> {
        self.sweep.validate()?;
        self.sweep_spec().validate(&self.params)?;
        Ok(())
    }

    pub fn integrator(&self) -> IntegratorSettings {
        IntegratorSettings {
            method: self.method,
            dt: self.dt_s,
            rtol: self.rtol,
        }
    }

    pub fn set_rtol(&mut self, rtol: f64) -> Result<(), StateError> {
        set_in_range(&mut self.rtol, rtol, RTOL_BOUNDS)
    }

    /// The step, in [`AppState::dt_range`] (seconds, or τ for a reduced set).
    pub fn set_dt(&mut self, dt_s: f64) -> Result<(), StateError> {
        let bounds = self.dt_bounds();
        set_in_range(&mut self.dt_s, dt_s, bounds)
    }

    pub fn set_time_dilation(&mut self, factor: f64) -> Result<(), StateError> {
        set_in_range(&mut self.time_dilation, factor, DILATION_BOUNDS)
    }

    pub fn set_exaggeration(&mut self, factor: f64) -> Result<(), StateError> {
        set_in_range(&mut self.exaggeration, factor, EXAGGERATION_BOUNDS)
    }

    /// The views shown: those switched on, without the gear pair's drawing for a reduced
    /// model (it has no gears to draw).
    pub fn visible_views(&self) -> Vec<ViewKind> {
        let reduced = self.params.reduced.is_some();
        ViewKind::ALL
            .into_iter()
            .filter(|v| self.views[v.index()] && (!reduced || *v != ViewKind::Gears))
            .collect()
    }

    /// Repairs whatever a hand-edited or old state file got wrong: invalid parameters fall
    /// back to the defaults, out-of-range settings to theirs. Returns what was repaired.
    pub fn sanitize(&mut self) -> Vec<String> {
        let d = AppState::default();
        let mut fixed = Vec::new();
        // Only the gear pair's settings are remembered (a hand-edited file may say otherwise).
        if self.params.reduced.is_some() {
            fixed.push(
                "a reduced model's set is not remembered: parameters reset to the defaults".into(),
            );
            self.params = d.params.clone();
        }
        if let Err(e) = self.params.validate() {
            fixed.push(format!("parameters reset to the defaults ({e})"));
            self.params = d.params.clone();
        }
        if check_slider(&OMEGA, self.omega).is_err() {
            fixed.push(format!("ω = {} reset to {}", self.omega, d.omega));
            self.omega = d.omega;
        }
        if check_range("dt", self.dt_s, DT_RANGE_S, "s").is_err() {
            self.dt_s = d.dt_s;
            fixed.push("dt reset".into());
        }
        if check_range("rtol", self.rtol, RTOL_RANGE, "").is_err() {
            self.rtol = d.rtol;
            fixed.push("rtol reset".into());
        }
        if check_range("", self.time_dilation, DILATION_RANGE, "").is_err() {
            self.time_dilation = d.time_dilation;
        }
        if check_range("", self.exaggeration, EXAGGERATION_RANGE, "").is_err() {
            self.exaggeration = d.exaggeration;
        }
        if self.sweep.validate().is_err() {
            self.sweep = d.sweep.clone();
        }
        if self.export.validate().is_err() {
            self.export = d.export.clone();
        }
        let l = &mut self.layout;
        if !(l.row_split.is_finite() && (0.15..=0.85).contains(&l.row_split)) {
            l.row_split = 0.5;
        }
        if !l.weights.iter().all(|w| w.is_finite() && *w > 0.0) {
            l.weights = [1.0; 6];
        }
        if !(l.side_panel_width.is_finite() && (150.0..=800.0).contains(&l.side_panel_width)) {
            l.side_panel_width = 300.0;
        }
        let [w, h] = l.window_size_px;
        if !((320..=8192).contains(&w) && (240..=8192).contains(&h)) {
            l.window_size_px = [1280, 800];
        }
        fixed
    }
}

fn check_range(name: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<(), StateError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(StateError::OutOfRange {
            name: name.into(),
            value: gearscope_core::params::echo_f64(v),
            allowed: format!("{lo:e} to {hi:e} {unit}"),
        })
    }
}

/// A range-checked setting's name (as errors say it), range and unit.
type Bounds = (&'static str, (f64, f64), &'static str);
const DT_BOUNDS: Bounds = ("dt", DT_RANGE_S, "s");
const REDUCED_DT_BOUNDS: Bounds = ("dt", REDUCED_DT_RANGE, "(units of 1/ω_n)");
const RTOL_BOUNDS: Bounds = ("rtol", RTOL_RANGE, "");
const DILATION_BOUNDS: Bounds = ("time dilation", DILATION_RANGE, "×");
const EXAGGERATION_BOUNDS: Bounds = ("exaggeration", EXAGGERATION_RANGE, "×");

/// The range-checked setters' one body: `v` is stored only when it is in range.
fn set_in_range(field: &mut f64, v: f64, (name, range, unit): Bounds) -> Result<(), StateError> {
    check_range(name, v, range, unit)?;
    *field = v;
    Ok(())
}

pub use super::presets::{presets, Preset};
pub use super::sliders::{
    check_slider, from_position, is_bool_key, param_groups, param_groups_for, param_text,
    parse_number, slider_by_name, slider_for, slider_span, sliders, speed_quantity, sweepable_keys,
    sweepable_keys_for, to_position, StateError, SLIDERS, SWEEPABLE,
};
pub use super::state_files::{
    fresh_export_set, fresh_path, load_state, save_params, save_state, state_file_path,
    state_file_path_from,
};
pub use super::state_kinds::GearSettings;
