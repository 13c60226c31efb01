//! Issue #20.9: `merge` replaced another sweep without --force. Its marker (`merged.json`
//! with the spec id) said "merged here before", but the directory had since been overwritten
//! by a different single run, which the merge then replaced. The marker now holds the
//! checksum of the sweep.json the merge wrote: only that output is replaced.
mod common;
use common::{gearscope_into, gearscope_stderr, s, temp_dir};
use std::path::Path;

const SWEEP: &str = "sweep --from 1000 --to 2000 --no-lyapunov --t-min 0.02 --periods 2";

fn points(out: &Path) -> usize {
    std::fs::read_to_string(out.join("points.csv"))
        .unwrap()
        .lines()
        .count()
        - 1
}

#[test]
fn merge_replaces_only_its_own_earlier_output() {
    let d = temp_dir("merge-foreign");
    let out = d.join("s");
    let (code, err) = gearscope_into(SWEEP, &out, &["--points", "3", "--shard", "0/1"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = gearscope_stderr(&["merge", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(points(&out), 3);
    // Merged again: its own output is replaced.
    let (code, err) = gearscope_stderr(&["merge", s(&out)]);
    assert_eq!(code, 0, "its own earlier merge: {err}");
    // A different single run replaces it (with --force, its own choice) ...
    let (code, err) = gearscope_into(SWEEP, &out, &["--points", "4", "--force"]);
    assert_eq!(code, 0, "{err}");
    let single = std::fs::read(out.join("sweep.json")).unwrap();
    // ... and the merge, claimed without --force, must not replace that.
    let (code, err) = gearscope_stderr(&["merge", s(&out)]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not this sweep's earlier merge"), "{err}");
    assert_eq!(points(&out), 4, "the single run's sweep is kept");
    assert_eq!(std::fs::read(out.join("sweep.json")).unwrap(), single);
}
