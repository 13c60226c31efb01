//! Issue #20.4: `map --force` with another spec deleted the journal and the lock of a map
//! still running in that directory (which then failed: "shard 0/1 belongs to another map").
//! A live writer's lock is never taken over, with or without --force: the replacement is
//! refused, naming the writer, and the running map finishes.
mod common;
use common::{binary, gearscope_into, s, temp_dir};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const MAP: &str = "map --x omega --x-from 1000 --x-to 3000 \
                   --y mesh.b --y-from 2e-5 --y-to 6e-5 --periods 0 --no-figures --no-lyapunov";

/// A 2 × 2 map of short runs into `dir` (a fraction of a second).
fn small_map(dir: &Path, extra: &[&str]) -> (i32, String) {
    let mut args = vec!["--nx", "2", "--ny", "2", "--t-min", "0.005"];
    args.extend_from_slice(extra);
    gearscope_into(MAP, dir, &args)
}

#[test]
fn force_does_not_replace_a_map_whose_shard_runs() {
    let d = temp_dir("live-map");
    let dir = d.join("m");
    // A larger map (about a second) runs in the background.
    let mut args: Vec<&str> = MAP.split_whitespace().collect();
    args.extend(["--nx", "8", "--ny", "8", "--t-min", "0.1", "--out", s(&dir)]);
    let running = Command::new(binary())
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let lock = dir.join("parts/.lock-0-of-1.pid");
    let t0 = Instant::now();
    while !lock.exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "the map never started"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let spec = std::fs::read_to_string(dir.join("map-spec.json")).unwrap();
    let (code, err) = small_map(&dir, &["--force"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("another gearscope"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("map-spec.json")).unwrap(),
        spec,
        "the running map's spec is kept"
    );
    let out = running.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "the running map was broken: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 64, "the running map's cells");
}

/// The same without timing: a shard lock held by a live process (this test's) stops the
/// replacement, and is left alone.
#[test]
fn a_live_shard_lock_is_never_taken_over() {
    let d = temp_dir("held-map");
    let dir = d.join("m");
    let (code, err) = small_map(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    let spec = std::fs::read_to_string(dir.join("map-spec.json")).unwrap();
    let me = std::process::id().to_string();
    let lock = dir.join("parts/.lock-0-of-1.pid");
    std::fs::write(&lock, &me).unwrap();
    // Another spec (one more column), with and without --force.
    for extra in [&["--force"][..], &[][..]] {
        let mut args = vec!["--nx", "3", "--ny", "2", "--t-min", "0.005"];
        args.extend_from_slice(extra);
        let (code, err) = gearscope_into(MAP, &dir, &args);
        assert_eq!(code, 1, "{extra:?}: {err}");
        assert_eq!(
            std::fs::read_to_string(dir.join("map-spec.json")).unwrap(),
            spec
        );
        assert_eq!(
            std::fs::read_to_string(&lock).unwrap(),
            me,
            "the lock is kept"
        );
    }
    // The same spec is refused too while its shard is held.
    let (code, err) = small_map(&dir, &["--force"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("another gearscope") && err.contains(&me),
        "{err}"
    );
    // Once the holder is gone, the replacement goes ahead.
    std::fs::write(&lock, "99999999").unwrap();
    let args = ["--nx", "3", "--ny", "2", "--t-min", "0.005", "--force"];
    let (code, err) = gearscope_into(MAP, &dir, &args);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(dir.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6);
}
