//! The command line: outputs, exit codes and error messages.
mod common;
use common::{argv, gearscope, gearscope_line};

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("tmp");
    d
}

#[test]
fn params_prints_the_embedded_default() {
    let (code, out, _) = gearscope(&["params"]);
    assert_eq!(code, 0);
    assert_eq!(out, gearscope_core::params::DEFAULT_PARAMS_TOML);
}

#[test]
fn simulate_writes_trajectory_and_summary() {
    let d = tmpdir("sim");
    let traj = d.join("traj.csv");
    let summary = d.join("summary.json");
    let (code, _, err) = gearscope_line(
        "simulate --omega 6000 --t-end 0.02 --every 10 --out",
        &[
            traj.to_str().unwrap(),
            "--summary",
            summary.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&traj).expect("csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,y1,theta1,y2,theta2,dy1,dtheta1,dy2,dtheta2,delta,Fm")
    );
    let rows = lines.count();
    // 0.02 s of 2.5e-7 s steps, every 10th, plus the initial row; runs end on a whole
    // revolution (at most 2π/6000 s = 419 rows later).
    assert!((8001..=8001 + 419).contains(&rows), "{rows} rows");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).expect("json"))
            .expect("valid json");
    for key in ["delta_max", "delta_min", "delta_mean", "delta_rms"] {
        assert!(j[key].as_f64().is_some(), "{key}");
    }
    assert!(["none", "single", "double"].contains(&j["impact"].as_str().unwrap_or("")));
    assert!(["none", "single", "double"].contains(&j["impact_paper"].as_str().unwrap_or("")));
    assert!(j["peaks"].as_array().is_some_and(|a| !a.is_empty()));
}

#[test]
fn sweep_writes_its_tables() {
    // A sweep writes a directory of its own (it must not exist yet, or --force).
    let d = tmpdir("sweep").join("out");
    let (code, _, err) = gearscope_line(
        "sweep --param mesh.b --from 2e-5 --to 1e-4 --points 3 --t-min 0.01 --periods 3 \
         --omega 3000 --out",
        &[d.to_str().unwrap()],
    );
    assert_eq!(code, 0, "{err}");
    let points = std::fs::read_to_string(d.join("points.csv")).expect("points");
    assert_eq!(points.lines().count(), 4);
    assert!(points.starts_with("mesh.b,omega,"));
    for f in ["bifurcation.csv", "waterfall.csv", "sweep.json"] {
        assert!(d.join(f).exists(), "{f}");
    }
}

#[test]
fn bad_input_gives_one_clear_message_and_no_panic() {
    for (line, needle) in [
        (
            "simulate --omega 1000 --t-end 0.01 --set mesh.b=-1",
            "mesh.b",
        ),
        ("simulate --omega -5 --t-end 0.01", "omega"),
        (
            "simulate --omega 1000 --t-end 0.01 --params /nonexistent.toml",
            "/nonexistent.toml",
        ),
        (
            "sweep --param mesh.nothing --from 1 --to 2 --out /tmp/x",
            "mesh.nothing",
        ),
        ("simulate --omega 1000 --t-end 0.01 --initial y9=1", "y9"),
        // Refused before any run or file (the regime maps' grid, issue #22's speed option).
        (
            "figure map-omega-b --map-cells 1x300 --out never-written.png",
            "--map-cells = 1x300 is out of range: allowed NXxNY with each 2 to 256",
        ),
    ] {
        let args = argv(line, &[]);
        let (code, _, err) = gearscope(&args);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(
            !err.contains("panicked") && !err.contains("backtrace"),
            "{err}"
        );
    }
}

#[test]
fn diverged_run_exits_nonzero_with_report() {
    let (code, _, err) = gearscope(&[
        "simulate", "--omega", "3000", "--t-end", "0.05", "--method", "rk4", "--dt", "2e-5",
    ]);
    assert_eq!(code, 3);
    assert!(err.contains("diverged"), "{err}");
}

#[test]
fn modes_reports_the_linear_modes() {
    let (code, out, _) = gearscope(&["modes", "--json"]);
    assert_eq!(code, 0);
    let j: serde_json::Value = serde_json::from_str(&out).expect("json");
    let hz: Vec<f64> = j["modes"]
        .as_array()
        .expect("modes")
        .iter()
        .map(|m| m["hz"].as_f64().unwrap_or(0.0))
        .collect();
    // docs/MODEL.md §6: the mesh mode of the default set is 31535 Hz (k_m was chosen for it).
    assert!((hz[3] - 31535.0).abs() < 1.0, "{hz:?}");
    assert!((j["static"]["mesh_force"].as_f64().unwrap_or(0.0) - 1500.0).abs() < 1e-6);
}

