//! Issue #12.7: the edges of the numbers. Overflowing products passed the base-radius check
//! (NaN compares false), `1e-400` silently became 0, an integer key took `50.0` from `--set`
//! but not from a file, `1e309` was reported as `inf`, a huge value was echoed whole, a
//! non-UTF-8 file's reason was printed twice, and sweep options (max mesh order, an inverted
//! range) were not checked like parameters.
use gearscope_core::params::{ParamError, Params, DEFAULT_PARAMS_TOML};
use gearscope_core::sweep::SweepSpec;

fn set(overrides: &[&str]) -> Result<Params, ParamError> {
    let mut p = Params::default_set();
    p.apply_overrides(overrides).map(|()| p)
}

fn file_with(line_from: &str, line_to: &str) -> Result<Params, ParamError> {
    assert!(DEFAULT_PARAMS_TOML.contains(line_from), "{line_from}");
    Params::from_toml_str(&DEFAULT_PARAMS_TOML.replacen(line_from, line_to, 1))
}

#[test]
fn overflowing_base_radii_are_inconsistent_not_accepted() {
    let e = set(&["gear.rb1=1e307", "gear.rb2=1e307"]).expect_err("rb1·z2 ≠ rb2·z1");
    assert!(e.to_string().contains("rb1"), "{e}");
    // In the tooth ratio they are consistent, however large.
    set(&["gear.rb1=1e300", "gear.rb2=1.5e300"]).expect("50:75");
}

#[test]
fn numbers_an_f64_cannot_hold_are_refused_as_written() {
    for text in ["mesh.b=1e-400", "mesh.km=1e309"] {
        let e = set(&[text]).expect_err(text).to_string();
        let (key, value) = text.split_once('=').unwrap();
        assert!(e.contains(key) && e.contains(value), "{text}: {e}");
        assert!(!e.contains("= inf"), "reported as inf: {text}: {e}");
    }
    let e = file_with("b = 5.0e-5", "b = 1e-400")
        .expect_err("underflow")
        .to_string();
    assert!(e.contains("mesh.b") && e.contains("1e-400"), "{e}");
    // (The TOML reader refuses an overflowing literal itself, quoting the line.)
    let e = file_with("b = 5.0e-5", "b = 1e309")
        .expect_err("overflow")
        .to_string();
    assert!(e.contains("b = 1e309"), "{e}");
    // Zero written as zero is zero.
    assert_eq!(set(&["mesh.er=0"]).unwrap().mesh.er, 0.0);
    assert_eq!(set(&["mesh.er=0.0e-5"]).unwrap().mesh.er, 0.0);
}

#[test]
fn integer_keys_take_the_same_values_from_a_file_and_from_set() {
    let from_file = file_with("z1 = 50", "z1 = 50.0").is_ok();
    let from_set = set(&["gear.z1=50.0"]).is_ok();
    assert_eq!(from_file, from_set, "file: {from_file}, --set: {from_set}");
    assert!(!from_set, "50.0 is not an integer key's value");
    assert!(set(&["gear.z1=5e1"]).is_err());
    assert!(set(&["gear.z1=50", "gear.z2=75"]).is_ok());
}

#[test]
fn huge_values_are_not_echoed_whole() {
    let deep = format!("{}1{}", "[".repeat(100_000), "]".repeat(100_000));
    let text = format!("{DEFAULT_PARAMS_TOML}\n[gear2]\nx = {deep}\n");
    let e = Params::from_toml_str(&text)
        .expect_err("bad file")
        .to_string();
    assert!(e.len() < 2000, "a {} byte message", e.len());
    let long = format!("mesh.b={}", "9".repeat(100_000));
    let e = set(&[&long]).expect_err("too long").to_string();
    assert!(e.len() < 2000, "a {} byte message", e.len());
}

#[test]
fn a_non_utf8_file_says_why_once() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("latin1.toml");
    std::fs::write(&path, b"[gear]\nz1 = 50 # \xe9\n").unwrap();
    let e = Params::from_file(&path).expect_err("not UTF-8");
    // The whole chain as a user sees it (anyhow's `{:#}` prints every source).
    let mut chain = e.to_string();
    let mut src = std::error::Error::source(&e);
    while let Some(s) = src {
        chain.push_str(&format!(": {s}"));
        src = s.source();
    }
    assert!(chain.contains("UTF-8"), "{chain}");
    assert_eq!(chain.matches("UTF-8").count(), 1, "{chain}");
}

#[test]
fn sweep_options_are_checked_like_parameters() {
    let p = Params::default_set();
    let mut s = SweepSpec::omega_default(1000.0, 2000.0, 3);
    s.waterfall_max_mesh_order = -1.0;
    let e = s.validate(&p).expect_err("negative order").to_string();
    assert!(e.contains("max-mesh-order") && e.contains("-1"), "{e}");
    let s = SweepSpec::omega_default(2000.0, 1000.0, 3);
    let e = s.validate(&p).expect_err("inverted").to_string();
    assert!(e.contains("--down"), "{e}");
    let mut s = SweepSpec::omega_default(1000.0, 2000.0, 3);
    s.down = true;
    assert_eq!(s.values(), vec![2000.0, 1500.0, 1000.0]);
    s.validate(&p)
        .expect("a downward sweep is from <= to with down");
    let s = SweepSpec::new("options.gravity_at_mass_center", 0.0, 1.0, 2);
    assert!(s.validate(&p).is_err(), "a boolean key is not swept");
}

/// Review of #12: an inline table is read as written too.
#[test]
fn inline_tables_are_checked_like_lines() {
    let text = DEFAULT_PARAMS_TOML.replacen("rho1 = 1.0e-5", "rho1 = 1e-400", 1);
    assert!(Params::from_toml_str(&text).is_err());
    let start = DEFAULT_PARAMS_TOML.find("[gear]").unwrap();
    let end = DEFAULT_PARAMS_TOML.find("[mesh]").unwrap();
    let inline = "[gear]\n".to_string();
    let body: Vec<String> = DEFAULT_PARAMS_TOML[start + 6..end]
        .lines()
        .filter_map(|l| l.split('#').next())
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|l| l.replace("rho1 = 1.0e-5", "rho1 = 1e-400"))
        .collect();
    let text = format!(
        "{}gear2 = {{ {} }}\n{}",
        &DEFAULT_PARAMS_TOML[..start],
        body.join(", "),
        &DEFAULT_PARAMS_TOML[end..]
    );
    let e = Params::from_toml_str(&text)
        .expect_err("inline table with 1e-400")
        .to_string();
    assert!(e.contains("1e-400"), "{e}");
    let _ = inline;
}
