//! The paper's figures from the simulation core: data → [`scene::Scene`] → PNG, with a CSV of
//! the plotted data and a JSON sidecar of the settings beside every image.

mod bifurcation;
pub mod data;
mod impact;
pub mod map;
mod output;
mod waterfall;

use bifurcation::bifurcation;
pub use bifurcation::{lyapunov_strip, poincare_clouds};
pub use gearscope_render::scene;
use impact::impact;
pub use impact::{delta_band_plot, DeltaPlotStyle};
pub use output::{render_figure, FigureFiles, ImageFormat, PrintSize, COMMIT};
use waterfall::waterfall;
pub use waterfall::{waterfall_columns, waterfall_heights, WATERFALL_COLUMNS, WATERFALL_DECADES};

pub use data::{
    paper_sweep, AmplitudeScale, FigureData, FigureKind, FigureSettings, PaperSweep, Quality,
    WaterfallView, DRAFT_SWEEP_POINTS, PAPER_SWEEPS, SECTION_POINTS_DRAFT, SECTION_POINTS_PAPER,
};
use gearscope_core::analysis::{Impact, IMPACT_DEFINITION_NOTE};
use gearscope_core::model::Contact;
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
    #[error("{0}")]
    Invalid(String),
}

/// The figure palette (sRGB), shared with the app's views.
pub mod palette {
    use gearscope_render::Rgba;
    pub const BLUE: Rgba = [0.12, 0.38, 0.72, 1.0];
    pub const ORANGE: Rgba = [0.90, 0.50, 0.10, 1.0];
    pub const RED: Rgba = [0.80, 0.12, 0.12, 1.0];
    pub const GREEN: Rgba = [0.15, 0.55, 0.25, 1.0];
    pub const GREY: Rgba = [0.45, 0.45, 0.50, 1.0];
    pub const PURPLE: Rgba = [0.50, 0.20, 0.65, 1.0];
    /// The backlash band ±b.
    pub const GAP: Rgba = [0.85, 0.87, 0.92, 1.0];
}
use palette::*;

/// Colour of an impact class: none blue, single-sided orange, double-sided red.
pub fn impact_color(i: Impact) -> Rgba {
    match i {
        Impact::None => BLUE,
        Impact::Single => ORANGE,
        Impact::Double => RED,
    }
}

