//! Two figures of the mesh and of the field's classic gear model: the mesh stiffness over the
//! mesh cycle (`figure stiffness`) and Kahraman and Singh's single-DOF gear pair swept up and
//! down (`figure ks-frc`).
//!
//! - stiffness: k_m(ψ) = k̄·s(ψ) over two mesh cycles (ψ/2π from 0 to 2), evaluated by the
//!   shape the equations use (`StiffnessShape::relative`) at a point per pixel column of the
//!   sharpest output or finer, with every jump of a rectangular wave drawn as a vertical step
//!   at its exact phase (the zone edges, centre ± (ε − ⌊ε⌋)/2) and the extremes at theirs; its
//!   mean k̄ as a grey line; and the harmonic amplitudes √(αₙ² + βₙ²), n = 1..12, relative to
//!   k̄, as stems (`StiffnessShape::harmonics`: closed forms for the rectangular wave). A set
//!   whose stiffness is constant is drawn as the rectangular wave of its own gear geometry
//!   (the contact ratio of `gearscope geometry`, the zone centred at 0 cycles), and the title
//!   says so; a set without a geometry (a reduced model) as its constant.
//! - ks-frc: two continued sweeps of Ω = ω_m/ω_n over 0.4..1.6, up and then down from the top,
//!   each point started from the one before's final state (so the branches persist and the
//!   jumps show); x₁ is the first-harmonic amplitude of x at Ω over each point's steady window.
//!   Under the curves each Ω interval is shaded by its impact class; where the two directions
//!   disagree anywhere the shading has two rows, the up sweep's class in the lower half and the
//!   down sweep's in the upper. The parameters are the set's `[sdof]`, else the `ks1990`
//!   preset.

mod ks_frc;
pub(super) use ks_frc::ks_frc;

use super::*;
use gearscope_core::mesh::{self, MeshStiffnessSpec, StiffnessKind, StiffnessShape};
use gearscope_core::params::Params;
use gearscope_render::scene::MarkerShape;

/// Mesh cycles the stiffness is drawn over.
const STIFFNESS_CYCLES: f64 = 2.0;
/// Harmonics of the stiffness drawn as stems.
const STIFFNESS_HARMONICS: usize = 12;

// --- stiffness ------------------------------------------------------------------------------

/// The shape the stiffness figure draws and what its title and sidecar say of it.
struct DrawnStiffness {
    shape: StiffnessShape,
    /// The title's account of the shape ("rectangular, ε = 1.60 (k_max/k_min = 2)").
    what: String,
    /// Where the shape comes from, for the sidecar.
    source: String,
    /// `own` (the set's), `geometry` (the rectangular wave of the set's gear geometry, whose
    /// own stiffness is constant) or `constant` (no geometry to derive one from).
    drawn: &'static str,
    /// The contact ratio of a rectangular wave.
    contact_ratio: Option<f64>,
}

/// k_max/k_min of a shape as a title writes it: "2", "1.50".
fn ratio_text(shape: &StiffnessShape) -> String {
    let e = shape.extremes();
    let ratio = e.max / e.min;
    if (ratio - ratio.round()).abs() < 1e-9 {
        format!("{ratio:.0}")
    } else {
        format!("{ratio:.2}")
    }
}

/// The title's account of a shape.
fn shape_title(shape: &StiffnessShape) -> String {
    let ratio = ratio_text(shape);
    match *shape {
        StiffnessShape::Constant => "constant".into(),
        StiffnessShape::Rectangular { contact_ratio, .. } => {
            format!("rectangular, ε = {contact_ratio:.2} (k_max/k_min = {ratio})")
        }
        StiffnessShape::Fourier(coefficients) => format!(
            "Fourier series of {} harmonic{} (k_max/k_min = {ratio})",
            coefficients.len(),
            if coefficients.len() == 1 { "" } else { "s" }
        ),
        StiffnessShape::Table(table) => {
            format!("table of {} points (k_max/k_min = {ratio})", table.points())
        }
    }
}

/// Where the set's own stiffness comes from (as `gearscope stiffness` says it).
fn source_of(p: &Params) -> String {
    p.stiffness_source()
}

