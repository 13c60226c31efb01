//! The paper's figures from the simulation core: data → [`scene::Scene`] → PNG, with a CSV of
//! the plotted data and a JSON sidecar of the settings beside every image.

mod bifurcation;
pub mod data;
mod gears;
mod impact;
pub mod map;
mod mesh_figures;
mod output;
mod phase;
mod waterfall;

use bifurcation::bifurcation;
pub use bifurcation::{lyapunov_strip, poincare_clouds};
use gears::gears;
pub use gears::{contact_color, contact_name, gear_pose};
pub use gearscope_render::scene;
use impact::impact;
pub use impact::{
    delta_band_plot, event_label, event_mark, DeltaBandPlot, DeltaPlotStyle, TimeAxis,
    MESH_PERIOD_TIME_LABEL,
};
pub use output::{render_figure, FigureFiles, ImageFormat, PrintSize, COMMIT};
use phase::phase;
use waterfall::waterfall;
pub use waterfall::{waterfall_columns, waterfall_heights, WATERFALL_COLUMNS, WATERFALL_DECADES};

pub use data::{
    paper_sweep, AmplitudeScale, FigureData, FigureKind, FigureSettings, PaperSweep, Quality,
    WaterfallView, DRAFT_SWEEP_POINTS, PAPER_SWEEPS, SECTION_POINTS_DRAFT, SECTION_POINTS_PAPER,
};
use gearscope_core::analysis::{Impact, IMPACT_DEFINITION_NOTE};
use gearscope_core::params::{Quantity, BACKLASH, ERROR_AMPLITUDE, OMEGA};
use gearscope_core::sim::{run_case, CaseResult, CaseSpec, Signal};
use gearscope_core::solver::Sample;
use gearscope_core::sweep::{SweepError, SweepPoint};
use gearscope_render::{GearPair, GearPose, GearStyle, OrbitCamera, RenderError, Rgba};
use scene::{Band, Cloud, GearsView, Line, Marker, Panel, PanelKind, Plot2d, Scene, Waterfall3d};

#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error(transparent)]
    Case(#[from] gearscope_core::sim::CaseError),
    #[error(transparent)]
    Param(#[from] gearscope_core::params::ParamError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    File(#[from] gearscope_core::files::FileError),
    /// A run the figure needs diverged: nothing is drawn from it (exit code 3).
    #[error("{what} {why}: no figure is drawn from a diverged run")]
    Diverged { what: String, why: String },
    #[error("{0}")]
    Invalid(String),
}

impl FigureError {
    /// The error with the core's advice on a run too large (which names `simulate`'s and
    /// `sweep`'s flags) replaced by `steps` (too many steps) or `memory` (too much memory),
    /// in the flags of the command that drew the figure.
    pub fn with_advice(self, steps: &'static str, memory: &'static str) -> FigureError {
        let advise = |e: gearscope_core::sim::CaseError| e.with_advice(steps, memory);
        match self {
            FigureError::Case(e) => FigureError::Case(advise(e)),
            FigureError::Sweep(SweepError::Case(e)) => {
                FigureError::Sweep(SweepError::Case(advise(e)))
            }
            other => other,
        }
    }
}

/// `r` if it ran to its end, else the error that stops the figure (naming `what` and when it
/// diverged).
pub fn finished(r: &CaseResult, what: impl FnOnce() -> String) -> Result<&CaseResult, FigureError> {
    match &r.diverged {
        None => Ok(r),
        Some(d) => Err(FigureError::Diverged {
            what: what(),
            why: d.to_string(),
        }),
    }
}

/// `pts` if no point of the sweep over `axis` diverged, else the error naming the first that
/// did, when, and how many did.
pub fn all_finished<'p>(
    axis: &Quantity,
    pts: &'p [SweepPoint],
) -> Result<&'p [SweepPoint], FigureError> {
    let diverged: Vec<&SweepPoint> = pts.iter().filter(|p| p.diverged.is_some()).collect();
    match diverged.first() {
        None => Ok(pts),
        Some(p) => Err(FigureError::Diverged {
            what: format!(
                "the sweep point at {} ({} of {} points diverged)",
                impact::format_value(axis, p.value),
                diverged.len(),
                pts.len()
            ),
            why: p.diverged.clone().unwrap_or_default(),
        }),
    }
}

