//! `figure ks-frc`: Kahraman and Singh's single-DOF gear pair swept up and down (see the
//! parent module's doc): the two continued sweeps, the largest step of each (its jump), the
//! impact classes as shaded cells under the curves, the table and the sidecar.

use super::*;
use gearscope_core::model::ModelKind;
use gearscope_core::params::{ReducedModel, SdofForcing, SdofSpec};
use gearscope_core::sweep::{run_sweep, SweepSpec};
use gearscope_render::scene::CellGrid;

/// The range of Ω = ω_m/ω_n of the Kahraman–Singh sweeps: the primary resonance and its jumps.
const KS_OMEGA_RANGE: (f64, f64) = (0.4, 1.6);
/// Points of each direction and forcing periods a point at draft quality …
const KS_DRAFT: (usize, f64) = (81, 60.0);
/// … and at paper quality.
const KS_PAPER: (usize, f64) = (301, 100.0);

/// The parameters of the Kahraman–Singh figure: the set's own where it is a single-DOF one,
/// else the `ks1990` preset; its `[sdof]` and which of the two it is.
fn ks_params(set: &Params) -> Result<(Params, SdofSpec, &'static str), FigureError> {
    let (p, origin) = match set.reduced {
        Some(ReducedModel::Sdof(_)) => (set.clone(), "the parameter set's [sdof]"),
        _ => (
            Params::preset("ks1990")?,
            "preset ks1990 (the parameter set is not a single-DOF one)",
        ),
    };
    let sdof = match p.reduced {
        Some(ReducedModel::Sdof(s)) => s,
        _ => {
            return Err(FigureError::Invalid(
                "the ks1990 preset is not a single-DOF parameter set".into(),
            ))
        }
    };
    Ok((p, sdof, origin))
}

/// One direction of the Kahraman–Singh sweep at `quality`: Ω over [`KS_OMEGA_RANGE`], each
/// point from the one before's final state (`down`: from the top), Newmark at the
/// oscillators' step for the top Ω, no exponents.
fn ks_sweep_spec(quality: Quality, down: bool) -> SweepSpec {
    let (points, periods) = match quality {
        Quality::Draft => KS_DRAFT,
        Quality::Paper => KS_PAPER,
    };
    let (from, to) = KS_OMEGA_RANGE;
    let mut spec = SweepSpec::new(OMEGA.key, from, to, points);
    spec.model = ModelKind::Sdof;
    spec.continue_state = true;
    spec.down = down;
    spec.integrator.dt = ModelKind::Sdof.default_dt(to);
    spec.dt_per_point = true;
    spec.t_min = ModelKind::Sdof.default_t_min();
    spec.periods = periods;
    spec.lyapunov = None;
    // x₁ comes from the δ spectrum every point keeps; no waterfall is drawn.
    spec.waterfall_signals = Vec::new();
    spec
}

/// The up and the down sweep of `p` (run at once: each is a chain), each in its run order;
/// an error naming the first diverged point of either.
fn ks_sweeps(p: &Params, quality: Quality) -> Result<[Vec<SweepPoint>; 2], FigureError> {
    let (up, down) = rayon::join(
        || run_sweep(p, &ks_sweep_spec(quality, false), None, &|| {}),
        || run_sweep(p, &ks_sweep_spec(quality, true), None, &|| {}),
    );
    let sweeps = [up?, down?];
    for (points, name) in sweeps.iter().zip(["up", "down"]) {
        let diverged: Vec<&SweepPoint> = points.iter().filter(|q| q.diverged.is_some()).collect();
        if let Some(first) = diverged.first() {
            return Err(FigureError::Diverged {
                what: format!(
                    "the Kahraman–Singh sweep {name}: the point at Ω = {} ({} of {} points diverged)",
                    first.value,
                    diverged.len(),
                    points.len()
                ),
                why: first.diverged.clone().unwrap_or_default(),
            });
        }
    }
    Ok(sweeps)
}

/// The largest step of x₁ between neighbouring points of a sweep, in sweep order.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
struct Jump {
    omega_before: f64,
    omega_after: f64,
    x_a1_before: f64,
    x_a1_after: f64,
}

