//! What a newcomer meets in the first hour (issue "a newcomer's first hour"): one motion
//! verdict a run, `reproduce` that does not write over the committed report, a trajectory of a
//! size nobody regrets, the same default speed everywhere, and an unknown key called unknown.

mod common;
use common::{gearscope, gearscope_line, s, temp_dir};

fn json(path: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("the summary is JSON")
}

/// With the exponents measured, the summary's top-level `motion` is theirs, its basis is
/// named, and stderr states one verdict (not "aperiodic" and then "chaotic").
#[test]
fn a_run_has_one_motion_verdict() {
    let d = temp_dir("one-verdict");
    let summary = d.join("s.json");
    let (code, _, err) = gearscope_line(
        "simulate --omega 1500 --t-end 0.2 --lyapunov --summary",
        &[s(&summary)],
    );
    assert_eq!(code, 0, "{err}");
    let j = json(&summary);
    assert_eq!(j["motion"], j["lyapunov"]["motion"], "{j}");
    assert!(
        j["motion_basis"]
            .as_str()
            .is_some_and(|b| b.contains("Lyapunov")),
        "{j}"
    );
    assert!(j["section_motion"].is_string(), "{j}");
    let verdicts = err.lines().filter(|l| l.contains("motion ")).count();
    assert_eq!(verdicts, 1, "one motion verdict on stderr:\n{err}");
    let last = err.lines().last().unwrap_or_default();
    assert!(last.starts_with("motion "), "{err}");

    // Without the exponents the verdict is the section's, in the same words a sweep uses.
    let plain = d.join("p.json");
    let (code, _, err) =
        gearscope_line("simulate --omega 1500 --t-end 0.2 --summary", &[s(&plain)]);
    assert_eq!(code, 0, "{err}");
    let j = json(&plain);
    let m = j["motion"].as_str().unwrap_or_default();
    assert!(m.starts_with("period-") || m == "undetermined", "{j}");
    assert!(
        j["motion_basis"]
            .as_str()
            .is_some_and(|b| b.contains("section alone")),
        "{j}"
    );
}

/// `reproduce` without `--out` prints the report and leaves docs/REPRODUCTION.md alone (it
/// used to refuse at once, its default output being the committed file).
#[test]
fn reproduce_writes_to_standard_output_by_default() {
    let (code, out, err) = gearscope(&["reproduce", "--quality", "draft"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with('#') && out.contains("Fig. 2"), "{out}");
    assert!(err.contains("standard output"), "{err}");
}

/// A fixed-step trajectory holds 32 rows a mesh period unless asked for more, and says so.
#[test]
fn the_default_trajectory_is_decimated_and_says_so() {
    let d = temp_dir("density");
    let every_step = d.join("all.csv");
    let rows_of = |p: &std::path::Path| {
        std::fs::read_to_string(p)
            .expect("trajectory")
            .lines()
            .count()
            - 1
    };
    let (code, _, err) = gearscope_line(
        "simulate --omega 2000 --t-end 0.01 --every 1 --out",
        &[s(&every_step)],
    );
    assert_eq!(code, 0, "{err}");
    let steps = rows_of(&every_step) - 1;
    // ω = 2000 rad/s, z1 = 50: Tm = 6.283e-5 s, 251 steps of 2.5e-7 s; every 7th step.
    let traj = d.join("t.csv");
    let (code, _, err) = gearscope_line("simulate --omega 2000 --t-end 0.01 --out", &[s(&traj)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("every 7th step") && err.contains("--every 1"),
        "{err}"
    );
    assert_eq!(rows_of(&traj), steps / 7 + 1, "{steps} steps");
}

/// `modes` starts at the speed every other command starts at.
#[test]
fn modes_uses_the_common_default_speed() {
    let (code, out, err) = gearscope(&["modes", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(j["omega1"].as_f64(), Some(2000.0), "{j}");
}

/// A key no parameter has is called unknown, not out of range.
#[test]
fn an_unknown_sweep_key_is_called_unknown() {
    let d = temp_dir("unknown-key");
    let (code, _, err) = gearscope_line(
        "sweep --param mesh.nosuch --from 1 --to 2 --points 3 --out",
        &[s(&d.join("sw"))],
    );
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("not a parameter key") && err.contains("mesh.nosuch"),
        "{err}"
    );
    assert!(!err.contains("out of range"), "{err}");
}
