//! Issue #12.4: a command's own files overwrote each other: `figure gears --out f.csv` wrote
//! its PNG as f.csv and then its CSV sidecar over it; `--out` and `--summary` naming one file
//! left only the summary. Both are refused before any work, naming both.
mod common;
use common::{gearscope, line_exits, s, temp_dir};

#[test]
fn a_figure_out_that_is_not_a_png_is_refused() {
    let d = temp_dir("figure-csv");
    for name in ["f.csv", "f.json"] {
        let (code, _, err) = gearscope(&["figure", "gears", "--out", s(&d.join(name))]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(name) && err.contains(".png"), "{err}");
    }
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "nothing written");
}

#[test]
fn out_and_summary_naming_one_file_are_refused() {
    let d = temp_dir("same-file");
    let f = d.join("both.json");
    let err = line_exits(
        1,
        "simulate --omega 1000 --t-end 0.002 --out",
        &[s(&f), "--summary", s(&f)],
    );
    assert!(err.contains("--out") && err.contains("--summary"), "{err}");
    assert!(!f.exists());
    // The same file by two spellings is the same file.
    let dotted = d.join(".").join("both.json");
    line_exits(
        1,
        "simulate --omega 1000 --t-end 0.002 --out",
        &[s(&f), "--summary", s(&dotted)],
    );
}