/// Legend of the impact-class colours (see [`impact_color`]).
pub fn impact_legend() -> Vec<(String, Rgba)> {
    [Impact::None, Impact::Single, Impact::Double]
        .map(|i| (i.short_name().to_string(), impact_color(i)))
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
        FigureKind::Phase | FigureKind::Gears | FigureKind::MapOmegaB | FigureKind::MapOmegaEr => {
            "-"
        }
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

// --- phase ----------------------------------------------------------------------------------

fn phase(d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let omega = d.settings.omega;
    let note = settings_note(d);
    let r = d.case(&OMEGA, omega)?;
    let poincare = r.poincare();
    let mut csv = String::from("t,delta,delta_dot,y1,dy1,theta1,dtheta1,poincare\n");
    let per_rev = r.grid.samples_per_rev as usize;
    for (i, s) in r.steady.iter().enumerate() {
        csv.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{}\n",
            s.t,
            s.delta,
            s.delta_dot,
            s.q[0],
            s.v[0],
            s.q[1],
            s.v[1],
            (i % per_rev.max(1) == 0) as u8
        ));
    }
    let mut panels = Vec::new();
    let specs: [(Signal, &str, &str); 3] = [
        (Signal::Delta, "mesh deflection δ [m]", "dδ/dt [m/s]"),
        (Signal::Y1, "lateral y1 [m]", "dy1/dt [m/s]"),
        (Signal::Theta1, "torsional θ1 [rad]", "dθ1/dt [rad/s]"),
    ];
    // The trajectory of the last two revolutions (all of it is in the CSV) and the Poincaré
    // points of the whole steady window.
    let tail = data::tail_revolutions(r, 2);
    for (i, (sig, xl, yl)) in specs.into_iter().enumerate() {
        // The states in the phase plane of `sig`.
        let portrait = |states: &[Sample]| -> Vec<[f32; 2]> {
            states
                .iter()
                .map(|s| [sig.of(s) as f32, sig.rate_of(s) as f32])
                .collect()
        };
        let line = Line {
            points: portrait(tail),
            color: BLUE,
            width_px: 1.0,
        };
        let cloud = Cloud {
            points: portrait(&poincare),
            color: RED,
            diameter_px: 6.0,
        };
        let x_range = padded_range(r.steady.iter().map(|s| sig.of(s)));
        let y_range = padded_range(r.steady.iter().map(|s| sig.rate_of(s)));
        let markers = if sig == Signal::Delta {
            vec![
                Marker {
                    x: r.b,
                    label: "+b".into(),
                    color: GREY,
                },
                Marker {
                    x: -r.b,
                    label: "−b".into(),
                    color: GREY,
                },
            ]
        } else {
            vec![]
        };
        panels.push(Panel {
            area: [i as f32 / 3.0, 0.0, (i + 1) as f32 / 3.0, 1.0],
            kind: PanelKind::Plot(Plot2d {
                x_range,
                y_range,
                lines: vec![line],
                clouds: vec![cloud],
                markers,
                ..Plot2d::new(
                    format!(
                        "({}) {}",
                        ["a", "b", "c"][i],
                        xl.split(" [").next().unwrap_or(xl)
                    ),
                    xl,
                    yl,
                )
            }),
        });
    }
    let steady = r.steady();
    let motion = steady.motion.describe_with(r.grid.revs_per_common_period);
    let title = format!(
        "Phase portraits at ω = {omega} rad/s: {} · {motion} ({} Poincaré clusters)",
        data::impact_title(r),
        steady.poincare_clusters
    );
    Ok(Figure {
        kind: FigureKind::Phase,
        scene: Scene {
            legend: vec![("• Poincaré points (once per revolution)".into(), RED)],
            title,
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({ "omega": omega, "impact": steady.impact, "motion": motion }),
    })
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
    let mut markers = vec![Marker {
        x: f_r,
        label: "f_r".into(),
        color: PURPLE,
    }];
    for n in 1..=harmonics {
        markers.push(Marker {
            x: n as f64 * f_m,
            label: if n == 1 {
                "f_m".into()
            } else {
                format!("{n}f_m")
            },
            color: RED,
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
    let f_m = runs[0].f_m();
    let f_max = 4.25 * f_m;
    let mut panels = Vec::new();
    // One tidy table: a row a point of a panel. `panel` says what x and y are: `time`
    // (x = t [s], y = δ [m]) or `spectrum` (x = frequency [Hz], y = amplitude of δ [m]).
    let mut csv = String::from("panel,model,x,y\n");
    let names = [
        "2-DOF torsional reference (Eq. 16)",
        "4-DOF lateral-torsional model",
    ];
    // One δ range for both models, so the panels compare at a glance.
    let common_delta_range = padded_range(runs.iter().flat_map(|r| {
        data::tail_revolutions(r, 1)
            .iter()
            .map(|s| s.delta)
            .chain([r.b, -r.b])
    }));
    for (i, r) in runs.iter().enumerate() {
        let tail = data::tail_revolutions(r, 1);
        for s in tail {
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
            "time t [s]",
            tail,
            r.b,
            common_delta_range,
            &DeltaPlotStyle {
                color: [GREEN, BLUE][i],
                max_points: usize::MAX,
                contact_marks: false,
            },
        );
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
            legend: vec![("±b: backlash gap (teeth apart)".into(), GREY)],
            title: format!("Model validation at ω = {omega} rad/s: Eq. 16 reference vs 4-DOF model (paper Fig. 2)"),
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({ "omega": omega }),
    })
}

// --- gears ----------------------------------------------------------------------------------

fn gears(d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let omega = d.settings.omega;
    let note = settings_note(d);
    let p = d.params.clone();
    let time = d.settings.time;
    let exaggeration = d.settings.exaggeration;
    let r = d.case(&OMEGA, omega)?;
    // The sample nearest the requested time (0: the end of the run).
    let s = if time > 0.0 {
        r.steady
            .iter()
            .min_by(|a, b| (a.t - time).abs().total_cmp(&(b.t - time).abs()))
            .copied()
    } else {
        r.steady.last().copied()
    }
    .ok_or_else(|| FigureError::Invalid("the run produced no samples".into()))?;
    let stat = gearscope_core::linear::static_equilibrium(&p);
    let pair = GearPair {
        z1: p.gear.z1,
        z2: p.gear.z2,
        module_m: p.gear.module,
        pressure_angle_rad: p.gear.pressure_angle,
    };
    let pose = gear_pose(&p, &pair, omega, &s, &stat.q, exaggeration);
    let contact = gearscope_core::model::Contact::of(s.delta, p.mesh.b);
    let style = GearStyle {
        contact: contact_color(contact),
        ..GearStyle::default()
    };
    let notes = vec![
        format!(
            "t = {}, δ = {}, F_m = {}",
            gearscope_render::si_text(s.t, "s", 6),
            gearscope_render::si_text(s.delta, "m", 4),
            gearscope_render::si_text(s.mesh_force, "N", 4)
        ),
        format!("contact: {}", contact_name(contact)),
        if exaggeration == 1.0 {
            "true scale (no exaggeration)".to_string()
        } else {
            format!("dynamic displacements ×{exaggeration} about the static equilibrium")
        },
    ];
    let a = pair.centre_distance_m();
    let r1 = pair.gear1().tip_radius_m();
    let r2 = pair.gear2().tip_radius_m();
    let full = GearsView {
        title: format!(
            "(a) gear pair z1 = {}, z2 = {}, m = {} mm",
            pair.z1,
            pair.z2,
            p.gear.module * 1e3
        ),
        pair,
        pose,
        style,
        centre_m: [0.5 * (a + r2 - r1), 0.0],
        width_m: 1.08 * (a + r1 + r2),
        notes,
    };
    let zoom = GearsView {
        title: "(b) mesh zone".into(),
        centre_m: pair.pitch_point_m(),
        width_m: 10.0 * p.gear.module,
        // The state is written once, in (a).
        notes: Vec::new(),
        ..full.clone()
    };
    let csv = format!(
        "t,y1,theta1,y2,theta2,delta,Fm,phi1,phi2,exaggeration\n{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{}\n",
        s.t, s.q[0], s.q[1], s.q[2], s.q[3], s.delta, s.mesh_force, pose.phi1_rad, pose.phi2_rad, exaggeration
    );
    Ok(Figure {
        kind: FigureKind::Gears,
        scene: Scene {
            legend: Vec::new(),
            title: format!(
                "The gear pair at ω = {omega} rad/s ({})",
                data::impact_title(r)
            ),
            note,
            panels: vec![
                Panel {
                    area: [0.0, 0.0, 0.6, 1.0],
                    kind: PanelKind::Gears(full),
                },
                Panel {
                    area: [0.6, 0.0, 1.0, 1.0],
                    kind: PanelKind::Gears(zoom),
                },
            ],
        },
        csv,
        facts: serde_json::json!({ "t": s.t, "contact": contact_name(contact), "exaggeration": exaggeration }),
    })
}

pub fn contact_color(c: gearscope_core::model::Contact) -> Rgba {
    match c {
        gearscope_core::model::Contact::Drive => RED,
        gearscope_core::model::Contact::Separated => GREY,
        gearscope_core::model::Contact::Back => PURPLE,
    }
}

pub fn contact_name(c: gearscope_core::model::Contact) -> &'static str {
    match c {
        gearscope_core::model::Contact::Drive => "drive flank",
        gearscope_core::model::Contact::Separated => "teeth apart (in the backlash gap)",
        gearscope_core::model::Contact::Back => "back flank",
    }
}

/// Pose of the drawn gears for a state: rigid rotation ω_i t plus θ_i, with the dynamic parts
/// of θ_i and y_i (about the static equilibrium `q_static`) multiplied by `exaggeration`. The
/// lateral coordinates are drawn perpendicular to the line of centres: the lumped model has no
/// centre-distance change, which a shift along the inclined line of action would add.
pub fn gear_pose(
    p: &gearscope_core::params::Params,
    pair: &GearPair,
    omega1: f64,
    s: &Sample,
    q_static: &[f64; 4],
    exaggeration: f64,
) -> GearPose {
    let omega2 = omega1 * p.gear.z1 as f64 / p.gear.z2 as f64;
    let ex = |i: usize| q_static[i] + exaggeration * (s.q[i] - q_static[i]);
    let _ = pair;
    let wrap = |x: f64| x.rem_euclid(2.0 * std::f64::consts::PI);
    GearPose {
        phi1_rad: wrap(omega1 * s.t) + ex(1),
        phi2_rad: wrap(omega2 * s.t) + ex(3),
        offset1_m: [0.0, ex(0)],
        offset2_m: [0.0, ex(2)],
    }
}