/// `figure NAME --out DIR` with an existing directory writes DIR/NAME.png (it used to fail
/// trying to rename the temporary PNG over the directory).
#[test]
fn figure_into_an_existing_directory() {
    let d = tmpdir("figdir");
    let (code, _, err) = gearscope_line(
        "figure gears --quality draft --width 320 --height 200 --out",
        &[d.to_str().expect("utf-8 path")],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        d.join("gears.png").is_file(),
        "no gears.png in {}",
        d.display()
    );
}

/// The image format follows `--out`'s extension, or `--format` (several at once); a vector
/// figure needs no GPU and has a size in mm; a file of one format with `--format` of another
/// is refused before any work, naming both.
#[test]
fn figure_formats_by_extension_and_by_flag() {
    let d = tmpdir("formats");
    let pdf = d.join("gears.pdf");
    let (code, _, err) = gearscope(&["figure", "gears", "--out", pdf.to_str().expect("utf-8")]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(&pdf).expect("pdf").starts_with(b"%PDF-"));
    for ext in ["csv", "json"] {
        assert!(d.join(format!("gears.{ext}")).is_file(), "no gears.{ext}");
    }
    assert!(!d.join("gears.png").exists(), "a PNG nobody asked for");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("gears.json")).expect("json"))
            .expect("json");
    assert_eq!(
        meta["print"]["width_mm"], 170.0,
        "two-column by default: {meta}"
    );

    let out = d.join("both");
    std::fs::create_dir_all(&out).expect("dir");
    let (code, _, err) = gearscope_line(
        "figure phase --size one-column --format svg,png --out",
        &[out.to_str().expect("utf-8")],
    );
    assert_eq!(code, 0, "{err}");
    let svg = std::fs::read_to_string(out.join("phase.svg")).expect("svg");
    assert!(
        svg.contains("width=\"85mm\"") && svg.contains("<text"),
        "{}",
        &svg[..300.min(svg.len())]
    );
    assert!(out.join("phase.png").is_file());

    let clash = d.join("clash.svg");
    let (code, _, err) = gearscope_line(
        "figure gears --format png --out",
        &[clash.to_str().expect("utf-8")],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains(".svg") && err.contains("png"), "{err}");
    assert!(!clash.exists() && !d.join("clash.png").exists());
}

#[test]
fn sweep_and_simulate_report_lyapunov_exponents_and_motion() {
    let d = tmpdir("lyapunov").join("out");
    let (code, _, err) = gearscope_line(
        "sweep --from 3850 --to 6000 --points 2 --t-min 0.05 --lyapunov --out",
        &[d.to_str().unwrap()],
    );
    assert_eq!(code, 0, "{err}");
    let points = std::fs::read_to_string(d.join("points.csv")).expect("points");
    let header: Vec<&str> = points.lines().next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let (lle, motion) = (col("lle"), col("motion"));
    let rows: Vec<Vec<&str>> = points
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows[0][motion], "chaotic", "{points}");
    assert!(rows[0][lle].parse::<f64>().unwrap() > 0.0);
    assert!(
        ["period-1", "undetermined"].contains(&rows[1][motion]),
        "a still converging periodic point is named at most what it is: {points}"
    );
    let s = tmpdir("lyapunov-sim").join("s.json");
    let (code, _, err) = gearscope_line(
        "simulate --omega 6000 --t-end 0.3 --lyapunov --summary",
        &[s.to_str().unwrap()],
    );
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&s).unwrap()).unwrap();
    let l = &j["lyapunov"];
    assert_eq!(l["exponents_per_s"].as_array().map(Vec::len), Some(8));
    assert_eq!(l["motion"], "period-1");
    assert_eq!(l["period"], 1);
    let (sum, div) = (
        l["sum_per_s"].as_f64().unwrap(),
        l["divergence_mean_per_s"].as_f64().unwrap(),
    );
    assert!(((sum - div) / div).abs() < 1e-3, "{sum} vs {div}");
    // Lyapunov exponents of another integrator's trajectory are refused, not computed.
    let (code, _, err) = gearscope_line(
        "simulate --omega 6000 --t-end 0.05 --method rk4 --lyapunov",
        &[],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--method newmark"), "{err}");
}