/// The figure palette (sRGB), shared with the app's views.
///
/// Every categorical colour is one of Paul Tol's ("Colour schemes and templates", SRON,
/// <https://personal.sron.nl/~pault/>; scheme named at each constant) or the Okabe–Ito set
/// (M. Okabe and K. Ito, "Color Universal Design", 2008), picked so that the classes one
/// figure shows stay apart for normal vision, under deuteranopia and in greyscale, and so
/// that a mark has at least 3:1 contrast with the white page (WCAG 2.1 non-text contrast);
/// `tests/referee/palette.rs` measures all three. No colour stands for two things in one
/// figure: the impact classes, the motion classes and the impact events each have their own.
pub mod palette {
    use gearscope_render::Rgba;

    /// An opaque sRGB colour from its hex code (0xRRGGBB).
    pub const fn hex(rgb: u32) -> Rgba {
        [
            ((rgb >> 16) & 0xff) as f32 / 255.0,
            ((rgb >> 8) & 0xff) as f32 / 255.0,
            (rgb & 0xff) as f32 / 255.0,
            1.0,
        ]
    }

    // Hues for data lines and reference marks, by name.
    /// Tol vibrant blue: the data line of a plot.
    pub const BLUE: Rgba = hex(0x0077BB);
    /// Okabe–Ito vermillion (the orange that keeps 3:1 on white).
    pub const ORANGE: Rgba = hex(0xD55E00);
    /// Tol vibrant red.
    pub const RED: Rgba = hex(0xCC3311);
    /// Tol bright green.
    pub const GREEN: Rgba = hex(0x228833);
    /// A neutral grey for reference lines (±b, zero).
    pub const GREY: Rgba = hex(0x777777);
    /// Tol bright purple.
    pub const PURPLE: Rgba = hex(0xAA3377);
    /// The backlash band ±b.
    pub const GAP: Rgba = [0.85, 0.87, 0.92, 1.0];

    // Impact classes, light to dark in grey (L* 62, 46, 22), apart under deuteranopia by
    // their blue–yellow contrast; their marks differ in shape too (see `impact_shape`).
    /// No impact: Tol medium-contrast light blue.
    pub const IMPACT_NONE: Rgba = hex(0x6699CC);
    /// Single-sided impact: Tol vibrant red.
    pub const IMPACT_SINGLE: Rgba = RED;
    /// Double-sided impact: Tol muted indigo.
    pub const IMPACT_DOUBLE: Rgba = hex(0x332288);

    // The events an impact figure marks on δ(t), apart from every impact class (whose
    // colour a trace may carry) and from each other: Okabe–Ito bluish green and black.
    /// Where the teeth separate (δ falls through +b).
    pub const CONTACT_LOST: Rgba = hex(0x009E73);
    /// Where the back flanks hit (δ falls through −b).
    pub const BACK_FLANK_HIT: Rgba = hex(0x000000);

    // Motion classes (regime maps, the λ1 strip), from Paul Tol's schemes: distinct hues
    // for period-1 … period-4, then one for longer periods; quasi-periodic and chaotic the
    // darkest, so the complex regions stand out in grey.
    /// period-1 (Tol vibrant blue), period-2 (Tol light cyan), period-3 (Tol light pink),
    /// period-4 (Tol high-contrast yellow), period-5 and longer (Tol muted green).
    pub const PERIOD: [Rgba; 5] = [
        BLUE,
        hex(0x99DDFF),
        hex(0xFFAABB),
        hex(0xDDAA33),
        hex(0x117733),
    ];
    /// Quasi-periodic: Tol muted wine.
    pub const QUASI_PERIODIC: Rgba = hex(0x882255);
    /// Chaotic: black.
    pub const CHAOTIC: Rgba = hex(0x000000);
    /// Undetermined: a mid grey (3.5:1 on white, so it still marks a point).
    pub const UNDETERMINED: Rgba = hex(0x888888);
    /// A diverged cell of a regime map: a dark grey.
    pub const DIVERGED: Rgba = hex(0x444444);

    // The two directions of a swept frequency response (`figure ks-frc`), drawn over the
    // impact shades (`super::impact_shade`): ΔE00 ≥ 22 from each other and ≥ 37 from every
    // shade, in normal vision and under deuteranopia, and ≥ 3.8:1 against every shade; their
    // marks differ in shape too (▲ up, ▼ down).
    /// Swept up: Tol high-contrast blue.
    pub const SWEEP_UP: Rgba = hex(0x004488);
    /// Swept down: Tol muted wine.
    pub const SWEEP_DOWN: Rgba = hex(0x882255);
}
use palette::*;

