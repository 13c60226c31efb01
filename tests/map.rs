//! `gearscope map` / `merge`: a sharded map merges to the single run's bytes, a killed map
//! resumes with only its missing cells, and bad input is refused before anything is written.
mod common;
use common::{argv, gearscope_into, gearscope_stderr as gearscope};
use std::path::{Path, PathBuf};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-map-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp");
    d
}

/// A small ω × b map with short runs: periodic, chaotic and impacting cells all appear.
const MAP: &str = "map --x omega --x-from 800 --x-to 5600 --nx 5 \
                   --y mesh.b --y-from 2e-5 --y-to 8e-5 --ny 3 --y-log --t-min 0.01 --periods 0";

fn map_into(dir: &Path, extra: &[&str]) -> (i32, String) {
    gearscope_into(MAP, dir, extra)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_sharded_map_merges_to_the_single_runs_bytes() {
    let single = tmpdir("single");
    let (code, err) = map_into(&single, &[]);
    assert_eq!(code, 0, "{err}");
    let csv = read(&single.join("map.csv"));
    assert_eq!(csv.lines().count(), 1 + 15, "{csv}");
    for png in ["map-impact", "map-motion", "map-lle", "map-rms"] {
        assert!(single.join(format!("{png}.png")).is_file(), "{png}");
    }
    let sharded = tmpdir("sharded");
    for k in 0..3 {
        let shard = format!("{k}/3");
        let (code, err) = map_into(&sharded, &["--shard", &shard, "--no-figures"]);
        assert_eq!(code, 0, "shard {k}: {err}");
        if k < 2 {
            // Not complete yet: merge names the missing shard and writes nothing.
            let (code, err) = gearscope(&["merge", &sharded.display().to_string(), "--no-figures"]);
            assert_eq!(code, 1, "{err}");
            let missing = if k == 0 { "[1, 2]" } else { "[2]" };
            assert!(err.contains(&format!("shards missing: {missing}")), "{err}");
            assert!(!sharded.join("map.csv").exists());
        }
    }
    let (code, err) = gearscope(&["merge", &sharded.display().to_string(), "--no-figures"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        read(&sharded.join("map.csv")),
        csv,
        "merged shards = single run, byte for byte"
    );
    // Each shard computed a share of the cells, none twice.
    let cells: usize = (0..3)
        .map(|k| {
            read(&sharded.join(format!("parts/cells-{k}-of-3.csv")))
                .lines()
                .count()
                - 1
        })
        .sum();
    assert_eq!(cells, 15);
}

#[test]
fn a_killed_map_resumes_with_only_its_missing_cells() {
    let dir = tmpdir("resume");
    let (code, err) = map_into(&dir, &["--no-figures"]);
    assert_eq!(code, 0, "{err}");
    let csv = read(&dir.join("map.csv"));
    // What a kill leaves: the journal with some whole rows and a torn last one, no done marker,
    // no results.
    let journal = dir.join("parts/cells-0-of-1.csv");
    let text = read(&journal);
    let lines: Vec<&str> = text.lines().collect();
    let torn = format!(
        "{}\n{}\n{}\n{}",
        lines[0],
        lines[1],
        lines[2],
        &lines[3][..20]
    );
    std::fs::write(&journal, torn).unwrap();
    std::fs::remove_file(dir.join("parts/done-0-of-1.json")).unwrap();
    std::fs::remove_file(dir.join("map.csv")).unwrap();
    let (code, err) = map_into(&dir, &["--no-figures"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("resuming: 2 of 15 cells"), "{err}");
    assert!(
        err.contains("13 cells in"),
        "only the missing cells ran: {err}"
    );
    assert_eq!(read(&dir.join("map.csv")), csv);
    // A different spec into the same directory is refused without --force.
    let out = dir.display().to_string();
    let mut other: Vec<&str> = argv(MAP, &["--out", &out, "--no-figures"]);
    other[8] = "4";
    let (code, err) = gearscope(&other);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("holds a map of another spec"), "{err}");
}

#[test]
fn bad_map_input_is_refused_before_anything_is_written() {
    let base = tmpdir("bad");
    let cases: &[(&[&str], &str)] = &[
        (&["--y", "mesh.nope"], "mesh.nope"),
        (&["--y-from", "9e-5"], "from < to"),
        (&["--y-from", "0"], "log axis"),
        (&["--nx", "400", "--ny", "400"], "more than 90000"),
        (&["--shard", "5/4"], "5/4"),
        (&["--nx", "0"], "x-n"),
    ];
    for (i, (change, expect)) in cases.iter().enumerate() {
        let mut args: Vec<String> = MAP.split_whitespace().map(|s| s.to_string()).collect();
        for pair in change.chunks(2) {
            match args.iter().position(|a| a == pair[0]) {
                Some(j) => args[j + 1] = pair[1].to_string(),
                None => args.extend([pair[0].to_string(), pair[1].to_string()]),
            }
        }
        let dir = base.join(format!("case{i}"));
        args.extend(["--out".into(), dir.display().to_string()]);
        let refs: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let (code, err) = gearscope(&refs);
        assert_eq!(code, 1, "{change:?}: {err}");
        assert!(err.contains(expect), "{change:?}: {err}");
        assert!(!dir.exists(), "{change:?}: nothing is created");
    }
}

/// A short ω sweep (`sweep --shard K/N` into DIR.shards, `merge DIR`).
const SWEEP: &str = "sweep --param omega --from 500 --to 6000 --points 9 --t-min 0.01 --periods 0";

fn sweep_into(dir: &Path, extra: &[&str]) -> (i32, String) {
    gearscope_into(SWEEP, dir, extra)
}

#[test]
fn a_sharded_sweep_merges_to_the_single_runs_files() {
    let base = tmpdir("sweep");
    let single = base.join("single");
    let (code, err) = sweep_into(&single, &["--full-spectra"]);
    assert_eq!(code, 0, "{err}");
    let sharded = base.join("sharded");
    for k in 0..3 {
        let shard = format!("{k}/3");
        let (code, err) = sweep_into(&sharded, &["--shard", &shard, "--full-spectra"]);
        assert_eq!(code, 0, "shard {k}: {err}");
        if k == 1 {
            let (code, err) = gearscope(&["merge", &sharded.display().to_string()]);
            assert_eq!(code, 1, "{err}");
            assert!(err.contains("shards missing: [2]"), "{err}");
            assert!(
                !sharded.exists(),
                "nothing merged before every shard is there"
            );
        }
    }
    let (code, err) = gearscope(&["merge", &sharded.display().to_string()]);
    assert_eq!(code, 0, "{err}");
    for f in [
        "points.csv",
        "bifurcation.csv",
        "waterfall.csv",
        "spectra.arrow",
        "sweep.json",
    ] {
        // Bytes, not text: spectra.arrow is binary.
        let bytes = |p: &Path| std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(
            bytes(&sharded.join(f)) == bytes(&single.join(f)),
            "{f} differs"
        );
    }
    // A chain of continued states cannot be split; a shard beyond N is refused.
    for (extra, expect) in [
        (
            &["--shard", "0/2", "--continue-state"][..],
            "cannot be split",
        ),
        (&["--shard", "3/3"][..], "3/3"),
    ] {
        let (code, err) = sweep_into(&base.join("bad"), extra);
        assert_eq!(code, 1, "{extra:?}: {err}");
        assert!(err.contains(expect), "{extra:?}: {err}");
    }
}
