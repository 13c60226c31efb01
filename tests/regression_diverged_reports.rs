//! Issue #20.6: runs that diverged were reported as results by `reproduce` and `figure`:
//! "−inf µm", "NaN dB" and statements counted as agreeing (exit 0); `"impact":"none"` beside an
//! empty CSV (exit 0); a waterfall of diverged points exiting 1, the gears "with no samples".
//! A diverged run yields no statistic and no verdict, the message names the run and when it
//! diverged, and the command exits 3.
mod common;
use common::{gearscope, gearscope_line, line_exits, private_runtime_dir, s, temp_dir};

/// Explicit RK4 beyond its stability limit (a step within the mesh period at 6000 rad/s):
/// every run diverges within its first steps.
const UNSTABLE: &str = "--method rk4 --dt 2e-5";

#[test]
fn reproduce_gives_no_number_and_no_verdict_from_a_diverged_run() {
    let d = temp_dir("diverged-reproduce");
    let out = d.join("report.md");
    // An inertia that makes every run blow up at once.
    let err = line_exits(
        3,
        "reproduce --quality draft --set gear.J1=1e-300 --out",
        &[s(&out)],
    );
    assert!(err.contains("diverged at t ="), "which run and when: {err}");
    let text = std::fs::read_to_string(&out).expect("the report, its statements not compared");
    for number in ["inf µm", "NaN", "-inf", "NaN dB"] {
        assert!(!text.contains(number), "`{number}` in the report:\n{text}");
    }
    let rows: Vec<&str> = text.lines().filter(|l| l.starts_with("| ")).collect();
    for verdict in ["| agree |", "| partly |", "| **differ** |"] {
        assert!(
            !rows.iter().any(|r| r.contains(verdict)),
            "a verdict from diverged runs: {verdict}\n{text}"
        );
    }
    assert!(text.contains("not compared"), "{text}");
    assert!(
        text.contains("statements: 0 agree,"),
        "none counted as agreeing: {text}"
    );
}

#[test]
fn a_figure_from_diverged_runs_is_not_drawn() {
    private_runtime_dir();
    let d = temp_dir("diverged-figures");
    for name in [
        "impact-omega",
        "waterfall-b",
        "bifurcation-omega",
        "gears",
        "phase",
        "validation",
        "map-omega-b",
    ] {
        let out = d.join(format!("{name}.png"));
        let line =
            format!("figure {name} --quality draft --width 320 --height 200 {UNSTABLE} --out");
        let (code, _, err) = gearscope_line(&line, &[s(&out)]);
        assert_eq!(code, 3, "{name}: {err}");
        assert!(
            err.contains("diverged") && err.contains(name),
            "{name}: names the run: {err}"
        );
        if name != "map-omega-b" {
            assert!(err.contains("diverged at t ="), "{name}: says when: {err}");
        }
        for ext in ["png", "csv", "json"] {
            let f = d.join(format!("{name}.{ext}"));
            assert!(!f.exists(), "{name}: {} written", f.display());
        }
    }
}

#[test]
fn figure_all_of_diverged_runs_writes_no_set() {
    private_runtime_dir();
    let d = temp_dir("diverged-figure-all");
    let out = d.join("figs");
    let mut args: Vec<&str> = "figure all --quality draft --width 320 --height 200"
        .split_whitespace()
        .collect();
    args.extend(UNSTABLE.split_whitespace());
    args.extend(["--format", "svg", "--out", s(&out)]);
    let (code, _, err) = gearscope(&args);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("not drawn"), "{err}");
    // stiffness and ks-frc take neither --method nor --dt: they are drawn, and the set holds
    // them alone.
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("figures.json")).expect("figures.json"),
    )
    .expect("json");
    assert_eq!(
        manifest["figures"],
        serde_json::json!(["stiffness", "ks-frc"]),
        "{manifest}"
    );
    assert_eq!(
        manifest["diverged"].as_array().map(Vec::len),
        Some(14),
        "{manifest}"
    );
    assert!(!out.join("validation.svg").exists());
}