/// Colour of an impact class: none light blue, single-sided red, double-sided indigo (see
/// [`palette`]).
pub fn impact_color(i: Impact) -> Rgba {
    match i {
        Impact::None => IMPACT_NONE,
        Impact::Single => IMPACT_SINGLE,
        Impact::Double => IMPACT_DOUBLE,
    }
}

/// The light shade of an impact class for a region under data (`figure ks-frc`): its colour
/// mixed with the white page, opaque (so that a key's swatch is measured as it is seen) and
/// the lighter the lighter the class (none 20 %, single-sided 30 %, double-sided 40 % of the
/// colour): the three stay ΔE00 ≥ 17 apart in normal vision and under deuteranopia, in
/// order in grey (L* 92, 82, 70).
pub fn impact_shade(i: Impact) -> Rgba {
    let share = match i {
        Impact::None => 0.2,
        Impact::Single => 0.3,
        Impact::Double => 0.4,
    };
    let [r, g, b, _] = impact_color(i);
    let on_white = |c: f32| c * share + (1.0 - share);
    [on_white(r), on_white(g), on_white(b), 1.0]
}

/// The mark of an impact class, the second cue beside its colour, as the impact figures mark
/// the events that define the classes: single-sided ● (the teeth part: "contact lost" ●),
/// double-sided ▼ (the back flanks hit: "back-flank hit" ▼), none ◆.
pub fn impact_shape(i: Impact) -> scene::MarkerShape {
    match i {
        Impact::None => scene::MarkerShape::Diamond,
        Impact::Single => scene::MarkerShape::Circle,
        Impact::Double => scene::MarkerShape::TriangleDown,
    }
}

/// Key of the impact classes as marks (see [`impact_color`], [`impact_shape`]): "◆ no
/// impact", "● single-sided", "▼ double-sided".
pub fn impact_legend() -> Vec<(String, Rgba)> {
    [Impact::None, Impact::Single, Impact::Double]
        .map(|i| {
            (
                format!("{} {}", impact_shape(i).glyph(), i.short_name()),
                impact_color(i),
            )
        })
        .to_vec()
}

/// Key of the impact classes as swatches, for filled cells (regime maps): "■ no impact", ….
pub fn impact_swatches() -> Vec<(String, Rgba)> {
    [Impact::None, Impact::Single, Impact::Double]
        .map(|i| {
            (
                format!("{} {}", scene::MarkerShape::Square.glyph(), i.short_name()),
                impact_color(i),
            )
        })
        .to_vec()
}

/// One figure ready to write: the scene and its data table.
pub struct Figure {
    pub kind: FigureKind,
    pub scene: Scene,
    /// CSV text of the plotted data.
    pub csv: String,
    /// Extra facts for the JSON sidecar.
    pub facts: serde_json::Value,
}

/// Data range with 5 % padding; [0, 1] without finite data.
pub fn padded_range(values: impl Iterator<Item = f64>) -> [f64; 2] {
    let (lo, hi) = values
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return [0.0, 1.0];
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1e-12) * 0.1
    };
    [lo - pad, hi + pad]
}

fn settings_note(d: &FigureData<'_>) -> String {
    let s = &d.settings;
    format!(
        "{} quality · {} dt = {:.3e} s · first 60 % of each run discarded · Poincaré: {} · {}",
        match s.quality {
            Quality::Draft => "draft",
            Quality::Paper => "paper",
        },
        s.method,
        s.dt,
        match s.section {
            gearscope_core::sweep::Section::Tc => "once per common period Tc",
            gearscope_core::sweep::Section::Revolution => "once per driving-gear revolution",
        },
        IMPACT_DEFINITION_NOTE
    )
}

/// Builds `kind` from (possibly cached) runs.
pub fn build(kind: FigureKind, d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let mut fig = build_laid_out(kind, d)?;
    if d.settings.one_column() {
        stack_panels(&mut fig.scene.panels);
    }
    Ok(fig)
}

