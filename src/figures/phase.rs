//! Phase portraits with Poincaré points at one speed.

use super::*;

pub(super) fn phase(d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let omega = d.settings.omega;
    let note = settings_note(d);
    let what = || format!("the case at ω = {omega} rad/s");
    let (p, r) = d.case_with_params(&OMEGA, omega)?;
    let r = finished(r, what)?;
    // The section is once per driving-gear revolution: the steady window starts on a whole
    // revolution and a revolution is a whole number of analysis samples (the time grid is
    // chosen so), so every section time is a recorded sample and the points are the
    // integrated states there, not interpolations.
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
    // The trajectory of the last two revolutions at every integration step (the analysis
    // keeps 16 samples a mesh period, and a portrait drawn from them zig-zags); the CSV holds
    // the whole steady window at the analysis rate, and the Poincaré points are of all of it.
    let tail = data::tail_revolutions(r, 2);
    let window = [
        tail.first().map_or(0.0, |s| s.t),
        tail.last().map_or(0.0, |s| s.t),
    ];
    let steps =
        data::integration_steps(p, r, window[0], window[1]).map_err(|e| FigureError::Diverged {
            what: format!("the last two revolutions re-integrated from {}", what()),
            why: e.to_string(),
        })?;
    let trajectory = impact::covering(&steps.samples, window);
    let mut panels = Vec::new();
    let specs: [(Signal, &str, &str); 3] = [
        (Signal::Delta, "mesh deflection δ [m]", "dδ/dt [m/s]"),
        (Signal::Y1, "lateral y₁ [m]", "dy₁/dt [m/s]"),
        (Signal::Theta1, "torsional θ₁ [rad]", "dθ₁/dt [rad/s]"),
    ];
    for (i, (sig, xl, yl)) in specs.into_iter().enumerate() {
        // The states in the phase plane of `sig`.
        let portrait = |states: &[Sample]| -> Vec<[f32; 2]> {
            states
                .iter()
                .map(|s| [sig.of(s) as f32, sig.rate_of(s) as f32])
                .collect()
        };
        let line = Line {
            points: portrait(trajectory),
            color: BLUE,
            width_px: 1.0,
        };
        let cloud = Cloud {
            points: portrait(&poincare),
            color: RED,
            diameter_px: 6.0,
            shape: scene::MarkerShape::Circle,
        };
        // The steps may reach a little past the analysis samples (between them).
        let states = || r.steady.iter().chain(trajectory);
        let x_range = padded_range(states().map(|s| sig.of(s)));
        let y_range = padded_range(states().map(|s| sig.rate_of(s)));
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
    let legend_label = format!(
        "{} Poincaré points (once per revolution)",
        scene::MarkerShape::Circle.glyph()
    );
    Ok(Figure {
        kind: FigureKind::Phase,
        scene: Scene {
            legend: vec![(legend_label, RED)],
            title,
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({
            "omega": omega,
            "impact": steady.impact,
            "motion": motion,
            "trajectory": "every integration step of the last two revolutions, re-integrated from the recorded state at their start",
            "trajectory_s": window,
            "integration_step_s": r.grid.dt,
            "reintegration_max_deviation_m": steps.max_deviation_m,
            "poincare": "the recorded states at whole driving-gear revolutions (rows with poincare = 1)",
        }),
    })
}
