//! Issue #20.12, locks: an empty `.DIR.lock` (its writer killed before it wrote its pid) was
//! never taken over, so every later run was refused; a FIFO named like a lock hung the run
//! (the lock was opened for reading). Now an empty lock older than a few seconds is taken over,
//! saying so, a fresh one still counts as held, and a lock that is not a regular file is
//! refused with a clear error, never opened.
mod common;
use common::{argv, assert_none_left, binary, gearscope_stderr, mkfifo, outcome, s, temp_dir};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

fn sweep_args(out: &Path) -> Vec<&str> {
    argv(
        "sweep --from 1000 --to 2000 --points 3 --no-lyapunov --t-min 0.02 --periods 2 --out",
        &[s(out)],
    )
}

/// Runs `gearscope ARGS`, killed if it has not ended within `limit`: (exit code, stderr),
/// None when it hung.
fn run_within(args: &[&str], limit: Duration) -> Option<(i32, String)> {
    let mut child = Command::new(binary())
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let (code, _, err) = outcome(&child.wait_with_output().unwrap());
    Some((code, err))
}

#[test]
fn an_empty_stale_lock_is_taken_over_and_a_fresh_one_is_not() {
    let d = temp_dir("empty-lock");
    let out = d.join("s");
    let lock = d.join(".s.lock");
    // Fresh: a writer may be between creating it and writing its pid.
    std::fs::write(&lock, "").unwrap();
    let (code, err) = gearscope_stderr(&sweep_args(&out));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("another gearscope"), "{err}");
    assert!(!out.exists());
    // An hour old: its writer is gone.
    let hour_ago = SystemTime::now() - Duration::from_secs(3600);
    std::fs::File::options()
        .write(true)
        .open(&lock)
        .and_then(|f| f.set_modified(hour_ago))
        .unwrap();
    let (code, err) = gearscope_stderr(&sweep_args(&out));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("stale") && err.contains(".s.lock"), "{err}");
    assert!(out.join("sweep.json").is_file());
    assert_none_left(&d, "", |n| n.starts_with('.'));
}

#[test]
fn a_fifo_named_like_a_lock_is_refused_not_opened() {
    let d = temp_dir("fifo-lock");
    // A set's lock, and a file's.
    let out = d.join("s");
    mkfifo(&d.join(".s.lock"));
    let traj = d.join("t.csv");
    mkfifo(&d.join(".t.csv.lock"));
    let simulate = argv("simulate --omega 2000 --t-end 0.01 --out", &[s(&traj)]);
    for args in [sweep_args(&out), simulate] {
        let Some((code, err)) = run_within(&args, Duration::from_secs(20)) else {
            panic!("{args:?} hung on the FIFO");
        };
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains("not a regular file"), "{args:?}: {err}");
    }
    assert!(!out.exists() && !traj.exists(), "nothing written");
}