/// Panels side by side put one under another, in letter or reading order, each keeping its share of
/// the height: at one column (85 mm) two plots abreast are each too narrow for their tick
/// labels. The printed height then follows the rows (`PrintSize::fitted_to`).
pub fn stack_panels(panels: &mut [Panel]) {
    let abreast = panels.iter().enumerate().any(|(i, a)| {
        panels[i + 1..].iter().any(|b| {
            let overlap_y = a.area[1] < b.area[3] - 1e-4 && b.area[1] < a.area[3] - 1e-4;
            let overlap_x = a.area[0] < b.area[2] - 1e-4 && b.area[0] < a.area[2] - 1e-4;
            overlap_y && !overlap_x
        })
    });
    if !abreast {
        return;
    }
    // By panel letter where every panel has one (Fig. 2 letters its columns), else by place.
    let letter = |p: &Panel| {
        let title = match &p.kind {
            PanelKind::Plot(plot) => &plot.title,
            PanelKind::Waterfall(wf) => &wf.title,
            PanelKind::Gears(g) => &g.title,
        };
        let mut c = title.chars();
        match (c.next(), c.next(), c.next()) {
            (Some('('), Some(l), Some(')')) if l.is_ascii_lowercase() => Some(l),
            _ => None,
        }
    };
    let mut order: Vec<usize> = (0..panels.len()).collect();
    if panels.iter().all(|p| letter(p).is_some()) {
        order.sort_by_key(|&i| letter(&panels[i]));
    } else {
        order.sort_by(|&i, &j| {
            let (a, b) = (panels[i].area, panels[j].area);
            a[1].total_cmp(&b[1]).then(a[0].total_cmp(&b[0]))
        });
    }
    let total: f32 = panels.iter().map(|p| p.area[3] - p.area[1]).sum();
    let mut top = 0.0f32;
    for i in order {
        let h = (panels[i].area[3] - panels[i].area[1]) / total.max(1e-6);
        panels[i].area = [0.0, top, 1.0, top + h];
        top += h;
    }
}

/// The figure at its own layout (two columns and screen).
fn build_laid_out(kind: FigureKind, d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    match kind {
        FigureKind::WaterfallOmega | FigureKind::WaterfallB | FigureKind::WaterfallEr => {
            waterfall(SweptFigure::new(kind, d), d)
        }
        FigureKind::BifurcationOmega | FigureKind::BifurcationB | FigureKind::BifurcationEr => {
            bifurcation(SweptFigure::new(kind, d), d)
        }
        FigureKind::ImpactOmega | FigureKind::ImpactB | FigureKind::ImpactEr => {
            impact(SweptFigure::new(kind, d), d)
        }
        FigureKind::Phase => phase(d),
        FigureKind::Validation => validation(d),
        FigureKind::Gears => gears(d),
        FigureKind::MapOmegaB => map::preset(kind, &BACKLASH, d),
        FigureKind::MapOmegaEr => map::preset(kind, &ERROR_AMPLITUDE, d),
        FigureKind::Stiffness => mesh_figures::stiffness(d),
        FigureKind::KsFrc => mesh_figures::ks_frc(d),
    }
}

fn axis_suffix(axis: &Quantity, d: &FigureData<'_>) -> String {
    if axis.key == OMEGA.key {
        String::new()
    } else {
        format!(" at {} = {} {}", OMEGA.symbol, d.settings.omega, OMEGA.unit)
    }
}

fn fig_no(kind: FigureKind) -> &'static str {
    match kind {
        FigureKind::Validation => "2",
        FigureKind::WaterfallOmega => "3",
        FigureKind::BifurcationOmega => "4",
        FigureKind::ImpactOmega => "5",
        FigureKind::WaterfallB => "6",
        FigureKind::BifurcationB => "7",
        FigureKind::ImpactB => "8",
        FigureKind::WaterfallEr => "9",
        FigureKind::BifurcationEr => "10",
        FigureKind::ImpactEr => "11",
        FigureKind::Phase
        | FigureKind::Gears
        | FigureKind::MapOmegaB
        | FigureKind::MapOmegaEr
        | FigureKind::Stiffness
        | FigureKind::KsFrc => "-",
    }
}

/// What the figures against a swept axis (paper Figs. 3–11) share: the settings note and
/// the title's tail " against {axis}{suffix} (paper Fig. N)", taken before the runs borrow
/// the data.
struct SweptFigure {
    kind: FigureKind,
    axis: &'static Quantity,
    title_tail: String,
    note: String,
}

impl SweptFigure {
    /// The frame of `kind`, against its axis (ω where it names none).
    fn new(kind: FigureKind, d: &FigureData<'_>) -> Self {
        let axis = kind.axis().unwrap_or(&OMEGA);
        let suffix = axis_suffix(axis, d);
        SweptFigure {
            kind,
            axis,
            title_tail: format!(
                " against {}{suffix} (paper Fig. {})",
                axis.symbol,
                fig_no(kind)
            ),
            note: settings_note(d),
        }
    }