/// The shape to draw for `p`: its own where it varies; for a constant set the rectangular
/// wave of its gear geometry (the zone centred at 0 cycles, as `kind = "rectangular"` without
/// a phase), where it has a geometry; else the constant.
fn drawn_stiffness(p: &Params) -> DrawnStiffness {
    let own = p.stiffness_shape();
    if !own.is_constant() {
        let contact_ratio = match own {
            StiffnessShape::Rectangular { contact_ratio, .. } => Some(contact_ratio),
            _ => None,
        };
        return DrawnStiffness {
            shape: own,
            what: shape_title(&own),
            source: source_of(p),
            drawn: "own",
            contact_ratio,
        };
    }
    // A reduced model's equivalent pair (one tooth) has no geometry: `derived` refuses it.
    let from_geometry = p.geometry().derived().ok().and_then(|g| {
        let spec = MeshStiffnessSpec {
            kind: StiffnessKind::Rectangular,
            contact_ratio: g.contact_ratio,
            phase: 0.0,
            ..MeshStiffnessSpec::default()
        };
        StiffnessShape::of(&spec)
            .ok()
            .filter(|s| !s.is_constant())
            .map(|s| (g.contact_ratio, s))
    });
    match from_geometry {
        Some((contact_ratio, shape)) => DrawnStiffness {
            shape,
            what: format!(
                "rectangular k_m of the geometry's ε = {contact_ratio:.2}; the set's own is constant"
            ),
            source: format!(
                "rectangular from the gear geometry: ε = {contact_ratio:.4}, double-pair zone at 0 cycles, mean mesh.km; the set's own is constant ({})",
                source_of(p)
            ),
            drawn: "geometry",
            contact_ratio: Some(contact_ratio),
        },
        None => DrawnStiffness {
            shape: own,
            what: "constant (no gear geometry to derive a rectangular k_m from)".into(),
            source: source_of(p),
            drawn: "constant",
            contact_ratio: None,
        },
    }
}

/// How near a jump [cycles] a sample stands for the jump (far below a pixel column at any
/// size: 2 cycles over 8192 columns is 2.4e-4).
const JUMP_TOLERANCE_CYCLES: f64 = 1e-9;

/// The jumps of a rectangular wave inside 0 < s < `cycles`: (phase [cycles], s just before,
/// s just after), in phase order; none for another shape. The zone of ε − ⌊ε⌋ cycles is
/// centred at `centre`, s = (⌊ε⌋ + 1)/ε inside it and ⌊ε⌋/ε outside (the levels the shape
/// evaluates).
fn rectangular_jumps(shape: &StiffnessShape, cycles: f64) -> Vec<(f64, f64, f64)> {
    let StiffnessShape::Rectangular {
        contact_ratio,
        centre,
    } = *shape
    else {
        return Vec::new();
    };
    let pairs = if contact_ratio >= 2.0 { 2.0 } else { 1.0 };
    let zone = contact_ratio - pairs;
    if !(zone > 0.0) {
        return Vec::new();
    }
    let (low, high) = (pairs / contact_ratio, (pairs + 1.0) / contact_ratio);
    let mut jumps = Vec::new();
    for k in -1..=(cycles.ceil() as i64 + 1) {
        let c = centre + k as f64;
        jumps.push((c - 0.5 * zone, low, high));
        jumps.push((c + 0.5 * zone, high, low));
    }
    // A jump at an end would draw a step on the frame.
    jumps.retain(|j| j.0 > JUMP_TOLERANCE_CYCLES && j.0 < cycles - JUMP_TOLERANCE_CYCLES);
    jumps.sort_by(|a, b| a.0.total_cmp(&b.0));
    jumps
}

