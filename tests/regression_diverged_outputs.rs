//! Issue #12.2: a diverged run wrote its numbers as results (delta_mean 0.0, impact "none",
//! ±inf in points.csv) and a sweep of diverged points exited 0; the message printed a negative
//! "|delta|".
mod common;
use common::{gearscope_line, s, temp_dir};

#[test]
fn a_diverged_case_writes_no_statistics_and_exits_3() {
    let d = temp_dir("diverged-case");
    let (out, summary) = (d.join("t.csv"), d.join("s.json"));
    let (code, _, err) = gearscope_line(
        "simulate --omega 1000 --t-end 0.1 --method rk4 --dt 5e-5 --out",
        &[s(&out), "--summary", s(&summary)],
    );
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("diverged"), "{err}");
    assert!(!err.contains("|delta| = -"), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    for key in [
        "delta_max",
        "delta_min",
        "delta_mean",
        "delta_rms",
        "impact",
        "motion",
        "peaks",
    ] {
        assert!(
            json[key].is_null(),
            "{key} = {} for a diverged run",
            json[key]
        );
    }
    assert!(
        json["diverged"]["t_s"].as_f64().is_some_and(|t| t > 0.0),
        "{json}"
    );
    assert!(json["diverged"]["reason"].is_string());
    // The trajectory holds rows up to the last finite state, and every number in it is finite.
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(!rows.is_empty());
    for r in &rows {
        for x in r.split(',') {
            let v: f64 = x.parse().unwrap();
            assert!(v.is_finite(), "non-finite value in {r}");
        }
    }
}

#[test]
fn a_sweep_of_diverged_points_marks_them_and_exits_3() {
    let d = temp_dir("diverged-sweep");
    let out = d.join("sweep");
    let (code, _, err) = gearscope_line(
        "sweep --method rk4 --dt 5e-5 --t-min 0.05 --periods 1 --from 1000 --to 2000 \
         --points 3 --out",
        &[s(&out)],
    );
    assert_eq!(code, 3, "{err}");
    let points = std::fs::read_to_string(out.join("points.csv")).unwrap();
    let rows: Vec<&str> = points.lines().skip(1).collect();
    assert_eq!(rows.len(), 3);
    for r in rows {
        assert!(r.ends_with(",true"), "{r}");
        assert!(
            !r.contains("inf") && !r.contains("none"),
            "numbers for a diverged point: {r}"
        );
    }
    let bif = std::fs::read_to_string(out.join("bifurcation.csv")).unwrap();
    assert_eq!(
        bif.lines().count(),
        1,
        "no Poincaré rows of diverged points"
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(meta["diverged"].as_array().map(Vec::len), Some(3));
}