    /// The figure, titled `what` followed by the tail.
    fn finish(
        self,
        what: &str,
        legend: Vec<(String, Rgba)>,
        panels: Vec<Panel>,
        csv: String,
        facts: serde_json::Value,
    ) -> Figure {
        Figure {
            kind: self.kind,
            scene: Scene {
                legend,
                title: format!("{what}{}", self.title_tail),
                note: self.note,
                panels,
            },
            csv,
            facts,
        }
    }
}

// --- validation -----------------------------------------------------------------------------

/// A spectrum as (frequency [Hz], log10 amplitude) points up to `f_max`, amplitudes floored at
/// `floor`, and the largest log10 amplitude.
pub fn log_spectrum_points(
    sp: &gearscope_core::analysis::Spectrum,
    f_max: f64,
    floor: f64,
) -> (Vec<[f32; 2]>, f64) {
    let points: Vec<[f32; 2]> = (1..sp.amplitude.len())
        .take_while(|&k| sp.frequency(k) <= f_max)
        .map(|k| {
            [
                sp.frequency(k) as f32,
                sp.amplitude[k].max(floor).log10() as f32,
            ]
        })
        .collect();
    let top = points
        .iter()
        .map(|p| p[1] as f64)
        .fold(f64::NEG_INFINITY, f64::max);
    (points, top)
}

/// The amplitude spectrum of δ as a plot (the validation figure's and the window's): `line`
/// (log10 amplitudes, see [`log_spectrum_points`]) over 0..`f_max` [Hz] and the six decades
/// below `top`, marked at `f_r` and at the first `harmonics` multiples of `f_m`.
pub fn spectrum_plot(
    title: String,
    y_label: &str,
    line: Line,
    f_max: f64,
    top: f64,
    f_r: f64,
    f_m: f64,
    harmonics: u32,
) -> Plot2d {
    // Light, under the data: a marker names a frequency without covering the peak at it.
    let light = |[r, g, b, _]: Rgba| [r, g, b, 0.4];
    let mut markers = vec![Marker {
        x: f_r,
        label: "fᵣ".into(),
        color: light(PURPLE),
    }];
    for n in 1..=harmonics {
        markers.push(Marker {
            x: n as f64 * f_m,
            label: if n == 1 {
                "fₘ".into()
            } else {
                format!("{n}fₘ")
            },
            color: light(RED),
        });
    }
    Plot2d {
        x_range: [0.0, f_max],
        y_range: [top - 6.0, top],
        y_log: true,
        lines: vec![line],
        markers,
        ..Plot2d::new(title, "frequency [Hz]", y_label)
    }
}

fn spectrum_line(r: &CaseResult, f_max: f64, color: Rgba) -> (Line, f64) {
    let (points, top) = log_spectrum_points(&r.spectrum(Signal::Delta), f_max, 1e-12);
    (
        Line {
            points,
            color,
            width_px: 1.2,
        },
        top,
    )
}

/// The validation's two runs at `--omega`: the 2-DOF torsional reference (Eq. 16), then
/// the 4-DOF model (also read by `gearscope reproduce`).
pub fn validation_runs(d: &FigureData<'_>) -> Result<Vec<CaseResult>, FigureError> {
    let omega = d.settings.omega;
    let t_end = d.settings.case_length(omega, d.params);
    let mut runs = Vec::new();
    for model in [
        gearscope_core::model::ModelKind::Torsional,
        gearscope_core::model::ModelKind::LateralTorsional,
    ] {
        let mut spec = CaseSpec::new(omega, t_end, d.settings.method, d.settings.dt);
        spec.model = model;
        runs.push(run_case(d.params, &spec, &mut |_, _| {})?);
    }
    Ok(runs)
}