/// k = `mean`·s over 0..`cycles` [cycles] as (phase [cycles], k) points: `columns` + 1 evenly
/// spaced phases (at least a point a pixel column), the extremes at their phases, and every
/// jump of a rectangular wave as two points at its exact phase (a vertical step, never a
/// slope between samples).
fn stiffness_curve(
    shape: &StiffnessShape,
    mean: f64,
    cycles: f64,
    columns: usize,
) -> Vec<[f64; 2]> {
    let n = columns.max(2);
    let mut phases: Vec<f64> = (0..=n).map(|j| cycles * j as f64 / n as f64).collect();
    let extremes = shape.extremes();
    for at in [extremes.min_at_cycles, extremes.max_at_cycles] {
        for k in 0..=(cycles.ceil() as i64) {
            let s = at + k as f64;
            if (0.0..=cycles).contains(&s) {
                phases.push(s);
            }
        }
    }
    phases.sort_by(f64::total_cmp);
    phases.dedup();
    let jumps = rectangular_jumps(shape, cycles);
    // A phase on a jump is the jump's two points: the wave evaluated there may round to
    // either side of its edge.
    phases.retain(|s| {
        !jumps
            .iter()
            .any(|j| (j.0 - s).abs() < JUMP_TOLERANCE_CYCLES)
    });
    // A rectangular wave's level between its jumps, starting from the middle of its first
    // stretch (far from an edge: a jump within rounding of an end of the range is not drawn,
    // and the stretch beside it keeps its level up to the end); None: evaluate the shape.
    let mut level = jumps.first().map(|j| mean * shape.relative(0.5 * j.0));
    let mut out = Vec::with_capacity(phases.len() + 2 * jumps.len());
    let mut next_jump = jumps.iter().peekable();
    for s in phases {
        while let Some(&&(at, before, after)) = next_jump.peek() {
            if at > s {
                break;
            }
            out.push([at, mean * before]);
            out.push([at, mean * after]);
            level = Some(mean * after);
            next_jump.next();
        }
        out.push([s, level.unwrap_or_else(|| mean * shape.relative(s))]);
    }
    out
}

