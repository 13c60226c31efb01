//! What a parameter file gets for the mesh stiffness, the gear geometry and the reduced models
//! (issue #23): every refusal names the key, the value and what is allowed, nothing panics;
//! what the geometry derives (base radii, contact ratio, ISO 6336-1 mesh stiffness) equals the
//! standard formulas evaluated here; each kind of set survives writing and reading back.
//!
//! Method: files are the embedded default with lines left out or added (`default_file`), or
//! small reduced-model files written out in full.

use gearscope_core::mesh::{MeshStiffnessSpec, StiffnessKind, StiffnessShape};
use gearscope_core::model::ModelKind;
use gearscope_core::params::{Params, DEFAULT_PARAMS_TOML};
use std::f64::consts::PI;

/// The default file without the keys in `drop` (any section), with `gear_lines` added to its
/// `[gear]` table and `extra` appended.
fn default_file(drop: &[&str], gear_lines: &[&str], extra: &str) -> String {
    let mut out = String::new();
    for line in DEFAULT_PARAMS_TOML.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        if line.contains('=') && drop.contains(&key) {
            continue;
        }
        out.push_str(line);
        out.push('\n');
        if line.trim() == "[gear]" {
            for added in gear_lines {
                out.push_str(added);
                out.push('\n');
            }
        }
    }
    out.push_str(extra);
    out
}