fn validation(d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let omega = d.settings.omega;
    let note = settings_note(d);
    let runs = validation_runs(d)?;
    for (r, name) in runs.iter().zip(["the 2-DOF reference", "the 4-DOF model"]) {
        finished(r, || format!("{name} at ω = {omega} rad/s"))?;
    }
    let f_m = runs[0].f_m();
    let f_max = 4.25 * f_m;
    let mut panels = Vec::new();
    // One tidy table: a row a point of a panel. `panel` says what x and y are: `time`
    // (x = t [s], y = δ [m], every integration step of the revolution drawn) or `spectrum`
    // (x = frequency [Hz], y = amplitude of δ [m]).
    let mut csv = String::from("panel,model,x,y\n");
    let names = ["2-DOF reference (Eq. 16)", "4-DOF model"];
    // The last revolution of each at every integration step (the runs keep the analysis
    // samples only), drawn against (t − t₀)/Tₘ from its start t₀.
    let mut revolutions = Vec::new();
    for r in &runs {
        let tail = data::tail_revolutions(r, 1);
        let window = [
            tail.first().map_or(0.0, |s| s.t),
            tail.last().map_or(0.0, |s| s.t),
        ];
        let steps = data::integration_steps(d.params, r, window[0], window[1]).map_err(|e| {
            FigureError::Diverged {
                what: format!("the last revolution at ω = {omega} rad/s, re-integrated"),
                why: e.to_string(),
            }
        })?;
        revolutions.push((window, steps));
    }
    // One δ range for both models, so the panels compare at a glance.
    let common_delta_range = padded_range(
        runs.iter()
            .zip(&revolutions)
            .flat_map(|(r, rev)| rev.1.samples.iter().map(|s| s.delta).chain([r.b, -r.b])),
    );
    let min_points = d.settings.line_points(0.5);
    for (i, (r, (window, steps))) in runs.iter().zip(&revolutions).enumerate() {
        for s in impact::covering(&steps.samples, *window) {
            csv.push_str(&format!(
                "time,{},{:e},{:e}\n",
                ["2dof", "4dof"][i],
                s.t,
                s.delta
            ));
        }
        let mut plot = delta_band_plot(
            format!(
                "({}) {}: δ(t), one revolution; {}",
                ["a", "c"][i],
                names[i],
                data::impact_title(r)
            ),
            MESH_PERIOD_TIME_LABEL,
            &steps.samples,
            r.b,
            common_delta_range,
            &TimeAxis {
                origin_s: window[0],
                unit_s: 1.0 / r.f_m(),
                window_s: *window,
            },
            &DeltaPlotStyle {
                color: [GREEN, BLUE][i],
                min_points,
                contact_marks: false,
            },
        )
        .plot;
        plot.legend.clear();
        panels.push(Panel {
            area: [0.5 * i as f32, 0.0, 0.5 * (i + 1) as f32, 0.5],
            kind: PanelKind::Plot(plot),
        });
    }
    let lines: Vec<(Line, f64)> = runs
        .iter()
        .enumerate()
        .map(|(i, r)| spectrum_line(r, f_max, [GREEN, BLUE][i]))
        .collect();
    let top = lines
        .iter()
        .map(|l| l.1)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil();
    for (i, (line, _)) in lines.into_iter().enumerate() {
        let r = &runs[i];
        let sp = r.spectrum(Signal::Delta);
        for k in 1..sp.amplitude.len() {
            if sp.frequency(k) > f_max {
                break;
            }
            csv.push_str(&format!(
                "spectrum,{},{:e},{:e}\n",
                ["2dof", "4dof"][i],
                sp.frequency(k),
                sp.amplitude[k]
            ));
        }
        panels.push(Panel {
            area: [0.5 * i as f32, 0.5, 0.5 * (i + 1) as f32, 1.0],
            kind: PanelKind::Plot(spectrum_plot(
                format!("({}) {}: amplitude spectrum of δ", ["b", "d"][i], names[i]),
                "amplitude [m]",
                line,
                f_max,
                top,
                r.f_r(),
                f_m,
                3,
            )),
        });
    }
    Ok(Figure {
        kind: FigureKind::Validation,
        scene: Scene {
            legend: vec![(impact::BACKLASH_LABEL.into(), GREY)],
            title: format!("Model validation at ω = {omega} rad/s: Eq. 16 reference vs 4-DOF model (paper Fig. 2)"),
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({
            "omega": omega,
            "time_axis": "x = (t − t0)/Tm: mesh periods from the start t0 of the revolution drawn",
            "t0_s": revolutions.iter().map(|(w, _)| w[0]).collect::<Vec<_>>(),
            "mesh_period_s": 1.0 / f_m,
            "integration_step_s": runs.iter().map(|r| r.grid.dt).collect::<Vec<_>>(),
            "reintegration_max_deviation_m": revolutions
                .iter()
                .map(|(_, s)| s.max_deviation_m)
                .collect::<Vec<_>>(),
            "models": ["2dof", "4dof"],
        }),
    })
}
