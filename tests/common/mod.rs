//! Shared helpers of the integration tests.
#![allow(dead_code)]

use std::path::Path;

// The parameter helpers are gearscope-core's own test helpers: one file for both packages.
#[path = "../../crates/gearscope-core/tests/common/mod.rs"]
mod core_tests;
#[allow(unused_imports)]
pub use core_tests::{defaults, rel, with};

/// Gives this test process a private `XDG_RUNTIME_DIR` when it has none (as in CI), before
/// any GPU or window code starts: Mesa otherwise prints "XDG_RUNTIME_DIR is invalid" for
/// every adapter it opens, which buries the tests' own output.
pub fn private_runtime_dir() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
            return;
        }
        let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("gearscope-test-xdg-{}", std::process::id()));
        if std::fs::create_dir_all(&dir).is_ok() {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            }
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    });
}

/// A fresh, empty directory of this test process under the build's tmp dir (`target/tmp`, which
/// `cargo clean` removes): tests leave nothing in the system's /tmp.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("creating a temporary directory");
    d
}

/// The binary under test: this build's, or the one `GEARSCOPE_TEST_BIN` names (to show that a
/// regression test fails on an older build).
pub fn binary() -> std::path::PathBuf {
    std::env::var_os("GEARSCOPE_TEST_BIN")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| env!("CARGO_BIN_EXE_gearscope").into())
}

/// Runs the `gearscope` binary with `args`: (exit code, stdout, stderr). A signal counts as -1.
pub fn gearscope(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(binary())
        .args(args)
        // The binary's own temporaries stay under the build's tmp dir too.
        .env("TMPDIR", env!("CARGO_TARGET_TMPDIR"))
        .env(
            "XDG_CONFIG_HOME",
            std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gearscope-test-config"),
        )
        .output()
        .expect("runs gearscope");
    outcome(&out)
}

/// A finished process's (exit code, stdout, stderr). A signal counts as -1.
pub fn outcome(out: &std::process::Output) -> (i32, String, String) {
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// [`gearscope`] for the tests that read only the exit code and stderr.
pub fn gearscope_stderr(args: &[&str]) -> (i32, String) {
    let (code, _, err) = gearscope(args);
    (code, err)
}

/// A command line as a user types it, split at white space, with `rest` after it as it is
/// (paths, which may hold spaces).
pub fn argv<'a>(line: &'a str, rest: &[&'a str]) -> Vec<&'a str> {
    let mut args: Vec<&str> = line.split_whitespace().collect();
    args.extend_from_slice(rest);
    args
}

/// [`gearscope`] with the arguments [`argv`]`(line, rest)`.
pub fn gearscope_line(line: &str, rest: &[&str]) -> (i32, String, String) {
    gearscope(&argv(line, rest))
}

/// [`gearscope_stderr`] of `LINE --out DIR EXTRA…`, LINE split as [`argv`] splits it.
pub fn gearscope_into(line: &str, dir: &Path, extra: &[&str]) -> (i32, String) {
    let out = dir.display().to_string();
    let mut args = argv(line, &["--out", &out]);
    args.extend_from_slice(extra);
    gearscope_stderr(&args)
}

/// [`gearscope_line`]`(line, rest)`, which must exit with `code`: its stderr.
#[track_caller]
pub fn line_exits(code: i32, line: &str, rest: &[&str]) -> String {
    let (got, _, err) = gearscope_line(line, rest);
    assert_eq!(got, code, "{err}");
    err
}

/// [`gearscope_into`]`(line, dir, extra)`, which must exit with `code`: its stderr.
#[track_caller]
pub fn into_exits(code: i32, line: &str, dir: &Path, extra: &[&str]) -> String {
    let (got, err) = gearscope_into(line, dir, extra);
    assert_eq!(got, code, "{err}");
    err
}

/// Runs `line` once into `single` and as `shards` shards into `sharded`: every run succeeds.
#[track_caller]
pub fn single_and_shards(line: &str, single: &Path, sharded: &Path, shards: usize) {
    into_exits(0, line, single, &[]);
    for k in 0..shards {
        let (code, err) = gearscope_into(line, sharded, &["--shard", &format!("{k}/{shards}")]);
        assert_eq!(code, 0, "shard {k}: {err}");
    }
}

/// Asserts that `dir` holds no entry that `left_behind` picks (a temporary, a lock, an old
/// set); the failure message starts with `context`.
#[track_caller]
pub fn assert_none_left(dir: &Path, context: &str, left_behind: impl Fn(&str) -> bool) {
    let left = file_names_where(dir, left_behind);
    assert!(left.is_empty(), "{context}left behind: {left:?}");
}

/// `path` as a str (test paths are UTF-8).
pub fn s(path: &std::path::Path) -> &str {
    path.to_str().expect("UTF-8 test path")
}

/// The names of the entries of `dir`, in the order the system lists them.
pub fn file_names(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect()
}

/// The names of the entries of `dir` that `keep` keeps, in the order the system lists them.
pub fn file_names_where(dir: &Path, keep: impl Fn(&str) -> bool) -> Vec<String> {
    let mut names = file_names(dir);
    names.retain(|n| keep(n.as_str()));
    names
}

/// Runs `f` on a thread of its own, with its own copy of `path` (a FIFO's reader or writer).
pub fn on_thread<T: Send + 'static>(
    path: &Path,
    f: impl FnOnce(&Path) -> T + Send + 'static,
) -> std::thread::JoinHandle<T> {
    let path = path.to_path_buf();
    std::thread::spawn(move || f(&path))
}

/// Makes a FIFO at `path` (with mkfifo(1), as a user would).
pub fn mkfifo(path: &std::path::Path) {
    let ok = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs")
        .success();
    assert!(ok, "mkfifo {}", path.display());
}

/// [`run_gui`] of 20 frames that sets `export.dir` to `export_dir` at frame 5 and exports the
/// window at frame 10: (whether it succeeded, its stderr).
pub fn gui_export(dir: &Path, export_dir: &Path) -> (bool, String) {
    let set_dir = format!("frame=5:export.dir={}", s(export_dir));
    let out = run_gui(
        dir,
        &[
            "--no-state",
            "--frames",
            "20",
            "--script",
            &set_dir,
            "--script",
            "frame=10:export=window",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    (out.status.success(), err)
}

/// Runs `gearscope gui ARGS` under `xvfb-run -a` (or a display the caller already has), with
/// its configuration and runtime directories in `dir`.
pub fn run_gui(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    let bin = binary();
    let xvfb = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("xvfb-run"))
            .find(|p| p.is_file())
    });
    let mut cmd = match xvfb {
        Some(xvfb) => {
            let mut c = std::process::Command::new(xvfb);
            c.args(["-a", "-s", "-screen 0 1400x900x24"]).arg(&bin);
            c
        }
        None if std::env::var_os("DISPLAY").is_some() => std::process::Command::new(&bin),
        None => panic!(
            "no X server for the window test: install xvfb (apt-get install xvfb libxcursor1 \
             libxi6 libxkbcommon-x11-0) or run with DISPLAY set"
        ),
    };
    cmd.arg("gui")
        .args(args)
        .env("XDG_CONFIG_HOME", dir.join("config"))
        .env("XDG_RUNTIME_DIR", dir);
    // Two `xvfb-run -a` started at once can pick the same display number, and one X server
    // then fails to start: that is the harness, not the app, so it is tried again.
    let mut out = cmd.output().expect("running gearscope gui");
    for _ in 0..3 {
        if !String::from_utf8_lossy(&out.stderr).contains("Xvfb failed to start") {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
        out = cmd.output().expect("running gearscope gui");
    }
    out
}
