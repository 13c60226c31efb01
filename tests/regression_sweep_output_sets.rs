//! Issue #12.5: a sweep's directory could mix two runs (two sweeps at once, or a kill during
//! a rerun left the new points.csv beside the old waterfalls and a hidden temp file), and a
//! rejected sweep left an empty directory. A sweep's files are now one set: written into a
//! temporary directory, the manifest (sweep.json: every file with size and checksum) last,
//! then renamed into place; a lock refuses a second writer; leftovers of a killed run are
//! removed by the next one.
mod common;
use common::{argv, assert_none_left, file_names, file_names_where, gearscope, s, temp_dir};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Instant;

/// A short ω sweep (about a second) into `out`.
fn sweep_args<'a>(out: &'a Path, points: &'a str, force: bool) -> Vec<&'a str> {
    let mut a = argv("sweep --from 1000 --to 3000 --points", &[points]);
    a.extend(["--t-min", "0.02", "--periods", "2", "--out", s(out)]);
    if force {
        a.push("--force");
    }
    a
}

/// Runs the sweep of [`sweep_args`] to its end: (exit code, stdout, stderr).
fn sweep(out: &Path, points: &str, force: bool) -> (i32, String, String) {
    gearscope(&sweep_args(out, points, force))
}

/// Starts `gearscope ARGS` with its stdout thrown away and its stderr as given.
fn spawn(args: &[&str], stderr: Stdio) -> Child {
    Command::new(env!("CARGO_BIN_EXE_gearscope"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap()
}

/// FNV-1a 64 of a file, as the manifest writes it.
fn fnv(path: &Path) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in &std::fs::read(path).unwrap() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The set in `dir` is complete: the manifest lists every file with its size and checksum,
/// and no other file is there. Returns the manifest's spec (which run wrote it).
fn complete_set(dir: &Path) -> serde_json::Value {
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap())
            .expect("manifest");
    let files = meta["files"].as_array().expect("files");
    let mut names: Vec<String> = Vec::new();
    for f in files {
        let name = f["name"].as_str().unwrap();
        names.push(name.into());
        let p = dir.join(name);
        {
            assert_eq!(
                f["bytes"].as_u64(),
                Some(std::fs::metadata(&p).unwrap().len()),
                "{name}"
            );
            assert_eq!(f["fnv1a64"].as_str(), Some(fnv(&p).as_str()), "{name}");
        }
    }
    // The manifest lists the other files; it is the last one written.
    names.push("sweep.json".into());
    let mut present = file_names(dir);
    present.sort();
    names.sort();
    assert_eq!(present, names, "files of the set");
    meta["spec"].clone()
}

/// Nothing of an unfinished run beside the target: no temp dir, no old set, no lock.
#[track_caller]
fn no_leftovers(parent: &Path) {
    assert_none_left(parent, "", |n| n.starts_with('.'));
}

#[test]
fn a_rejected_sweep_leaves_no_directory() {
    let d = temp_dir("rejected");
    let out = d.join("o");
    for bad in [
        argv("sweep --from 1000 --to 2000 --points 0 --out", &[s(&out)]),
        argv("sweep --from 3000 --to 2000 --out", &[s(&out)]),
        argv(
            "sweep --from 1000 --to 2000 --max-mesh-order=-1 --out",
            &[s(&out)],
        ),
    ] {
        let (code, _, err) = gearscope(&bad);
        assert_eq!(code, 1, "{bad:?}: {err}");
        assert!(!out.exists(), "{bad:?} left {}", out.display());
    }
    no_leftovers(&d);
}

#[test]
fn two_sweeps_into_one_directory_never_mix() {
    let d = temp_dir("concurrent");
    let out = d.join("o");
    let start = |points: &str| spawn(&sweep_args(&out, points, false), Stdio::piped());
    let (a, b) = (start("12"), start("13"));
    let (ra, rb) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let codes = [ra.status.code(), rb.status.code()];
    // One wins; the other is refused (locked while the first runs, or the set exists once it
    // is done), never both written into one directory.
    assert!(
        codes.contains(&Some(0)) && codes.contains(&Some(1)),
        "{codes:?}"
    );
    let loser = if ra.status.code() == Some(1) {
        &ra
    } else {
        &rb
    };
    let why = String::from_utf8_lossy(&loser.stderr);
    assert!(
        why.contains("another gearscope") || why.contains("--force"),
        "{why}"
    );
    let spec = complete_set(&out);
    let points = std::fs::read_to_string(out.join("points.csv")).unwrap();
    assert_eq!(
        points.lines().count() as u64 - 1,
        spec["points"].as_u64().unwrap()
    );
    no_leftovers(&d);
}

#[test]
fn a_killed_rerun_leaves_the_old_set_the_new_set_or_nothing() {
    let d = temp_dir("kill");
    let out = d.join("o");
    // The old set, and how long a rerun takes.
    let (code, _, err) = sweep(&out, "16", false);
    assert_eq!(code, 0, "{err}");
    let old_points = complete_set(&out)["points"].clone();
    let t0 = Instant::now();
    let args = sweep_args(&out, "17", true);
    let (code, _, err) = gearscope(&args);
    assert_eq!(code, 0, "{err}");
    let run = t0.elapsed();
    let new_points = complete_set(&out)["points"].clone();
    assert_ne!(old_points, new_points);
    let mut outcomes = [0usize; 3];
    for i in 0..20u32 {
        // Back to the old set, then kill a rerun at a moment spread over its whole run (and
        // a little past it: the renames at the very end are the moment that matters).
        let (code, _, err) = sweep(&out, "16", true);
        assert_eq!(code, 0, "{err}");
        let at = run.mul_f64(0.1 + 1.0 * f64::from(i) / 19.0);
        let mut child = spawn(&args, Stdio::null());
        std::thread::sleep(at);
        let _ = child.kill(); // SIGKILL: no handler runs
        let _ = child.wait();
        if out.exists() {
            let points = complete_set(&out)["points"].clone();
            assert!(
                points == old_points || points == new_points,
                "kill {i}: a mixed set"
            );
            outcomes[usize::from(points == new_points)] += 1;
        } else {
            outcomes[2] += 1;
        }
        // The next run cleans up whatever the killed one left.
        let (code, _, err) = sweep(&out, "16", true);
        assert_eq!(code, 0, "kill {i}: the rerun: {err}");
        complete_set(&out);
        no_leftovers(&d);
    }
    eprintln!(
        "after the kills: old set {}, new set {}, absent {}",
        outcomes[0], outcomes[1], outcomes[2]
    );
}

#[test]
fn an_interrupted_sweep_removes_its_temporaries_and_exits_130() {
    let d = temp_dir("interrupt");
    let out = d.join("o");
    let mut child = spawn(&sweep_args(&out, "400", false), Stdio::piped());
    // Once the set is open (its temporary directory exists), interrupt as Ctrl-C would.
    let t0 = Instant::now();
    while file_names_where(&d, |n| n.contains(".tmp-")).is_empty() {
        assert!(
            t0.elapsed().as_secs() < 20,
            "the sweep never opened its set"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // SIGINT, as Ctrl-C sends it (libc: no kill(1) needed on the machine).
    let pid = libc::pid_t::try_from(child.id()).expect("a pid");
    // SAFETY: kill(2) with a valid signal number on our own child's pid has no memory effects.
    let sent = unsafe { libc::kill(pid, libc::SIGINT) };
    assert_eq!(sent, 0, "kill(SIGINT)");
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert!(!out.exists());
    no_leftovers(&d);
}

/// Review of #12: `--force` must not delete a directory that is not an earlier output (a
/// home directory given as `--out` by mistake).
#[test]
fn force_replaces_only_an_earlier_set() {
    let d = temp_dir("force-foreign");
    let out = d.join("precious");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("thesis.tex"), "keep").unwrap();
    let (code, _, err) = sweep(&out, "4", true);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not an earlier output"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("thesis.tex")).unwrap(),
        "keep"
    );
    no_leftovers(&d);
    // An earlier set with a stray file in it is not replaced either.
    let set = d.join("set");
    let (code, _, err) = sweep(&set, "4", false);
    assert_eq!(code, 0, "{err}");
    std::fs::write(set.join("notes.txt"), "mine").unwrap();
    let (code, _, err) = sweep(&set, "5", true);
    assert_eq!(code, 1, "{err}");
    assert!(set.join("notes.txt").exists());
}