/// `figure stiffness`: k_m over two mesh cycles and its harmonics (see the module's doc).
pub(super) fn stiffness(d: &FigureData<'_>) -> Result<Figure, FigureError> {
    let p = d.params;
    let drawn = drawn_stiffness(p);
    let mean = p.mesh.km;
    // A reduced model's stiffness is non-dimensional (k̄ = 1, or α for the Duffing).
    let (k_label, k_column, k_symbol, unit) = if p.reduced.is_some() {
        (
            "mesh stiffness k (non-dimensional)",
            "k_nondimensional",
            "k",
            "non-dimensional",
        )
    } else {
        ("mesh stiffness k_m [N/m]", "k_n_per_m", "k_m", "N/m")
    };
    let curve = stiffness_curve(
        &drawn.shape,
        mean,
        STIFFNESS_CYCLES,
        d.settings.line_points(1.0),
    );
    let report = mesh::report(
        &drawn.shape,
        mean,
        STIFFNESS_HARMONICS,
        drawn.source.clone(),
    );
    let amplitudes: Vec<f64> = report
        .alpha
        .iter()
        .zip(&report.beta)
        .map(|(a, b)| a.hypot(*b))
        .collect();
    // One tidy table; `block` says which columns a row fills.
    let mut csv = format!("block,phase_cycles,{k_column},harmonic,alpha,beta,amplitude\n");
    for [s, k] in &curve {
        csv.push_str(&format!("k,{s:e},{k:e},,,,\n"));
    }
    let mut harmonics_json = Vec::new();
    for (i, ((alpha, beta), amplitude)) in report
        .alpha
        .iter()
        .zip(&report.beta)
        .zip(&amplitudes)
        .enumerate()
    {
        csv.push_str(&format!(
            "harmonic,,,{},{alpha:e},{beta:e},{amplitude:e}\n",
            i + 1
        ));
        harmonics_json.push(serde_json::json!({
            "n": i + 1,
            "alpha": alpha,
            "beta": beta,
            "amplitude": amplitude,
        }));
    }

    let wave = Line {
        points: curve.iter().map(|&[s, k]| [s as f32, k as f32]).collect(),
        color: BLUE,
        width_px: 1.2,
    };
    let mean_line = Line {
        points: vec![[0.0, mean as f32], [STIFFNESS_CYCLES as f32, mean as f32]],
        color: GREY,
        width_px: 1.0,
    };
    let cycle_plot = Plot2d {
        x_range: [0.0, STIFFNESS_CYCLES],
        y_range: padded_range(curve.iter().map(|c| c[1]).chain([mean])),
        lines: vec![mean_line, wave],
        ..Plot2d::new(
            format!("(a) {k_symbol} over two mesh cycles"),
            "mesh phase ψ/2π [cycles]",
            k_label,
        )
    };
    let top = amplitudes
        .iter()
        .copied()
        .filter(|a| a.is_finite())
        .fold(0.0, f64::max);
    let stems: Vec<Line> = amplitudes
        .iter()
        .enumerate()
        .map(|(i, &a)| Line {
            points: vec![[(i + 1) as f32, 0.0], [(i + 1) as f32, a as f32]],
            color: BLUE,
            width_px: 1.5,
        })
        .collect();
    let heads = Cloud {
        points: amplitudes
            .iter()
            .enumerate()
            .map(|(i, &a)| [(i + 1) as f32, a as f32])
            .collect(),
        color: BLUE,
        diameter_px: 5.0,
        shape: MarkerShape::Circle,
    };
    let harmonic_plot = Plot2d {
        // Whole harmonics 1..12 with room for their marks (ticks at the even ones).
        x_range: [0.4, STIFFNESS_HARMONICS as f64 + 0.6],
        y_range: if top > 0.0 {
            [0.0, 1.1 * top]
        } else {
            [0.0, 1.0]
        },
        lines: stems,
        clouds: vec![heads],
        ..Plot2d::new(
            format!("(b) harmonics of {k_symbol} over its mean"),
            "mesh harmonic n",
            "amplitude √(αₙ² + βₙ²)",
        )
    };
    let panels = vec![
        Panel {
            area: [0.0, 0.0, 0.58, 1.0],
            kind: PanelKind::Plot(cycle_plot),
        },
        Panel {
            area: [0.58, 0.0, 1.0, 1.0],
            kind: PanelKind::Plot(harmonic_plot),
        },
    ];
    let note = format!(
        "{k_symbol}(ψ) = mesh.km · s(ψ), s = 1 + Σ αₙ cos nψ + βₙ sin nψ, ψ the mesh phase · {}",
        drawn.source
    );
    Ok(Figure {
        kind: FigureKind::Stiffness,
        scene: Scene {
            legend: vec![
                (format!("━ {k_symbol}(ψ)"), BLUE),
                (format!("━ mean of {k_symbol}"), GREY),
            ],
            title: format!("Mesh stiffness over the mesh cycle: {}", drawn.what),
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({
            "drawn": drawn.drawn,
            "source": report.source,
            "unit": unit,
            "mean": report.mean_n_per_m,
            "min": report.min_n_per_m,
            "min_at_cycles": report.min_at_cycles,
            "max": report.max_n_per_m,
            "max_at_cycles": report.max_at_cycles,
            "contact_ratio": drawn.contact_ratio,
            "harmonics": harmonics_json,
            "harmonics_definition": "k/mean = 1 + Σ alpha_n cos(n ψ) + beta_n sin(n ψ), ψ = 2π · phase_cycles; amplitude = sqrt(alpha_n² + beta_n²)",
            "curve_points": curve.len(),
            "csv": "one table; `block` says which columns a row fills: `k` rows give phase_cycles and k (the curve as drawn: a jump is two rows at one phase), `harmonic` rows give harmonic, alpha, beta and amplitude (relative to the mean)",
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn rectangular(contact_ratio: f64, phase: f64) -> StiffnessShape {
        StiffnessShape::of(&MeshStiffnessSpec {
            kind: StiffnessKind::Rectangular,
            contact_ratio,
            phase,
            ..MeshStiffnessSpec::default()
        })
        .expect("a valid rectangular wave")
    }

    /// Steps of the curve: neighbouring points whose k differs, as (Δphase, phase, Δk).
    fn steps(curve: &[[f64; 2]]) -> Vec<(f64, f64, f64)> {
        curve
            .windows(2)
            .filter(|w| w[1][1] != w[0][1])
            .map(|w| (w[1][0] - w[0][0], w[0][0], w[1][1] - w[0][1]))
            .collect()
    }

    #[test]
    fn a_rectangular_curve_jumps_vertically_at_the_zone_edges_only() {
        // ε = 1.6, zone of 0.6 cycles centred at 0.25: edges at 0.25 ± 0.3 + k, so 0.55,
        // 0.95, 1.55 and 1.95 inside two cycles; levels 1/ε and 2/ε of the mean.
        let mean = 2.0;
        let curve = stiffness_curve(&rectangular(1.6, 0.25), mean, 2.0, 400);
        let (low, high) = (mean / 1.6, 2.0 * mean / 1.6);
        assert!(curve
            .iter()
            .all(|c| (c[1] - low).abs() < 1e-12 || (c[1] - high).abs() < 1e-12));
        let found = steps(&curve);
        let want = [(0.55, -1.0), (0.95, 1.0), (1.55, -1.0), (1.95, 1.0)];
        assert_eq!(found.len(), want.len(), "{found:?}");
        for ((dx, at, dk), (edge, sign)) in found.iter().zip(want) {
            assert_eq!(*dx, 0.0, "a slope at {at}");
            assert!((at - edge).abs() < 1e-12, "{at} vs {edge}");
            assert!((dk - sign * (high - low)).abs() < 1e-12);
        }
        // At least a point a pixel column: no gap wider than 2 cycles / 400.
        assert!(curve
            .windows(2)
            .all(|w| w[1][0] - w[0][0] <= 2.0 / 400.0 + 1e-12));
        assert_eq!((curve[0][0], curve[curve.len() - 1][0]), (0.0, 2.0));
    }

    #[test]
    fn the_drawn_rectangular_wave_has_the_mean_of_its_closed_form() {
        // A zone of w = ε − 1 cycles at 2/ε, the rest at 1/ε: mean (2w + 1 − w)/ε = 1. The
        // polyline's trapezoid integral is exact only if every jump is vertical.
        for (contact_ratio, phase) in [(1.786, 0.0), (1.3, 0.6), (2.2, 0.1)] {
            let curve = stiffness_curve(&rectangular(contact_ratio, phase), 3.0, 2.0, 333);
            let area: f64 = curve
                .windows(2)
                .map(|w| 0.5 * (w[0][1] + w[1][1]) * (w[1][0] - w[0][0]))
                .sum();
            assert!(
                (area / 2.0 - 3.0).abs() < 1e-9,
                "ε = {contact_ratio}: mean {}",
                area / 2.0
            );
        }
    }

    #[test]
    fn the_default_set_draws_the_rectangular_wave_of_its_geometry() {
        let p = Params::default_set();
        assert!(
            p.stiffness_shape().is_constant(),
            "the default set is constant"
        );
        let d = FigureData::new(&p, FigureSettings::default());
        let fig = stiffness(&d).expect("the stiffness figure");
        let facts = &fig.facts;
        assert_eq!(facts["drawn"], "geometry");
        // Transverse contact ratio of a standard external pair (ISO 21771): the path of
        // contact √(ra1² − rb1²) + √(ra2² − rb2²) − a sin α over the base pitch π m cos α.
        let g = &p.gear;
        let (m, alpha) = (g.module, g.pressure_angle);
        let (r1, r2) = (m * f64::from(g.z1) / 2.0, m * f64::from(g.z2) / 2.0);
        let tip = |r: f64| r + g.addendum_coef * m;
        let path = (tip(r1).powi(2) - (r1 * alpha.cos()).powi(2)).sqrt()
            + (tip(r2).powi(2) - (r2 * alpha.cos()).powi(2)).sqrt()
            - (r1 + r2) * alpha.sin();
        let eps = path / (PI * m * alpha.cos());
        let drawn_eps = facts["contact_ratio"].as_f64().expect("a contact ratio");
        assert!((drawn_eps - eps).abs() < 1e-9, "{drawn_eps} vs {eps}");
        assert!(
            fig.scene.title.contains(&format!("ε = {eps:.2}")),
            "{}",
            fig.scene.title
        );
        // Harmonics of a pulse of height 1/ε and width ε − 1 at 0: 2/(πnε) |sin(πn(ε − 1))|.
        let harmonics = facts["harmonics"].as_array().expect("harmonics");
        assert_eq!(harmonics.len(), STIFFNESS_HARMONICS);
        for h in harmonics {
            let n = h["n"].as_f64().expect("n");
            let want = 2.0 / (PI * n * eps) * (PI * n * (eps - 1.0)).sin().abs();
            let got = h["amplitude"].as_f64().expect("amplitude");
            assert!((got - want).abs() < 1e-12, "n = {n}: {got} vs {want}");
        }
        let (min, max) = (facts["min"].as_f64(), facts["max"].as_f64());
        let (min, max) = (min.expect("min"), max.expect("max"));
        assert!((max / min - 2.0).abs() < 1e-12, "{max} / {min}");
        assert!((min * eps / p.mesh.km - 1.0).abs() < 1e-9, "k_min = {min}");
        // The CSV: a header and rows of its width.
        let width = fig.csv.lines().next().map_or(0, |h| h.split(',').count());
        assert!(fig.csv.lines().all(|l| l.split(',').count() == width));
    }
}
