//! Every kind of bad parameter input gives an error naming the key, the value and what is allowed.
use gearscope_core::params::{Params, DEFAULT_PARAMS_TOML, FIELDS};

fn err_of(text: &str) -> String {
    match Params::from_toml_str(text) {
        Ok(_) => panic!("accepted bad input:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn replace_line(key: &str, new_value: &str) -> String {
    DEFAULT_PARAMS_TOML
        .lines()
        .map(|l| {
            if l.trim_start().starts_with(&format!("{key} "))
                || l.trim_start().starts_with(&format!("{key}="))
            {
                format!("{key} = {new_value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn default_file_parses_and_round_trips() {
    let p = Params::from_toml_str(DEFAULT_PARAMS_TOML).expect("default set");
    let again = Params::from_toml_str(&p.to_toml_string()).expect("written set");
    assert_eq!(p, again);
    // 36 keys of the paper's pair, 4 of the tooth geometry, 2 of the rectangular mesh
    // stiffness and 7 of the reduced models.
    assert_eq!(FIELDS.len(), 49);
}

#[test]
fn unknown_key_is_named_with_allowed_keys() {
    let text = DEFAULT_PARAMS_TOML.replace("[mesh]\n", "[mesh]\nbacklash = 1e-5\n");
    let e = err_of(&text);
    assert!(
        e.contains("mesh.backlash") && e.contains("km") && e.contains("er"),
        "{e}"
    );
}

#[test]
fn unknown_section_is_named() {
    let e = err_of(&format!("{DEFAULT_PARAMS_TOML}\n[extra]\nx = 1\n"));
    assert!(e.contains("[extra]"), "{e}");
}

#[test]
fn missing_key_is_named() {
    let text: String = DEFAULT_PARAMS_TOML
        .lines()
        .filter(|l| !l.starts_with("ks2 "))
        .collect::<Vec<_>>()
        .join("\n");
    let e = err_of(&text);
    assert!(e.contains("support.ks2") && e.contains("missing"), "{e}");
}

#[test]
fn non_finite_negative_and_zero_values() {
    for (key, path, value, allowed) in [
        ("km", "mesh.km", "nan", "> 0"),
        ("km", "mesh.km", "0.0", "> 0"),
        ("b", "mesh.b", "-1e-5", ">= 0"),
        ("m1", "gear.m1", "inf", "> 0"),
        ("cs1", "support.cs1", "-3.0", ">= 0"),
        (
            "pressure_angle",
            "gear.pressure_angle",
            "2.0",
            "open interval",
        ),
    ] {
        let e = err_of(&replace_line(key, value));
        assert!(
            e.contains(path) && e.contains(allowed),
            "{path}={value}: {e}"
        );
        let shown = value
            .parse::<f64>()
            .map(|x| x.to_string())
            .unwrap_or_default();
        assert!(e.contains(&shown), "value {shown} missing in: {e}");
    }
}

#[test]
fn tooth_counts_must_be_positive_integers() {
    let e = err_of(&replace_line("z1", "50.5"));
    assert!(e.contains("gear.z1") && e.contains("integer"), "{e}");
    let e = err_of(&replace_line("z2", "0"));
    assert!(e.contains("gear.z2") && e.contains("integer"), "{e}");
}

#[test]
fn base_radii_must_follow_tooth_ratio() {
    let e = err_of(&replace_line("rb2", "0.03"));
    assert!(
        e.contains("rb1*z2") && e.contains("rb2*z1") && e.contains("1e-9"),
        "{e}"
    );
}

#[test]
fn wrong_type_is_named() {
    let e = err_of(&replace_line("gravity_at_mass_center", "1"));
    assert!(
        e.contains("options.gravity_at_mass_center") && e.contains("true or false"),
        "{e}"
    );
}

#[test]
fn overrides_are_checked_like_the_file() {
    let mut p = Params::default_set();
    p.apply_overrides(&["mesh.b=3e-5", "options.mesh_damping_in_backlash=false"])
        .expect("valid");
    assert_eq!(p.mesh.b, 3e-5);
    assert!(!p.options.mesh_damping_in_backlash);
    for (text, needle) in [
        ("mesh.b=-1", "mesh.b"),
        ("mesh.bb=1", "mesh.bb"),
        ("mesh.b", "section.key=value"),
        ("mesh.b=abc", "abc"),
        ("gear.z1=2.5", "gear.z1"),
        ("nosuch.key=1", "nosuch.key"),
    ] {
        let mut p = Params::default_set();
        let e = p.apply_overrides(&[text]).expect_err(text).to_string();
        assert!(e.contains(needle), "{text}: {e}");
    }
}
