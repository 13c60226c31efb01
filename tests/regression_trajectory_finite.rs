//! Regression (#20, class 7): no non-finite number in a trajectory or a summary. `simulate
//! --set mesh.e0=1e300` used to write a row ending in `-inf`, `--initial theta1=1e308` a row
//! with `Fm = inf`, and a diverged run's summary said `stats.steps: 0`. Now the rows stop at the
//! last finite state, the summary counts the steps that ran, and the run exits 3.
mod common;
use common::{gearscope_stderr, s, temp_dir};

/// Runs `simulate ARGS --out DIR/NAME.csv --summary DIR/NAME.json`: (exit code, stderr, CSV,
/// summary).
fn simulate(name: &str, args: &[&str]) -> (i32, String, String, serde_json::Value) {
    let dir = temp_dir(&format!("finite-{name}"));
    let (csv, json) = (dir.join("t.csv"), dir.join("s.json"));
    let mut argv = vec!["simulate", "--omega", "1000", "--t-end", "0.01"];
    argv.extend_from_slice(args);
    argv.extend_from_slice(&["--out", s(&csv), "--summary", s(&json)]);
    let (code, err) = gearscope_stderr(&argv);
    let csv = std::fs::read_to_string(&csv).unwrap_or_default();
    let text = std::fs::read_to_string(&json).unwrap_or_default();
    // (JSON has no inf: a number that is not finite would be written as null or in words.)
    assert!(
        !text.contains("NaN") && !text.contains("= inf") && !text.contains("= -inf"),
        "no non-finite number in the summary: {text}"
    );
    let summary = serde_json::from_str(&text).unwrap_or(serde_json::Value::Null);
    (code, err, csv, summary)
}

/// Every value of every row is a finite number; returns the rows.
fn finite_rows(csv: &str) -> usize {
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(gearscope_core::output::TRAJECTORY_HEADER),
        "{csv}"
    );
    let mut rows = 0;
    for line in lines {
        for v in line.split(',') {
            let x: f64 = v.parse().unwrap_or(f64::NAN);
            assert!(x.is_finite(), "`{v}` in the row `{line}`");
        }
        rows += 1;
    }
    rows
}

/// The diverged summary counts the steps that ran: as many as the run's time over its step.
fn assert_counts_what_ran(summary: &serde_json::Value) {
    let t = summary["diverged"]["t_s"].as_f64().expect("diverged.t_s");
    let dt = summary["dt"].as_f64().expect("dt");
    let steps = summary["stats"]["steps"].as_u64().expect("stats.steps");
    assert!(steps > 0, "{summary}");
    assert_eq!(steps, (t / dt).round() as u64, "{summary}");
}

/// [`simulate`], which must diverge (exit 3), its rows finite and its summary counting the
/// steps that ran: (rows, CSV, summary).
fn simulate_diverges(name: &str, args: &[&str]) -> (usize, String, serde_json::Value) {
    let (code, err, csv, summary) = simulate(name, args);
    assert_eq!(code, 3, "diverged: {err}");
    let rows = finite_rows(&csv);
    assert_counts_what_ran(&summary);
    (rows, csv, summary)
}

#[test]
fn a_huge_mesh_error_writes_no_infinite_force() {
    simulate_diverges("e0", &["--set", "mesh.e0=1e300"]);
}

#[test]
fn a_huge_initial_angle_writes_no_infinite_force() {
    simulate_diverges("theta1", &["--initial", "theta1=1e308"]);
}

#[test]
fn a_run_that_blows_up_later_keeps_its_finite_rows_and_counts_its_steps() {
    // RK4 with a long step: a few finite steps, then far beyond the deflection bound.
    let (rows, csv, summary) =
        simulate_diverges("rk4", &["--method", "rk4", "--dt", "3e-5", "--every", "1"]);
    assert!(rows > 1, "the rows before it blew up are kept: {csv}");
    let steps = summary["stats"]["steps"].as_u64().unwrap_or(0);
    assert_eq!(
        rows as u64, steps,
        "a row a step from t = 0, up to the step that diverged"
    );
}
