//! Regression (#20, class 8): every number read back is the number written. Merged sweep
//! shards with `--full-spectra` used to differ from one run in `spectra.arrow` and
//! `sweep.json`, because keys such as 1166.6666666666665 came back from a part one bit off;
//! a map whose axis starts at such a value could not be merged at all (its spec id, worked out
//! again from the spec file, no longer matched).
mod common;
use common::{gearscope_into, gearscope_stderr, s, single_and_shards, temp_dir};

/// Ten points from 500 to 2000: 1166.6666666666665 and 1333.3333333333335 among them.
const SWEEP: &str = "sweep --param omega --from 500 --to 2000 --points 10 --t-min 0.005 \
                     --periods 0 --no-lyapunov --full-spectra";

#[test]
fn merged_shards_with_full_spectra_are_the_single_runs_bytes() {
    let tmp = temp_dir("roundtrip-sweep");
    let (single, sharded) = (tmp.join("single"), tmp.join("sharded"));
    single_and_shards(SWEEP, &single, &sharded, 3);
    let (code, err) = gearscope_stderr(&["merge", s(&sharded)]);
    assert_eq!(code, 0, "{err}");
    for name in [
        "points.csv",
        "bifurcation.csv",
        "waterfall.csv",
        "spectra.arrow",
        "sweep.json",
    ] {
        let a = std::fs::read(single.join(name)).expect(name);
        let b = std::fs::read(sharded.join(name)).expect(name);
        assert!(
            a == b,
            "{name}: the merged shards differ from the single run"
        );
    }
}

#[test]
fn a_map_whose_axis_starts_at_a_long_value_merges() {
    let dir = temp_dir("roundtrip-map");
    let line = "map --x omega --x-from 1166.6666666666665 --x-to 2000 --nx 2 --y mesh.b \
                --y-from 2e-5 --y-to 6e-5 --ny 2 --t-min 0.005 --periods 0 --no-lyapunov \
                --no-figures";
    let (code, err) = gearscope_into(line, &dir, &[]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("map.csv")).expect("map.csv");
    let x: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap_or(""))
        .collect();
    assert_eq!(
        x[0].parse::<f64>(),
        Ok(1166.6666666666665),
        "the axis value as typed, to the last bit: {csv}"
    );
}
