//! Shared helpers of the integration tests.
#![allow(dead_code)]

use gearscope_core::params::Params;

pub fn defaults() -> Params {
    Params::default_set()
}

/// Parameters with overrides applied (panics on a bad override: test input, not user input).
pub fn with(overrides: &[&str]) -> Params {
    let mut p = Params::default_set();
    p.apply_overrides(overrides).expect("valid test overrides");
    p
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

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