/// The message of a refused file (it must be refused).
#[track_caller]
fn refusal(text: &str) -> String {
    match Params::from_toml_str(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[track_caller]
fn assert_names(message: &str, needles: &[&str]) {
    for needle in needles {
        assert!(message.contains(needle), "`{needle}` not in: {message}");
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

const GEOMETRY_GIVEN: &[&str] = &["addendum_coef = 1.0"];

// ---- mesh stiffness ----

#[test]
fn stiffness_not_positive_somewhere_names_the_key_and_where() {
    // 1 + 1.2 cos ψ has its minimum −0.2 at ψ = π (0.5 cycles); 1 + 1.0 cos ψ reaches 0 there.
    let message = refusal(&default_file(
        &[],
        &[],
        "\n[mesh_stiffness]\nkind = \"fourier\"\ncos = [1.2]\n",
    ));
    assert_names(&message, &["mesh_stiffness.cos", "1.2", "-0.200", "0.500"]);
    let message = refusal(&default_file(
        &[],
        &[],
        "\n[mesh_stiffness]\nkind = \"fourier\"\ncos = [1.0]\n",
    ));
    assert_names(&message, &["mesh_stiffness.cos", "0.500", "> 0"]);
    // A sine alone: 1 + 1.5 sin ψ is −0.5 at ψ = 3π/2 (0.75 cycles); the key named is the one
    // that holds the offending harmonic.
    let message = refusal(&default_file(
        &[],
        &[],
        "\n[mesh_stiffness]\nkind = \"fourier\"\nsin = [1.5]\n",
    ));
    assert_names(&message, &["mesh_stiffness.sin", "-0.500", "0.750"]);
    // Just positive is accepted, its minimum where the closed form puts it.
    let p = Params::from_toml_str(&default_file(
        &[],
        &[],
        "\n[mesh_stiffness]\nkind = \"fourier\"\ncos = [0.99]\n",
    ))
    .expect("1 + 0.99 cos ψ > 0");
    let extremes = p.stiffness_shape().extremes();
    assert!((extremes.min - 0.01).abs() < 1e-9 && (extremes.min_at_cycles - 0.5).abs() < 1e-6);
    assert!((extremes.max - 1.99).abs() < 1e-9);
}

#[test]
fn contact_ratio_outside_its_range_is_refused() {
    for (value, echoed) in [("2.6", "2.6"), ("1.0", "1"), ("0.5", "0.5")] {
        let text = default_file(
            &[],
            &[],
            &format!("\n[mesh_stiffness]\nkind = \"rectangular\"\ncontact_ratio = {value}\n"),
        );
        assert_names(
            &refusal(&text),
            &["mesh_stiffness.contact_ratio", echoed, "(1, 2.5]"],
        );
        let mut p = Params::default_set();
        let set = format!("mesh_stiffness.contact_ratio={value}");
        let e = p
            .apply_overrides(&["mesh_stiffness.kind=rectangular", set.as_str()])
            .expect_err("refused")
            .to_string();
        assert_names(&e, &["mesh_stiffness.contact_ratio", echoed, "(1, 2.5]"]);
    }
    // The shape itself refuses it too (a set built in code), with the same key and range.
    let spec = MeshStiffnessSpec {
        kind: StiffnessKind::Rectangular,
        contact_ratio: 2.6,
        ..MeshStiffnessSpec::default()
    };
    let e = StiffnessShape::of(&spec).expect_err("ε = 2.6 refused");
    assert_eq!(e.key, "mesh_stiffness.contact_ratio");
    assert_names(&e.to_string(), &["2.6", "(1, 2.5]"]);
    // The ends of the range: 2.5 is in, just above 1 is in.
    for value in ["2.5", "1.0001"] {
        let text = default_file(
            &[],
            &[],
            &format!("\n[mesh_stiffness]\nkind = \"rectangular\"\ncontact_ratio = {value}\n"),
        );
        Params::from_toml_str(&text).unwrap_or_else(|e| panic!("ε = {value}: {e}"));
    }
}

/// An inline stiffness table.
fn table_file(phases: &[f64], k: &[f64]) -> String {
    let list = |xs: &[f64]| {
        let items: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", items.join(", "))
    };
    default_file(
        &[],
        &[],
        &format!(
            "\n[mesh_stiffness]\nkind = \"table\"\ntable_phase = {}\ntable_k = {}\n",
            list(phases),
            list(k)
        ),
    )
}

#[test]
fn table_with_too_few_points_is_refused() {
    let message = refusal(&table_file(
        &[0.0, 0.2, 0.4, 0.6, 0.8],
        &[1e8, 2e8, 2e8, 1e8, 1e8],
    ));
    assert_names(
        &message,
        &["mesh_stiffness.table", "5 points", "at least 8"],
    );
    // Eight is enough.
    let phases: Vec<f64> = (0..8).map(|i| i as f64 / 8.0).collect();
    let k = [1e8, 1e8, 2e8, 2e8, 2e8, 1e8, 1e8, 1e8];
    Params::from_toml_str(&table_file(&phases, &k)).expect("an 8-point table");
}

#[test]
fn table_that_is_not_periodic_is_refused() {
    let mut phases: Vec<f64> = (0..9).map(|i| i as f64 / 10.0).collect();
    phases.push(1.0);
    let mut k = vec![1e8, 1e8, 2e8, 2e8, 2e8, 1e8, 1e8, 1e8, 1e8];
    // The period's end point must repeat k(0): 1.5e8 is another value.
    k.push(1.5e8);
    let message = refusal(&table_file(&phases, &k));
    assert_names(
        &message,
        &[
            "mesh_stiffness.table",
            "not periodic",
            "150000000",
            "100000000",
        ],
    );
    k[9] = 1e8;
    Params::from_toml_str(&table_file(&phases, &k)).expect("a periodic table");
}

#[test]
fn table_file_that_does_not_exist_is_named() {
    // A path in this build's tmp dir that nothing creates.
    let path = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "gearscope-test-{}-no-such-stiffness-table.csv",
        std::process::id()
    ));
    assert!(!path.exists());
    let shown = path.display().to_string();
    let message = refusal(&default_file(
        &[],
        &[],
        &format!("\n[mesh_stiffness]\nkind = \"table\"\nfile = \"{shown}\"\n"),
    ));
    assert_names(&message, &["mesh_stiffness.file", shown.as_str()]);
    // It is a stiffness table that could not be read, not the parameter file.
    assert!(!message.contains("parameter file"), "{message}");
}

#[test]
fn unknown_stiffness_kind_is_refused() {
    let message = refusal(&default_file(
        &[],
        &[],
        "\n[mesh_stiffness]\nkind = \"triangular\"\n",
    ));
    assert_names(
        &message,
        &[
            "mesh_stiffness.kind",
            "triangular",
            "rectangular",
            "fourier",
        ],
    );
}

// ---- gear geometry ----

/// Transverse contact ratio of external spur gears cut by the standard rack (h_a* = 1) with
/// shifts x1 and x2 = −x1, so that the working centre distance is the reference one
/// a = r1 + r2 and α_w = α: ε_α = (√(r_a1² − r_b1²) + √(r_a2² − r_b2²) − a sin α)/(π m cos α)
/// with r = m z/2, r_b = r cos α, r_a = r + m (1 + x) (e.g. Niemann & Winter, Maschinenelemente
/// II, or ISO 21771's length of the path of contact over the base pitch).
fn contact_ratio(z1: u32, z2: u32, module: f64, alpha: f64, x1: f64) -> f64 {
    let (r1, r2) = (module * z1 as f64 / 2.0, module * z2 as f64 / 2.0);
    let (rb1, rb2) = (r1 * alpha.cos(), r2 * alpha.cos());
    let (ra1, ra2) = (r1 + module * (1.0 + x1), r2 + module * (1.0 - x1));
    let path =
        (ra1 * ra1 - rb1 * rb1).sqrt() + (ra2 * ra2 - rb2 * rb2).sqrt() - (r1 + r2) * alpha.sin();
    path / (PI * module * alpha.cos())
}

/// ISO 6336-1:2006 method B mean mesh stiffness of a spur pair [N/m]: q′ = C1 + C2/z1 + C3/z2 +
/// C4 x1 + C5 x1/z1 + C6 x2 + C7 x2/z2 + C8 x1² + C9 x2² [mm µm/N] with the standard's
/// C1..C9 = 0.04723, 0.15551, 0.25791, −0.00635, −0.11654, −0.00193, −0.24188, 0.00529,
/// 0.00182; c′ = C_M C_R C_B / q′ with C_M = 0.8, C_R = 1 and C_B = (1 + 0.5 (1.2 − h_f*))
/// (1 − 0.02 (20° − α)); c_γα = c′ (0.75 ε + 0.25) [N/(mm µm)]; k = c_γα · b [mm] [N/µm].
fn iso_mesh_stiffness(z1: u32, z2: u32, x1: f64, x2: f64, eps: f64, alpha: f64, b_m: f64) -> f64 {
    let (z1, z2) = (z1 as f64, z2 as f64);
    let q = 0.04723 + 0.15551 / z1 + 0.25791 / z2
        - 0.00635 * x1
        - 0.11654 * x1 / z1
        - 0.00193 * x2
        - 0.24188 * x2 / z2
        + 0.00529 * x1 * x1
        + 0.00182 * x2 * x2;
    let dedendum = 1.25;
    let basic_rack = (1.0 + 0.5 * (1.2 - dedendum)) * (1.0 - 0.02 * (20.0 - alpha.to_degrees()));
    let single = 0.8 * 1.0 * basic_rack / q;
    let mesh = single * (0.75 * eps + 0.25);
    // N/(mm µm) × mm = N/µm = 1e6 N/m.
    mesh * (b_m * 1e3) * 1e6
}

#[test]
fn geometry_given_derives_the_base_radii() {
    let p = Params::from_toml_str(&default_file(&["rb1", "rb2"], GEOMETRY_GIVEN, ""))
        .expect("geometry without base radii");
    assert!(p.from_geometry.given && !p.from_geometry.km);
    let g = &p.gear;
    assert_eq!((g.z1, g.z2), (50, 75));
    let alpha = g.pressure_angle;
    assert!((alpha - 20f64.to_radians()).abs() < 1e-15);
    for (rb, z) in [(g.rb1, g.z1), (g.rb2, g.z2)] {
        let expected = g.module * z as f64 * alpha.cos() / 2.0;
        assert!(rel(rb, expected) < 1e-14, "{rb} vs {expected}");
    }
    // The mean stiffness the file gives stays the file's.
    assert_eq!(p.mesh.km, Params::default_set().mesh.km);
}

#[test]
fn base_radius_that_disagrees_with_the_geometry_is_refused() {
    let message = refusal(&default_file(
        &["rb1", "rb2"],
        &["addendum_coef = 1.0", "rb1 = 0.0189"],
        "",
    ));
    // The given value and the geometry's, m z1 cos α / 2 = 0.0187938524… m.
    let derived = 0.0008 * 50.0 * 20f64.to_radians().cos() / 2.0;
    assert!((derived - 0.018_793_852_4).abs() < 1e-10);
    assert_names(&message, &["gear.rb1", "0.0189", "0.0187938524"]);
    // Agreeing base radii are accepted.
    Params::from_toml_str(&default_file(&[], GEOMETRY_GIVEN, "")).expect("agreeing radii");
}

#[test]
fn rectangular_stiffness_takes_the_geometry_contact_ratio() {
    let eps = contact_ratio(50, 75, 0.0008, 20f64.to_radians(), 0.0);
    // The textbook value for 50/75 teeth at 20°: about 1.786.
    assert!((eps - 1.786).abs() < 1e-3, "{eps}");
    let rectangular = "\n[mesh_stiffness]\nkind = \"rectangular\"\n";
    let p = Params::from_toml_str(&default_file(&["rb1", "rb2"], GEOMETRY_GIVEN, rectangular))
        .expect("rectangular from the geometry");
    assert!(p.from_geometry.contact_ratio);
    assert!(
        rel(p.mesh_stiffness.contact_ratio, eps) < 1e-12,
        "{} vs {eps}",
        p.mesh_stiffness.contact_ratio
    );
    match p.stiffness_shape() {
        StiffnessShape::Rectangular {
            contact_ratio,
            centre,
        } => assert!(rel(contact_ratio, eps) < 1e-12 && centre == 0.0),
        other => panic!("{other:?}"),
    }
    // A contact ratio given beside the geometry must be the geometry's (to 4 digits it is).
    let text = |value: &str| {
        default_file(
            &["rb1", "rb2"],
            GEOMETRY_GIVEN,
            &format!("{rectangular}contact_ratio = {value}\n"),
        )
    };
    assert_names(
        &refusal(&text("1.6")),
        &["mesh_stiffness.contact_ratio", "1.6", "1.78593"],
    );
    Params::from_toml_str(&text("1.786")).expect("ε to four digits");
}

#[test]
fn undercut_pinion_is_refused_with_its_tooth_count() {
    // z_min = 2 h_a*/sin²α = 17.1 at 20°: 16 teeth are undercut, 18 are not.
    let z_min = 2.0 / 20f64.to_radians().sin().powi(2);
    assert!((z_min - 17.1).abs() < 0.01);
    let text = |z1: &str| default_file(&["rb1", "rb2", "z1"], &["addendum_coef = 1.0", z1], "");
    assert_names(&refusal(&text("z1 = 16")), &["gear.z1", "16", "17"]);
    let p = Params::from_toml_str(&text("z1 = 18")).expect("18 teeth");
    assert_eq!(p.gear.z1, 18);
}

#[test]
fn mean_stiffness_left_out_is_iso_6336() {
    let alpha = 20f64.to_radians();
    for (x1, gear_lines) in [
        (0.0, &["addendum_coef = 1.0"][..]),
        (0.2, &["shift1 = 0.2", "shift2 = -0.2"][..]),
    ] {
        let p = Params::from_toml_str(&default_file(&["rb1", "rb2", "km"], gear_lines, ""))
            .expect("geometry without km");
        assert!(p.from_geometry.km);
        let eps = contact_ratio(50, 75, 0.0008, alpha, x1);
        let expected = iso_mesh_stiffness(50, 75, x1, -x1, eps, alpha, 0.008);
        eprintln!("x1 = {x1}: ε {eps}, k {} vs {expected}", p.mesh.km);
        assert!(
            rel(p.mesh.km, expected) < 1e-12,
            "x1 = {x1}: {} vs {expected}",
            p.mesh.km
        );
    }
}

#[test]
fn derived_values_cannot_be_overridden() {
    let mut p = Params::from_toml_str(&default_file(&["rb1", "rb2", "km"], GEOMETRY_GIVEN, ""))
        .expect("geometry without km");
    let before = p.clone();
    for set in ["gear.rb1=0.0188", "gear.rb2=0.0282", "mesh.km=3e8"] {
        let key = set.split('=').next().unwrap_or("");
        let e = p.apply_overrides(&[set]).expect_err("refused").to_string();
        assert_names(&e, &[key, "geometry"]);
    }
    assert_eq!(p, before, "a refused override changed the set");
    // The geometry itself can be changed, and what follows from it follows.
    p.apply_overrides(&["gear.z1=60"]).expect("z1 = 60");
    assert!(rel(p.gear.rb1, 0.0008 * 60.0 * 20f64.to_radians().cos() / 2.0) < 1e-14);
}

// ---- reduced models ----

const SDOF: &str = "[sdof]\nzeta = 0.05\nf_mean = 0.1\nf_alt = 0.1\nforcing = \"te\"\n";
const DUFFING: &str = "[duffing]\nzeta = 0.05\nalpha = 1.0\ngamma = 0.1\nforce = 0.3\n";

#[test]
fn sdof_file_with_a_gear_pair_key_is_refused() {
    for (section, key) in [
        ("gear", "z1 = 20"),
        ("mesh", "cm = 1.0"),
        ("load", "Tdm = 1.0"),
    ] {
        let message = refusal(&format!("{SDOF}[{section}]\n{key}\n"));
        let name = format!("{section}.{}", key.split(' ').next().unwrap_or(""));
        assert_names(&message, &[name.as_str(), "4-DOF", "[sdof]"]);
    }
    // A key of no table is named with what the table takes.
    assert_names(&refusal(&format!("{SDOF}km = 3.0\n")), &["sdof.km", "zeta"]);
}

#[test]
fn one_reduced_model_per_set() {
    assert_names(
        &refusal(&format!("{SDOF}{DUFFING}")),
        &["[sdof]", "[duffing]"],
    );
}

#[test]
fn missing_and_bad_sdof_keys_are_named() {
    let message = refusal("[sdof]\nf_mean = 0.1\nf_alt = 0.1\nforcing = \"te\"\n");
    assert_names(&message, &["sdof.zeta", "missing"]);
    let message = refusal("[sdof]\nzeta = -0.05\nf_mean = 0.1\nf_alt = 0.1\n");
    assert_names(&message, &["sdof.zeta", "-0.05", ">= 0"]);
    let message = refusal("[sdof]\nzeta = 0.05\nf_mean = 0.1\nf_alt = 0.1\nforcing = \"tee\"\n");
    assert_names(&message, &["sdof.forcing", "tee", "\"te\"", "\"force\""]);
    // Not a string: the value is echoed all the same.
    let message = refusal("[sdof]\nzeta = 0.05\nf_mean = 0.1\nf_alt = 0.1\nforcing = 3\n");
    assert_names(&message, &["sdof.forcing", "3", "\"te\""]);
}

#[test]
fn overrides_of_the_other_model_are_refused() {
    let mut gear_pair = Params::default_set();
    let e = gear_pair
        .apply_overrides(&["sdof.zeta=0.1"])
        .expect_err("refused")
        .to_string();
    assert_names(&e, &["sdof.zeta", "--model sdof"]);
    let mut sdof = Params::preset("ks1990").expect("preset");
    let before = sdof.clone();
    for (set, needles) in [
        ("mesh.b=0.5", &["mesh.b", "4-DOF"][..]),
        ("gear.z1=20", &["gear.z1", "4-DOF"][..]),
        ("duffing.alpha=2", &["duffing.alpha", "sdof"][..]),
    ] {
        let e = sdof
            .apply_overrides(&[set])
            .expect_err("refused")
            .to_string();
        assert_names(&e, needles);
    }
    assert_eq!(sdof, before);
    // Its own keys are set, and the equivalent gear pair follows (cm = 2ζ).
    sdof.apply_overrides(&["sdof.zeta=0.02"]).expect("own key");
    assert!((sdof.mesh.cm - 0.04).abs() < 1e-15);
}

#[test]
fn every_kind_of_set_survives_writing_and_reading() {
    let mut table_phase = String::new();
    let mut table_k = String::new();
    for i in 0..12 {
        let phase = i as f64 / 12.0;
        let k = 3e8 * (1.0 + 0.3 * (2.0 * PI * phase).sin());
        let sep = if i == 0 { "" } else { ", " };
        table_phase.push_str(&format!("{sep}{phase:?}"));
        table_k.push_str(&format!("{sep}{k:?}"));
    }
    let sets: Vec<(&str, Params)> = vec![
        ("ks1990", Params::preset("ks1990").expect("preset")),
        ("sdof-tvms", Params::preset("sdof-tvms").expect("preset")),
        ("duffing", Params::preset("duffing").expect("preset")),
        (
            "rectangular gear pair",
            Params::from_toml_str(&default_file(
                &[],
                &[],
                "\n[mesh_stiffness]\nkind = \"rectangular\"\ncontact_ratio = 1.6\nphase = 0.25\n",
            ))
            .expect("rectangular"),
        ),
        (
            "rectangular sdof",
            Params::from_toml_str(&format!(
                "{SDOF}[mesh_stiffness]\nkind = \"rectangular\"\ncontact_ratio = 1.6\n"
            ))
            .expect("rectangular sdof"),
        ),
        (
            "table with transmission-error harmonics",
            Params::from_toml_str(&default_file(
                &[],
                &[],
                &format!(
                    "\n[mesh_stiffness]\nkind = \"table\"\ntable_phase = [{table_phase}]\n\
                     table_k = [{table_k}]\n\n[transmission_error]\namplitude = [1e-6]\n\
                     phase = [0.3]\n"
                ),
            ))
            .expect("table"),
        ),
        (
            "geometry given, km derived",
            Params::from_toml_str(&default_file(&["rb1", "rb2", "km"], GEOMETRY_GIVEN, ""))
                .expect("geometry"),
        ),
    ];
    for (name, p) in sets {
        let text = p.to_toml_string();
        let back = Params::from_toml_str(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(back, p, "{name}:\n{text}");
        assert_eq!(back.to_toml_string(), text, "{name}");
    }
}

#[test]
fn models_check_their_parameter_sets() {
    let gear_pair = Params::default_set();
    let ks1990 = Params::preset("ks1990").expect("preset");
    let duffing = Params::preset("duffing").expect("preset");
    let e = ModelKind::Sdof
        .check_params(&gear_pair)
        .expect_err("a gear pair is not an sdof set")
        .to_string();
    assert_names(&e, &["--model sdof", "[sdof]"]);
    for kind in [
        ModelKind::LateralTorsional,
        ModelKind::Torsional,
        ModelKind::Duffing,
    ] {
        let e = kind
            .check_params(&ks1990)
            .expect_err("ks1990 is the sdof model")
            .to_string();
        assert_names(&e, &["--model sdof", kind.name()]);
    }
    assert!(ModelKind::Sdof.check_params(&ks1990).is_ok());
    assert!(ModelKind::Duffing.check_params(&duffing).is_ok());
    assert!(ModelKind::LateralTorsional.check_params(&gear_pair).is_ok());
    assert!(ModelKind::Sdof.check_params(&duffing).is_err());
}
