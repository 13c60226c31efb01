//! The command line with the reduced models (issue #23): `simulate` and `sweep` of Kahraman &
//! Singh's single-DOF pair (`--preset ks1990 --model sdof`), `stiffness` and `geometry`, and
//! what bad input gets (exit 1, the key named once, nothing written).
//!
//! Expected numbers come from closed forms and the independent references of the core's tests
//! (`reference.rs`: the linear solution and the one-term harmonic balance of the sdof model).
mod common;
#[path = "../crates/gearscope-core/tests/common/reference.rs"]
mod reference;

use common::{gearscope, s, temp_dir};
use gearscope_core::params::{Params, DEFAULT_PARAMS_TOML};
use std::f64::consts::PI;
use std::path::Path;

const ZETA: f64 = 0.05;
const F_MEAN: f64 = 0.1;
const F_ALT: f64 = 0.1;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("valid JSON")
}

fn number(j: &serde_json::Value, key: &str) -> f64 {
    j[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {j}"))
}

/// The harmonic-balance amplitude X of the upper (impacting) branch at Ω.
fn upper_branch_amplitude(omega: f64) -> f64 {
    let solutions =
        reference::ks_harmonic_balance_all(ZETA, F_MEAN, F_ALT * omega * omega, omega, 1.0, 2000);
    solutions.last().expect("a harmonic-balance solution").1
}

#[test]
fn simulate_sdof_writes_the_oscillator_summary() {
    let dir = temp_dir("sdof-summary");
    let summary = dir.join("summary.json");
    let line = [
        "simulate", "--preset", "ks1990", "--model", "sdof", "--omega", "0.9",
    ];
    let mut args = line.to_vec();
    args.extend(["--t-end", "600", "--summary", s(&summary)]);
    let (code, _, err) = gearscope(&args);
    assert_eq!(code, 0, "{err}");
    let j = read_json(&summary);
    assert_eq!(j["model"], "sdof", "{j}");
    let (x_min, x_max, x_mean, x_a1) = (
        number(&j, "x_min"),
        number(&j, "x_max"),
        number(&j, "x_mean"),
        number(&j, "x_a1"),
    );
    assert!(x_min < x_mean && x_mean < x_max, "{x_min} {x_mean} {x_max}");
    // Ω = 0.9 is past the contact loss (0.7089): the upper branch, single-sided impacts, its
    // first harmonic within 4 % of the one-term balance (which comes out 1–3 % low).
    let expected = upper_branch_amplitude(0.9);
    assert!(rel(x_a1, expected) < 0.04, "x_a1 {x_a1} vs {expected}");
    assert!(x_min < 1.0 && x_min > -1.0, "x_min {x_min}");
    assert_eq!(j["impact"], "single", "{j}");
    assert!(j["lyapunov"].is_null(), "{j}");

    let measured = dir.join("measured.json");
    let mut args = line.to_vec();
    args.extend(["--t-end", "600", "--lyapunov", "--summary", s(&measured)]);
    let (code, _, err) = gearscope(&args);
    assert_eq!(code, 0, "{err}");
    let l = &read_json(&measured)["lyapunov"];
    let exponents: Vec<f64> = l["exponents_per_s"]
        .as_array()
        .unwrap_or_else(|| panic!("no exponents: {l}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect();
    // One coordinate: two exponents, summing to −2ζ (per unit τ), a stable orbit.
    assert_eq!(exponents.len(), 2, "{l}");
    let sum = exponents[0] + exponents[1];
    assert!((sum + 2.0 * ZETA).abs() < 1e-3 * 2.0 * ZETA, "sum {sum}");
    assert!(exponents[0] < 0.0, "{exponents:?}");
}

#[test]
fn gear_pair_models_refuse_the_sdof_set_and_sdof_the_gear_pair() {
    let dir = temp_dir("sdof-refused");
    let summary = dir.join("summary.json");
    let sweep_out = dir.join("sweep");
    let runs: [Vec<&str>; 3] = [
        vec![
            "simulate", "--preset", "ks1990", "--omega", "0.9", "--t-end", "600",
        ],
        vec![
            "simulate", "--model", "sdof", "--omega", "0.9", "--t-end", "600",
        ],
        vec![
            "simulate", "--preset", "ks1990", "--model", "2dof", "--omega", "0.9", "--t-end", "6",
        ],
    ];
    for mut args in runs {
        args.extend(["--summary", s(&summary)]);
        let (code, out, err) = gearscope(&args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains("--model sdof"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.is_empty(), "{out}");
        assert!(!summary.exists(), "{args:?} wrote a summary");
    }
    let (code, _, err) = gearscope(&[
        "sweep",
        "--preset",
        "ks1990",
        "--param",
        "omega",
        "--from",
        "0.5",
        "--to",
        "1.0",
        "--points",
        "3",
        "--out",
        s(&sweep_out),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--model sdof"), "{err}");
    assert!(
        !sweep_out.exists(),
        "the refused sweep wrote {}",
        sweep_out.display()
    );
}

#[test]
fn sdof_sweep_writes_the_oscillator_columns() {
    let dir = temp_dir("sdof-sweep").join("sweep");
    let (code, _, err) = gearscope(&[
        "sweep",
        "--preset",
        "ks1990",
        "--model",
        "sdof",
        "--param",
        "omega",
        "--from",
        "0.5",
        "--to",
        "1.0",
        "--points",
        "21",
        "--continue-state",
        "--out",
        s(&dir),
    ]);
    assert_eq!(code, 0, "{err}");
    let points = std::fs::read_to_string(dir.join("points.csv")).expect("points.csv");
    let mut lines = points.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let joined = header.join(",");
    assert!(joined.contains("x_max,x_min,x_mean,x_rms,x_a1"), "{joined}");
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no `{name}` in {joined}"))
    };
    let (omega_at, a1_at) = (column("omega"), column("x_a1"));
    let rows: Vec<(f64, f64)> = lines
        .map(|line| {
            let fields: Vec<&str> = line.split(',').collect();
            let value = |i: usize| fields[i].parse::<f64>().expect("a number");
            (value(omega_at), value(a1_at))
        })
        .collect();
    assert_eq!(rows.len(), 21);
    // Ω = 0.5 from rest: the linear solution; Ω = 1.0 (continued): the upper branch.
    let (low, high) = (rows[0], rows[20]);
    assert!((low.0 - 0.5).abs() < 1e-12 && (high.0 - 1.0).abs() < 1e-12);
    let linear = reference::ks_linear_amplitude(ZETA, F_ALT, 0.5);
    assert!(rel(low.1, linear) < 1e-3, "Ω = 0.5: {} vs {linear}", low.1);
    let balance = upper_branch_amplitude(1.0);
    assert!(
        rel(high.1, balance) < 0.04,
        "Ω = 1: {} vs {balance}",
        high.1
    );
}

fn stiffness_json(extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["stiffness", "--json"];
    args.extend_from_slice(extra);
    let (code, out, err) = gearscope(&args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

fn numbers(j: &serde_json::Value, key: &str) -> Vec<f64> {
    j[key]
        .as_array()
        .unwrap_or_else(|| panic!("no `{key}` list in {j}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

#[test]
fn stiffness_reports_the_constant_and_the_rectangular_wave() {
    let km = Params::default_set().mesh.km;
    let j = stiffness_json(&[]);
    for key in ["mean_n_per_m", "min_n_per_m", "max_n_per_m"] {
        assert_eq!(number(&j, key), km, "{key}: {j}");
    }
    for key in ["alpha", "beta"] {
        let list = numbers(&j, key);
        assert!(
            !list.is_empty() && list.iter().all(|x| *x == 0.0),
            "{key}: {list:?}"
        );
    }
    assert!(
        j["source"].as_str().is_some_and(|s| s.contains("constant")),
        "{j}"
    );

    let j = stiffness_json(&[
        "--set",
        "mesh_stiffness.kind=rectangular",
        "--set",
        "mesh_stiffness.contact_ratio=1.6",
    ]);
    let eps: f64 = 1.6;
    assert!(rel(number(&j, "mean_n_per_m"), km) < 1e-15);
    // One pair k̄/ε, two pairs 2k̄/ε: the ratio is 2.
    let (min, max) = (number(&j, "min_n_per_m"), number(&j, "max_n_per_m"));
    assert!(rel(max / min, 2.0) < 1e-12, "{min} {max}");
    assert!(rel(min, km / eps) < 1e-12, "{min}");
    // The double-pair zone (ε − 1 cycles) centred at 0: α_n = 2 sin(πn(ε − 1))/(πnε), β_n = 0;
    // α_1 = 2 sin(0.6π)/(1.6π).
    let alpha = numbers(&j, "alpha");
    let beta = numbers(&j, "beta");
    assert!(
        (alpha[0] - 2.0 * (0.6 * PI).sin() / (1.6 * PI)).abs() < 1e-12,
        "{alpha:?}"
    );
    for (i, (a, b)) in alpha.iter().zip(&beta).enumerate() {
        let n = (i + 1) as f64;
        let expected = 2.0 * (PI * n * (eps - 1.0)).sin() / (PI * n * eps);
        assert!((a - expected).abs() < 1e-12, "α_{n}: {a} vs {expected}");
        assert!(b.abs() < 1e-12, "β_{n}: {b}");
    }
    assert!(number(&j, "max_at_cycles").abs() < 1e-12, "{j}");
    assert!((number(&j, "min_at_cycles") - 0.5).abs() < 1e-12, "{j}");
    assert!(
        j["source"]
            .as_str()
            .is_some_and(|s| s.contains("rectangular")),
        "{j}"
    );
}

#[test]
fn geometry_reports_the_standard_contact_ratio() {
    let (code, out, err) = gearscope(&["geometry", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).expect("json");
    // The default pair: z 50/75, m = 0.8 mm, α = 20°, standard rack without shift (h_a* = 1):
    // ε = (√(r_a1² − r_b1²) + √(r_a2² − r_b2²) − a sin α)/(π m cos α), a = r1 + r2.
    let (m, alpha) = (0.0008, 20f64.to_radians());
    let radius = |z: f64| m * z / 2.0;
    let (r1, r2) = (radius(50.0), radius(75.0));
    let (rb1, rb2) = (r1 * alpha.cos(), r2 * alpha.cos());
    let (ra1, ra2) = (r1 + m, r2 + m);
    let eps = ((ra1 * ra1 - rb1 * rb1).sqrt() + (ra2 * ra2 - rb2 * rb2).sqrt()
        - (r1 + r2) * alpha.sin())
        / (PI * m * alpha.cos());
    let derived = &j["derived"];
    assert!(
        rel(number(derived, "contact_ratio"), eps) < 1e-12,
        "{derived} vs {eps}"
    );
    let base = numbers(derived, "base_radius_m");
    assert!(
        rel(base[0], rb1) < 1e-14 && rel(base[1], rb2) < 1e-14,
        "{base:?}"
    );
}

/// Writes `text` to `dir/name` and returns its path.
fn write_file(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("writing a test file");
    path
}

#[test]
fn bad_input_exits_1_naming_the_key_once_and_writes_nothing() {
    let dir = temp_dir("sdof-bad-input");
    let summary = dir.join("summary.json");
    let sweep_out = dir.join("sweep");
    let negative = write_file(
        &dir,
        "negative-stiffness.toml",
        &format!("{DEFAULT_PARAMS_TOML}\n[mesh_stiffness]\nkind = \"fourier\"\ncos = [1.2]\n"),
    );
    // The default geometry with 16 pinion teeth, the geometry given (base radii left out).
    let undercut_text: String = DEFAULT_PARAMS_TOML
        .lines()
        .filter(|l| !l.starts_with("rb1") && !l.starts_with("rb2"))
        .map(|l| {
            if l.starts_with("z1 ") {
                "z1 = 16\naddendum_coef = 1.0\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let undercut = write_file(&dir, "undercut.toml", &undercut_text);
    let sdof_with_gear = write_file(
        &dir,
        "sdof-with-gear.toml",
        "[sdof]\nzeta = 0.05\nf_mean = 0.1\nf_alt = 0.1\nforcing = \"te\"\n[gear]\nz1 = 20\n",
    );
    let sim = |extra: &[&str]| {
        let mut args = vec!["simulate", "--omega", "0.9", "--t-end", "60"];
        args.extend_from_slice(extra);
        args.extend(["--summary", s(&summary)]);
        args.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let owned = |args: &[&str]| args.iter().map(|a| a.to_string()).collect::<Vec<_>>();
    // (arguments, what the message must name, a phrase it must hold exactly once)
    let cases: Vec<(Vec<String>, Vec<&str>, &str)> = vec![
        (
            sim(&["--preset", "ks1990", "--model", "sdof", "--set", "mesh.b=2"]),
            vec!["mesh.b", "4-DOF"],
            "mesh.b",
        ),
        (
            sim(&[
                "--preset",
                "ks1990",
                "--model",
                "sdof",
                "--set",
                "sdof.zeta=-1",
            ]),
            vec!["sdof.zeta", "-1", ">= 0"],
            "sdof.zeta",
        ),
        (
            sim(&["--model", "sdof", "--params", s(&sdof_with_gear)]),
            vec!["gear.z1", "4-DOF"],
            "gear.z1",
        ),
        (
            sim(&["--params", s(&negative)]),
            vec!["mesh_stiffness.cos", "-0.200", "0.500"],
            "must be > 0",
        ),
        (
            owned(&["geometry", "--json", "--params", s(&undercut)]),
            vec!["gear.z1", "16", "17"],
            "undercut",
        ),
        (
            owned(&[
                "stiffness",
                "--json",
                "--set",
                "mesh_stiffness.kind=rectangular",
                "--set",
                "mesh_stiffness.contact_ratio=2.6",
            ]),
            vec!["mesh_stiffness.contact_ratio", "2.6", "(1, 2.5]"],
            "out of range",
        ),
        (
            owned(&[
                "sweep",
                "--preset",
                "ks1990",
                "--model",
                "sdof",
                "--param",
                "omega",
                "--from",
                "0.5",
                "--to",
                "1.0",
                "--points",
                "3",
                "--set",
                "sdof.zeta=-1",
                "--out",
                s(&sweep_out),
            ]),
            vec!["sdof.zeta", ">= 0"],
            "sdof.zeta",
        ),
    ];
    for (args, needles, once) in cases {
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = gearscope(&argv);
        assert_eq!(code, 1, "{argv:?}: {err}");
        for needle in needles {
            assert!(err.contains(needle), "{argv:?}: `{needle}` not in {err}");
        }
        // One clear message: not repeated (as an error and again as its own cause).
        assert_eq!(err.matches(once).count(), 1, "{argv:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.is_empty(), "{argv:?} printed {out}");
        assert!(
            !summary.exists() && !sweep_out.exists(),
            "{argv:?} wrote output"
        );
    }
}