/// The largest step between neighbours of (Ω, x₁) points in sweep order (finite ones only).
fn largest_step(points: &[(f64, f64)]) -> Option<Jump> {
    let step = |w: &[(f64, f64)]| (w[1].1 - w[0].1).abs();
    points
        .windows(2)
        .filter(|w| w[0].1.is_finite() && w[1].1.is_finite())
        .max_by(|a, b| step(a).total_cmp(&step(b)))
        .map(|w| Jump {
            omega_before: w[0].0,
            omega_after: w[1].0,
            x_a1_before: w[0].1,
            x_a1_after: w[1].1,
        })
}

/// Cell edges of ascending values: the midpoints between them, the ends half a step out.
fn cell_edges(values: &[f64]) -> Vec<f64> {
    match values {
        [] => Vec::new(),
        [v] => vec![v - 0.5, v + 0.5],
        _ => {
            let n = values.len();
            let mut edges = Vec::with_capacity(n + 1);
            edges.push(values[0] - 0.5 * (values[1] - values[0]));
            edges.extend(values.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            edges.push(values[n - 1] + 0.5 * (values[n - 1] - values[n - 2]));
            edges
        }
    }
}

/// The shading of the impact classes under the curves: a cell per Ω (out to the midpoints
/// with its neighbours) over the whole `y_range`; where the directions disagree anywhere, two
/// rows, the up sweep's class in the lower and the down sweep's in the upper. `up` and `down`
/// are the classes at the ascending `omegas`.
fn regime_cells(omegas: &[f64], up: &[Impact], down: &[Impact], y_range: [f64; 2]) -> CellGrid {
    let x_edges = cell_edges(omegas);
    if up == down {
        return CellGrid {
            x_edges,
            y_edges: vec![y_range[0], y_range[1]],
            colors: up.iter().map(|&i| impact_shade(i)).collect(),
        };
    }
    CellGrid {
        x_edges,
        y_edges: vec![y_range[0], 0.5 * (y_range[0] + y_range[1]), y_range[1]],
        // Row-major from the bottom row: the up sweep's, then the down sweep's.
        colors: up.iter().chain(down).map(|&i| impact_shade(i)).collect(),
    }
}

/// The points of a sweep by ascending Ω.
fn ascending(points: &[SweepPoint]) -> Vec<&SweepPoint> {
    let mut sorted: Vec<&SweepPoint> = points.iter().collect();
    sorted.sort_by(|a, b| a.value.total_cmp(&b.value));
    sorted
}

/// A parameter's value for a title, with the minus sign U+2212.
fn number(v: f64) -> String {
    let text = if v == 0.0 || v.abs() >= 1e-3 {
        format!("{v}")
    } else {
        format!("{v:e}")
    };
    text.replace('-', "−")
}

/// `figure ks-frc`: Kahraman and Singh's oscillator swept up and down (see the parent
/// module's doc).
pub(in crate::figures) fn ks_frc(d: &FigureData<'_>) -> Result<Figure, FigureError> {
    let (p, sdof, origin) = ks_params(d.params)?;
    let quality = d.settings.quality;
    let [up, down] = ks_sweeps(&p, quality)?;
    let spec = ks_sweep_spec(quality, false);
    let (up_sorted, down_sorted) = (ascending(&up), ascending(&down));
    if up_sorted.len() != down_sorted.len() {
        return Err(FigureError::Invalid(format!(
            "the Kahraman–Singh sweeps have {} points up and {} down",
            up_sorted.len(),
            down_sorted.len()
        )));
    }
    let omegas: Vec<f64> = up_sorted.iter().map(|q| q.value).collect();
    let up_classes: Vec<Impact> = up_sorted.iter().map(|q| q.impact).collect();
    let down_classes: Vec<Impact> = down_sorted.iter().map(|q| q.impact).collect();
    let split = up_classes != down_classes;

    let top = up
        .iter()
        .chain(&down)
        .map(|q| q.delta_amplitude_fm)
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    let y_range = [0.0, if top > 0.0 { 1.08 * top } else { 1.0 }];
    // Each direction in its sweep order, so that a jump is a near-vertical segment.
    let trace = |points: &[SweepPoint]| -> Vec<[f32; 2]> {
        points
            .iter()
            .filter(|q| q.delta_amplitude_fm.is_finite())
            .map(|q| [q.value as f32, q.delta_amplitude_fm as f32])
            .collect()
    };
    let (up_trace, down_trace) = (trace(&up), trace(&down));
    let lines = vec![
        Line {
            points: down_trace.clone(),
            color: SWEEP_DOWN,
            width_px: 1.0,
        },
        Line {
            points: up_trace.clone(),
            color: SWEEP_UP,
            width_px: 1.0,
        },
    ];
    let clouds = vec![
        Cloud {
            points: down_trace,
            color: SWEEP_DOWN,
            diameter_px: 4.0,
            shape: MarkerShape::TriangleDown,
        },
        Cloud {
            points: up_trace,
            color: SWEEP_UP,
            diameter_px: 4.0,
            shape: MarkerShape::TriangleUp,
        },
    ];
    let plot = Plot2d {
        x_range: [KS_OMEGA_RANGE.0, KS_OMEGA_RANGE.1],
        y_range,
        cells: Some(regime_cells(&omegas, &up_classes, &down_classes, y_range)),
        lines,
        clouds,
        // No title: the figure's names the response.
        ..Plot2d::new("", "Ω = ω_m/ω_n", "x₁ (first harmonic of x)")
    };
    let (up_label, down_label) = if split {
        (
            "▲ swept up (shading: lower half)",
            "▼ swept down (shading: upper half)",
        )
    } else {
        ("▲ swept up", "▼ swept down")
    };
    let mut legend: Vec<(String, Rgba)> = [Impact::None, Impact::Single, Impact::Double]
        .map(|i| {
            (
                format!("{} {}", MarkerShape::Square.glyph(), i.short_name()),
                impact_shade(i),
            )
        })
        .to_vec();
    legend.push((up_label.into(), SWEEP_UP));
    legend.push((down_label.into(), SWEEP_DOWN));

    let mut csv = String::from("direction,omega,x_a1,x_min,x_max,impact\n");
    for (name, points) in [("up", &up), ("down", &down)] {
        for q in points.iter() {
            csv.push_str(&format!(
                "{name},{:e},{:e},{:e},{:e},{}\n",
                q.value,
                q.delta_amplitude_fm,
                q.stats.delta_min,
                q.stats.delta_max,
                q.impact.as_str()
            ));
        }
    }
    let steps = |points: &[SweepPoint]| -> Vec<(f64, f64)> {
        points
            .iter()
            .map(|q| (q.value, q.delta_amplitude_fm))
            .collect()
    };
    let dt_used = up
        .iter()
        .chain(&down)
        .map(|q| q.dt)
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], v| {
            [lo.min(v), hi.max(v)]
        });
    let forcing = match sdof.forcing {
        SdofForcing::Te => "",
        SdofForcing::Force => " (force F_a cos Ωτ)",
    };
    let varying = if p.stiffness_shape().is_constant() {
        ""
    } else {
        ", time-varying k"
    };
    let title = format!(
        "Kahraman–Singh oscillator, ζ = {}, F_m = {}, F_a = {}{forcing}{varying}: first-harmonic response swept up and down",
        number(sdof.zeta),
        number(sdof.f_mean),
        number(sdof.f_alt)
    );
    let note = format!(
        "{} · 128 steps a period of max(Ω, 1) · {} forcing periods a point, first {:.0} % discarded · each point from the previous one's final state · x₁: amplitude at Ω of x (dynamic transmission error over the half backlash) · {}",
        spec.integrator.method,
        spec.periods,
        100.0 * spec.transient_fraction,
        IMPACT_DEFINITION_NOTE
    );
    Ok(Figure {
        kind: FigureKind::KsFrc,
        scene: Scene {
            legend,
            title,
            note,
            panels: vec![Panel {
                area: [0.0, 0.0, 1.0, 1.0],
                kind: PanelKind::Plot(plot),
            }],
        },
        csv,
        facts: serde_json::json!({
            "parameters": {
                "source": origin,
                "sdof": sdof,
                "mesh_stiffness": p.mesh_stiffness,
                "transmission_error": p.transmission_error,
            },
            "omega": "Ω = ω_m/ω_n, the non-dimensional mesh (forcing) frequency",
            "omega_range": [KS_OMEGA_RANGE.0, KS_OMEGA_RANGE.1],
            "points": spec.points,
            "periods": spec.periods,
            "transient_fraction": spec.transient_fraction,
            "method": spec.integrator.method,
            "dt": spec.integrator.dt,
            "dt_used": dt_used,
            "continue_state": spec.continue_state,
            "x_a1": "first-harmonic amplitude of x at Ω over each point's steady window (x_min, x_max: its extremes; x in units of the half backlash)",
            "jump_up": largest_step(&steps(&up)),
            "jump_down": largest_step(&steps(&down)),
            "jump": "the largest step of x_a1 between neighbouring points, in sweep order",
            "shading": if split {
                "two rows: the lower half the up sweep's impact class, the upper half the down sweep's"
            } else {
                "one row: both directions' impact class (they agree at every Ω)"
            },
            "impact_definition": IMPACT_DEFINITION_NOTE,
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regime_cells_split_where_the_directions_disagree() {
        let omegas = [1.0, 2.0, 3.0];
        let up = [Impact::None, Impact::Single, Impact::Single];
        let one = regime_cells(&omegas, &up, &up, [0.0, 4.0]);
        assert_eq!(one.x_edges, vec![0.5, 1.5, 2.5, 3.5]);
        assert_eq!(one.y_edges, vec![0.0, 4.0]);
        assert_eq!(one.colors, up.map(impact_shade).to_vec());
        let down = [Impact::None, Impact::None, Impact::Double];
        let two = regime_cells(&omegas, &up, &down, [0.0, 4.0]);
        assert_eq!(two.y_edges, vec![0.0, 2.0, 4.0]);
        let want: Vec<Rgba> = up.iter().chain(&down).map(|&i| impact_shade(i)).collect();
        assert_eq!(two.colors, want);
    }

    #[test]
    fn largest_step_is_the_jump_in_sweep_order() {
        let points = [
            (0.5, 0.1),
            (0.6, 0.12),
            (0.7, 0.4),
            (0.8, 0.38),
            (0.9, f64::NAN),
        ];
        let jump = largest_step(&points).expect("a jump");
        assert_eq!((jump.omega_before, jump.omega_after), (0.6, 0.7));
        assert_eq!(largest_step(&points[..1]), None);
    }

    /// The linear (no-impact) response of x'' + 2ζx' + x = F_m + F_a Ω² cos Ωτ: amplitude
    /// F_a Ω² / √((1 − Ω²)² + (2ζΩ)²).
    fn linear_amplitude(zeta: f64, f_alt: f64, omega: f64) -> f64 {
        f_alt * omega * omega
            / ((1.0 - omega * omega).powi(2) + (2.0 * zeta * omega).powi(2)).sqrt()
    }

    #[test]
    fn ks_sweeps_follow_the_linear_branch_and_jump_with_hysteresis() {
        let (p, sdof, _) = ks_params(&Params::default_set()).expect("the ks1990 preset");
        assert_eq!(sdof.forcing, SdofForcing::Te);
        let [up, down] = ks_sweeps(&p, Quality::Draft).expect("the sweeps");
        assert_eq!((up.len(), down.len()), (KS_DRAFT.0, KS_DRAFT.0));
        assert!(up.windows(2).all(|w| w[0].value < w[1].value));
        assert!(down.windows(2).all(|w| w[0].value > w[1].value));
        // Contact is lost where the linear amplitude reaches the mean deflection F_m (the
        // teeth part when x falls below 1 = the half backlash): bisection on the closed form.
        let (mut lo, mut hi) = (0.4, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if linear_amplitude(sdof.zeta, sdof.f_alt, mid) < sdof.f_mean {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let contact_loss = lo;
        let mut linear_points = 0;
        for q in up.iter().filter(|q| q.value < contact_loss) {
            let want = linear_amplitude(sdof.zeta, sdof.f_alt, q.value);
            assert_eq!(q.impact, Impact::None, "Ω = {}", q.value);
            assert!(
                (q.delta_amplitude_fm - want).abs() < 5e-3 * want,
                "Ω = {}: x₁ {} vs {want}",
                q.value,
                q.delta_amplitude_fm
            );
            linear_points += 1;
        }
        assert!(linear_points > 10);
        let xy = |points: &[SweepPoint]| -> Vec<(f64, f64)> {
            points
                .iter()
                .map(|q| (q.value, q.delta_amplitude_fm))
                .collect()
        };
        let (jump_up, jump_down) = (
            largest_step(&xy(&up)).expect("a jump up"),
            largest_step(&xy(&down)).expect("a jump down"),
        );
        // Up: off the linear branch only past contact loss, onto a larger response; down:
        // the larger response held below where the up sweep left the linear branch.
        assert!(jump_up.omega_after > contact_loss, "{jump_up:?}");
        assert!(jump_up.x_a1_after > jump_up.x_a1_before, "{jump_up:?}");
        assert!(
            jump_down.x_a1_after < jump_down.x_a1_before,
            "{jump_down:?}"
        );
        assert!(
            jump_down.omega_after < jump_up.omega_before,
            "{jump_down:?} {jump_up:?}"
        );
    }
}
