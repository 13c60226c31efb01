//! Regression (#20, class 12, messages that mislead): a value is echoed as typed or in short
//! form (`1e300`, not 301 digits); a list of 100 000 missing shards is a count and ranges, not
//! 690 kB; a journal that is not UTF-8 is named and its bad rows computed again (it used to be
//! reported as "shards missing: [0]" and to block the resume).
mod common;
use common::{gearscope_into, gearscope_stderr, s, temp_dir};
use std::path::Path;

/// The longest run of decimal digits in `text`.
fn longest_digit_run(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// `BASE EXTRA --out O` as owned arguments.
fn with(base: &[&str], extra: &[&str], o: &str) -> Vec<String> {
    base.iter()
        .chain(extra)
        .chain(&["--out", o])
        .map(|a| a.to_string())
        .collect()
}

#[test]
fn huge_and_tiny_values_are_echoed_short() {
    let dir = temp_dir("echo-values");
    let out = |name: &str| dir.join(name).display().to_string();
    let (csv, sweep, map, png) = (out("t.csv"), out("sweep"), out("map"), out("f.png"));
    let sim = ["simulate", "--omega", "1000", "--t-end", "0.01"];
    let sw = [
        "sweep",
        "--from",
        "1000",
        "--to",
        "2000",
        "--points",
        "3",
        "--t-min",
        "0.005",
        "--periods",
        "0",
        "--no-lyapunov",
    ];
    let cases: Vec<(Vec<String>, &str)> = vec![
        (with(&sim, &["--dt=1e300"], &csv), "1e300"),
        (
            with(&sim[..1], &["--omega=1e300", "--t-end", "0.01"], &csv),
            "1e300",
        ),
        (with(&sim, &["--set", "gear.rho1=1e300"], &csv), "1e300"),
        (with(&sim, &["--max-steps=1e-300"], &csv), "1e-300"),
        (
            with(&sim, &["--lyapunov", "--lyapunov-time=1e300"], &csv),
            "1e300",
        ),
        (with(&sw, &["--rtol=1e-300"], &sweep), "1e-300"),
        (
            with(
                &[
                    "sweep", "--param", "mesh.b", "--to", "1e-4", "--points", "3",
                ],
                &["--from=-1e300"],
                &sweep,
            ),
            "-1e300",
        ),
        (
            with(
                &[
                    "map", "--x", "omega", "--x-from", "1000", "--nx", "2", "--y", "mesh.b",
                    "--y-from", "2e-5", "--y-to", "6e-5", "--ny", "2",
                ],
                &["--x-to=1e300"],
                &map,
            ),
            "1e300",
        ),
        (
            with(&["figure", "phase"], &["--exaggeration=1e300"], &png),
            "1e300",
        ),
    ];
    for (args, value) in cases {
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, err) = gearscope_stderr(&argv);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(
            longest_digit_run(&err) < 30 && err.contains(value) && err.len() < 1000,
            "{args:?}: the value in short form, `{value}`: {err}"
        );
    }
}

/// A 2 × 2 map with short runs.
const MAP: &str = "map --x omega --x-from 1000 --x-to 2000 --nx 2 --y mesh.b --y-from 2e-5 \
                   --y-to 6e-5 --ny 2 --t-min 0.005 --periods 0 --no-lyapunov --no-figures";

fn merge(dir: &Path) -> (i32, String) {
    gearscope_stderr(&["merge", s(dir), "--no-figures"])
}

#[test]
fn a_hundred_thousand_missing_shards_are_a_count_and_ranges() {
    let tmp = temp_dir("echo-shards");
    let dir = tmp.join("map");
    let (code, err) = gearscope_into(MAP, &dir, &["--shard", "0/100000"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = merge(&dir);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("shards missing: [1-99999] (99999 of 100000)") && err.len() < 1000,
        "{err}"
    );
    let sweep = tmp.join("sweep");
    let line = "sweep --from 1000 --to 2000 --points 3 --t-min 0.005 --periods 0 --no-lyapunov";
    let (code, err) = gearscope_into(line, &sweep, &["--shard", "0/100000"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = gearscope_stderr(&["merge", s(&sweep)]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("shards missing: [1-99999] (99999 of 100000)") && err.len() < 1000,
        "{err}"
    );
}

#[test]
fn a_journal_that_is_not_utf8_is_named_and_resumed() {
    let dir = temp_dir("echo-utf8").join("map");
    let (code, err) = gearscope_into(MAP, &dir, &[]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
    let journal = dir.join("parts/cells-0-of-1.csv");
    // The second row's bytes damaged (not UTF-8), the rest whole.
    let mut bytes = std::fs::read(&journal).unwrap();
    let second = bytes.iter().position(|&b| b == b'\n').unwrap() + 1;
    bytes[second] = 0xff;
    std::fs::write(&journal, &bytes).unwrap();
    // The merge of the complete shard names the file and what is wrong with it.
    let (code, err) = merge(&dir);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("cells-0-of-1.csv")
            && err.contains("1 damaged")
            && !err.contains("shards missing: [0]"),
        "{err}"
    );
    // The map resumes: the damaged row is computed again, the rest kept.
    let (code, err) = gearscope_into(MAP, &dir, &[]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("1 rows dropped") && err.contains("1 cells in"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(dir.join("map.csv")).unwrap(), csv);
}
