//! `gearscope orbit` and `gearscope continue` from the command line (issue #24): the names
//! scripts read (orbit.json's `state0`, `period_s`, `residual`, `multipliers`, `stable`,
//! `events`; branch.csv's and special_points.csv's columns), the numbers against closed forms,
//! and what bad input gets (exit 1, a message naming the value, nothing written).
mod common;

use common::{gearscope, s, temp_dir};
use std::path::Path;

fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("valid JSON")
}

#[test]
fn orbit_json_has_the_names_scripts_read_and_the_duffing_decay_rate() {
    let dir = temp_dir("orbit-json");
    let out = dir.join("orbit.json");
    let (code, _, err) = gearscope(&[
        "orbit",
        "--preset",
        "duffing",
        "--omega",
        "0.8",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let j = read_json(&out);
    for key in [
        "state0",
        "period_s",
        "residual",
        "multipliers",
        "stable",
        "events",
    ] {
        assert!(j.get(key).is_some(), "orbit.json has `{key}`: {j}");
    }
    // Ω = 0.8 is below both folds (1.15, 1.21): one stable orbit.
    assert_eq!(j["stable"], true);
    let period = j["period_s"].as_f64().expect("period_s");
    assert!((period - 2.0 * std::f64::consts::PI / 0.8).abs() < 1e-12 * period);
    // x'' + 2ζx' + … : the multipliers' product is e^{−2ζT} (Liouville, exact for the flow),
    // and Newmark keeps it to O(dt²).
    let mu = j["multipliers"].as_array().expect("multipliers");
    let product: f64 = mu
        .iter()
        .map(|m| {
            let (re, im) = (
                m[0].as_f64().unwrap_or(f64::NAN),
                m[1].as_f64().unwrap_or(f64::NAN),
            );
            re.hypot(im)
        })
        .product();
    let expected = (-2.0 * 0.05 * period).exp();
    assert!(
        (product.ln() - expected.ln()).abs() < 2e-3 * expected.ln().abs(),
        "Π|μ| = {product}, e^(−2ζT) = {expected}"
    );
    assert!(
        j["state0"]["theta1"].is_number(),
        "state0 names the coordinates"
    );
    assert!(j["residual"].as_f64().expect("residual") < 1e-6);
}

#[test]
fn continue_writes_branch_and_special_points_with_two_folds() {
    let dir = temp_dir("continue-duffing");
    let out = dir.join("frc");
    let (code, stdout, err) = gearscope(&[
        "continue",
        "--preset",
        "duffing",
        "--param",
        "omega",
        "--from",
        "0.5",
        "--to",
        "3",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("LP1") && stdout.contains("LP2"), "{stdout}");
    let branch = std::fs::read_to_string(out.join("branch.csv")).expect("branch.csv");
    let header = branch.lines().next().expect("a header");
    assert!(
        header.starts_with("s,omega,stable,n_unstable,mu_max,x_a1,x_max,x_min,x_rms,contact"),
        "{header}"
    );
    let special = std::fs::read_to_string(out.join("special_points.csv")).expect("csv");
    let mut lines = special.lines();
    assert_eq!(
        lines.next(),
        Some("kind,label,omega,x_a1,test_function,multipliers")
    );
    let folds: Vec<&str> = lines.filter(|l| l.starts_with("fold,")).collect();
    assert_eq!(folds.len(), 2, "{special}");
    // The first-order harmonic balance of this oscillator folds at Ω = 1.2116 and 1.1518
    // (tests of the core derive it); the exact orbits within 1 %.
    for (line, hbm) in folds.iter().zip([1.2116, 1.1518]) {
        let omega: f64 = line
            .split(',')
            .nth(2)
            .and_then(|x| x.parse().ok())
            .expect("Ω");
        assert!((omega - hbm).abs() < 0.01 * hbm, "{line} against {hbm}");
    }
    let manifest = read_json(&out.join("branch.json"));
    assert_eq!(manifest["stop"]["reason"], "left-range");
    assert!(manifest["timings"]["wall_s"].is_number());
}

#[test]
fn orbit_bad_input_names_the_value_and_writes_nothing() {
    let dir = temp_dir("orbit-bad");
    let out = dir.join("orbit.json");
    let cases: [(&[&str], &str); 3] = [
        (&["--periods", "0"], "--periods"),
        (
            &["--set", "options.mesh_damping_in_backlash=false"],
            "saltation",
        ),
        (&["--guess", "no-such-orbit.json"], "no-such-orbit.json"),
    ];
    for (extra, named) in cases {
        let mut args = vec!["orbit", "--omega", "1000", "--out", s(&out)];
        args.extend_from_slice(extra);
        let (code, _, err) = gearscope(&args);
        assert_eq!(code, 1, "{extra:?}: {err}");
        assert!(
            err.contains(named),
            "{extra:?}: the message names `{named}`: {err}"
        );
        assert!(!out.exists(), "{extra:?}: nothing written");
    }
    let (code, _, err) = gearscope(&[
        "continue",
        "--param",
        "mesh.nope",
        "--from",
        "1",
        "--to",
        "2",
        "--out",
        s(&dir.join("b")),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("mesh.nope"), "{err}");
    assert!(!dir.join("b").exists());
}

#[test]
fn basins_write_a_row_per_cell_and_refuse_a_coordinate_the_model_lacks() {
    let dir = temp_dir("basins-cli");
    let out = dir.join("b");
    let (code, _, err) = gearscope(&[
        "basins",
        "--preset",
        "duffing",
        "--omega",
        "1.18",
        "--x",
        "x",
        "--x-from",
        "-3",
        "--x-to",
        "3",
        "--nx",
        "8",
        "--y",
        "dx",
        "--y-from",
        "-3",
        "--y-to",
        "3",
        "--ny",
        "8",
        "--no-figures",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(out.join("basins.csv")).expect("basins.csv");
    assert_eq!(csv.lines().count(), 1 + 64, "a header and a row per cell");
    let j = read_json(&out.join("basins.json"));
    let attractors = j["attractors"].as_array().expect("attractors");
    let total: f64 = attractors
        .iter()
        .map(|a| a["fraction"].as_f64().expect("fraction"))
        .sum();
    assert!(
        total <= 1.0 + 1e-12 && total > 0.0,
        "fractions add up to at most 1: {total}"
    );
    let bad = dir.join("bad");
    let (code, _, err) = gearscope(&[
        "basins",
        "--preset",
        "duffing",
        "--x",
        "theta2",
        "--x-from",
        "0",
        "--x-to",
        "1",
        "--y",
        "dx",
        "--y-from",
        "0",
        "--y-to",
        "1",
        "--out",
        s(&bad),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("theta2") && err.contains("dx"), "{err}");
    assert!(!bad.exists(), "nothing written");
}
