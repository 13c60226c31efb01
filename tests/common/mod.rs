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
        let dir = std::env::temp_dir().join(format!("gearscope-test-xdg-{}", std::process::id()));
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

/// A fresh, empty directory of this test process under the system temp dir.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("gearscope-test-{}-{name}", std::process::id()));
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
        .env(
            "XDG_CONFIG_HOME",
            std::env::temp_dir().join("gearscope-test-config"),
        )
        .output()
        .expect("runs gearscope");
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

/// Runs `gearscope gui ARGS` under `xvfb-run -a` (or a display the caller already has), with
/// its configuration and runtime directories in `dir`.
pub fn run_gui(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    let bin = env!("CARGO_BIN_EXE_gearscope");
    let xvfb = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("xvfb-run"))
            .find(|p| p.is_file())
    });
    let mut cmd = match xvfb {
        Some(xvfb) => {
            let mut c = std::process::Command::new(xvfb);
            c.args(["-a", "-s", "-screen 0 1400x900x24", bin]);
            c
        }
        None if std::env::var_os("DISPLAY").is_some() => std::process::Command::new(bin),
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
