//! Issue #20.10: λ1 from a measurement too short to resolve it was reported with false
//! precision: `simulate --omega 1000 --t-end 0.05 --lyapunov --lyapunov-time 1e-9` gave
//! λ1 = 2.34e4 ± 83 1/s against −79 ± 14 from the whole window, and a sweep −2774 ± 0.38. A
//! measurement under 100 steps is refused; one shorter than a common period Tc says
//! `undetermined`, with an uncertainty (at least 2/T) that covers the whole window's value.
mod common;
use common::{gearscope_line, line_exits, s, temp_dir};
use std::path::Path;

/// λ1, its uncertainty and the motion of a summary's `lyapunov` object.
fn lambda1(summary: &Path) -> (f64, f64, String) {
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(summary).expect("summary")).expect("json");
    let l = &j["lyapunov"];
    (
        l["exponents_per_s"][0].as_f64().expect("λ1"),
        l["uncertainty_per_s"][0].as_f64().expect("its uncertainty"),
        l["motion"].as_str().unwrap_or("").to_string(),
    )
}

#[test]
fn a_measurement_of_a_few_steps_is_refused() {
    let d = temp_dir("lyapunov-refused");
    let sweep = d.join("sweep");
    let sweep_out = [s(&sweep)];
    for (line, rest) in [
        (
            "simulate --omega 1000 --t-end 0.05 --lyapunov --lyapunov-time 1e-9",
            &[][..],
        ),
        (
            "sweep --from 500 --to 500 --points 1 --lyapunov-time 1e-9 --out",
            &sweep_out[..],
        ),
    ] {
        let (code, _, err) = gearscope_line(line, rest);
        assert_eq!(code, 1, "{line}: {err}");
        assert!(
            err.contains("--lyapunov-time") && err.contains("100 steps"),
            "{line}: names the option and the minimum: {err}"
        );
    }
    assert!(!sweep.exists(), "a refused sweep wrote its directory");
}

#[test]
fn a_measurement_shorter_than_tc_is_undetermined_and_covers_the_whole_window() {
    let d = temp_dir("lyapunov-short");
    // The whole steady window: one Tc (18.8 ms) at 1000 rad/s.
    let whole = d.join("whole.json");
    line_exits(
        0,
        "simulate --omega 1000 --t-end 0.05 --lyapunov --summary",
        &[s(&whole)],
    );
    let (l_whole, u_whole, _) = lambda1(&whole);
    for t in [3e-3, 6e-3, 1e-2] {
        let short = d.join(format!("short-{t}.json"));
        let t_text = t.to_string();
        line_exits(
            0,
            "simulate --omega 1000 --t-end 0.05 --lyapunov --lyapunov-time",
            &[t_text.as_str(), "--summary", s(&short)],
        );
        let (l, u, motion) = lambda1(&short);
        eprintln!("T = {t} s: λ1 = {l} ± {u}; whole window {l_whole} ± {u_whole}");
        assert_eq!(motion, "undetermined", "T = {t} s decides nothing");
        assert!(u >= 2.0 / t * (1.0 - 1e-9), "T = {t} s: ± {u} under 2/T");
        assert!(
            (l - l_whole).abs() <= u + u_whole,
            "T = {t} s: {l} ± {u} does not cover {l_whole} ± {u_whole}"
        );
    }
}

#[test]
fn a_sweep_point_measured_shorter_than_tc_is_undetermined() {
    let d = temp_dir("lyapunov-short-sweep");
    let out = d.join("sweep");
    line_exits(
        0,
        "sweep --from 500 --to 500 --points 1 --lyapunov-time 3e-3 --out",
        &[s(&out)],
    );
    let points = std::fs::read_to_string(out.join("points.csv")).expect("points.csv");
    let mut lines = points.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let row: Vec<&str> = lines.next().expect("the point").split(',').collect();
    let col = |name: &str| {
        let i = header.iter().position(|h| *h == name).expect(name);
        row[i]
    };
    assert_eq!(col("motion"), "undetermined", "{points}");
    let u: f64 = col("lle_uncertainty").parse().expect("an uncertainty");
    // 2/T of the time measured, which the step grid makes a few steps longer than asked.
    assert!(u >= 2.0 / 3e-3 * (1.0 - 1e-4), "± {u} under 2/T: {points}");
}
