//! Issue #20.1: an output set was lost through a path alias. After `sweep --out set1`, `sweep
//! --out set1/../set1 --force` moved set1 aside as `set1/../.set1.old-PID`, a name that no
//! longer resolved once set1 was gone: exit 1, set1 missing, its old set, temporary and lock
//! left behind (`figure all` alike, through the same output set). Every output is now resolved
//! to one canonical place before any work, and the lock, temporary and old set are named from
//! it.
mod common;
use common::{argv, assert_none_left, file_names, gearscope_line, gearscope_stderr, s, temp_dir};
use std::path::Path;

/// A 3-point sweep (a fraction of a second) into `out`.
fn sweep(out: &str, extra: &[&str]) -> (i32, String) {
    let mut args = argv(
        "sweep --from 1000 --to 2000 --points 3 --no-lyapunov --t-min 0.02 --periods 2 --out",
        &[out],
    );
    args.extend_from_slice(extra);
    gearscope_stderr(&args)
}

/// The set is complete (its manifest is there) and nothing of a run is left beside it.
fn complete_and_clean(set: &Path, parent: &Path, spelling: &str) {
    assert!(
        set.join("sweep.json").is_file() && set.join("points.csv").is_file(),
        "{spelling}: the set is gone: {:?}",
        file_names(parent)
    );
    assert_none_left(parent, &format!("{spelling}: "), |n| n.starts_with('.'));
}

#[test]
fn a_set_rerun_through_another_spelling_is_replaced_not_lost() {
    let d = temp_dir("alias-sweep");
    let set = d.join("set1");
    let (code, err) = sweep(s(&set), &[]);
    assert_eq!(code, 0, "{err}");
    let link = d.join("link");
    std::os::unix::fs::symlink(&d, &link).unwrap();
    for spelling in [
        format!("{}/set1/../set1", s(&d)),
        format!("{}/./set1/", s(&d)),
        format!("{}/set1", s(&link)),
        // `..` after a link is the link target's parent, not the link's.
        format!(
            "{}/../{}/set1",
            s(&link),
            s(Path::new(d.file_name().unwrap()))
        ),
    ] {
        let (code, err) = sweep(&spelling, &["--force"]);
        assert_eq!(code, 0, "{spelling}: {err}");
        complete_and_clean(&set, &d, &spelling);
    }
    // Without --force, any spelling of the existing set is refused and the set kept.
    let (code, err) = sweep(&format!("{}/set1/../set1", s(&d)), &[]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--force"), "{err}");
    complete_and_clean(&set, &d, "refused");
}

#[test]
fn one_file_by_two_spellings_is_one_output() {
    let d = temp_dir("alias-file");
    let sub = d.join("sub");
    std::fs::create_dir(&sub).unwrap();
    let out = sub.join("t.csv");
    let (code, _, err) = gearscope_line("simulate --omega 2000 --t-end 0.01 --out", &[s(&out)]);
    assert_eq!(code, 0, "{err}");
    // The same file through `..`: it exists, so it is refused without --force, written with it,
    // and no temporary or lock is left under either name.
    let alias = format!("{}/sub/../sub/t.csv", s(&d));
    let (code, _, err) = gearscope_line("simulate --omega 2000 --t-end 0.01 --out", &[&alias]);
    assert_eq!(code, 1, "{err}");
    let (code, _, err) = gearscope_line(
        "simulate --omega 2000 --t-end 0.01 --force --out",
        &[&alias],
    );
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("t,y1,"));
    assert_none_left(&sub, "", |n| n.starts_with('.'));
}
