//! Expected values come from closed forms, a published worked example, or the formulas
//! evaluated independently in Python (a bisection for α_w, no code shared with this module).

use super::*;

const MM: f64 = 1e-3;

fn deg(angle_deg: f64) -> f64 {
    angle_deg.to_radians()
}

/// A standard 20° pair with module 1 mm and face width 10 mm.
fn pair(z1: u32, z2: u32) -> GearGeometry {
    GearGeometry::standard(z1, z2, 1.0 * MM, deg(20.0), 10.0 * MM)
}

fn shifted(z1: u32, z2: u32, shift1: f64, shift2: f64) -> GearGeometry {
    GearGeometry {
        shift1,
        shift2,
        ..pair(z1, z2)
    }
}

fn close(got: f64, want: f64, rel: f64) -> bool {
    (got - want).abs() <= rel * want.abs()
}

/// The textbook transverse contact ratio of standard gears at the standard centre distance,
/// in tooth counts only (the module cancels):
/// ε = [√((z1 + 2)² − (z1 cos α)²) + √((z2 + 2)² − (z2 cos α)²) − (z1 + z2) sin α] / (2π cos α),
/// as in Dudley's Handbook of Practical Gear Design and Shigley's Mechanical Engineering
/// Design (contact ratio).
fn standard_contact_ratio(z1: f64, z2: f64, alpha: f64) -> f64 {
    let (c, s) = (alpha.cos(), alpha.sin());
    (((z1 + 2.0).powi(2) - (z1 * c).powi(2)).sqrt()
        + ((z2 + 2.0).powi(2) - (z2 * c).powi(2)).sqrt()
        - (z1 + z2) * s)
        / (2.0 * PI * c)
}

#[test]
fn contact_ratio_of_standard_20_20_pair_is_the_textbook_1_557() {
    let report = pair(20, 20).derived().unwrap();
    // Python, closed form above: 1.5568383033751576.
    assert!(
        close(report.contact_ratio, 1.5568383033751576, 1e-12),
        "{}",
        report.contact_ratio
    );
    assert!(close(
        report.contact_ratio,
        standard_contact_ratio(20.0, 20.0, deg(20.0)),
        1e-12
    ));
    assert!(close(report.centre_distance_m, 20.0 * MM, 1e-12));
    assert!(close(report.working_pressure_angle_rad, deg(20.0), 1e-12));
}

#[test]
fn contact_ratio_of_the_default_pair_50_75_module_0_8_mm() {
    let geometry = GearGeometry::standard(50, 75, 0.8 * MM, deg(20.0), 8.0 * MM);
    let report = geometry.derived().unwrap();
    // Python, closed form above: 1.7859367959969255.
    assert!(
        close(report.contact_ratio, 1.7859367959969255, 1e-12),
        "{}",
        report.contact_ratio
    );
    // The base radii of assets/default-params.toml (rb = m z cos α / 2, computed there).
    assert!(close(report.base_radius_m[0], 0.018793852415718168, 1e-14));
    assert!(close(report.base_radius_m[1], 0.028190778623577255, 1e-14));
    assert!(close(
        report.base_pitch_m,
        PI * 0.8 * MM * deg(20.0).cos(),
        1e-14
    ));
    assert!(close(
        report.length_of_action_m,
        report.contact_ratio * report.base_pitch_m,
        1e-12
    ));
}

#[test]
fn contact_ratio_follows_the_closed_form_over_many_standard_pairs() {
    for (z1, z2) in [(18, 18), (25, 25), (20, 40), (30, 60), (40, 100), (50, 75)] {
        for alpha_deg in [20.0, 22.5, 25.0] {
            let geometry = GearGeometry {
                pressure_angle_rad: deg(alpha_deg),
                ..pair(z1, z2)
            };
            let report = geometry.derived().unwrap();
            let want = standard_contact_ratio(f64::from(z1), f64::from(z2), deg(alpha_deg));
            assert!(
                close(report.contact_ratio, want, 1e-12),
                "{z1}/{z2} at {alpha_deg}°"
            );
        }
    }
}

#[test]
fn working_pressure_angle_and_centre_distance_match_khk_worked_example() {
    // KHK (Kohara Gear), Gear Technical Reference, profile-shifted spur gear pair:
    // m = 3 mm, α = 20°, z = 12/24, x = 0.6/0.36 gives inv α_w = 0.034316,
    // α_w = 26.0886° and a = 56.4999 mm.
    let geometry = GearGeometry {
        module_m: 3.0 * MM,
        ..shifted(12, 24, 0.6, 0.36)
    };
    let report = geometry.derived().unwrap();
    let alpha_w_deg = report.working_pressure_angle_rad.to_degrees();
    assert!((alpha_w_deg - 26.0886).abs() < 5e-5, "α_w = {alpha_w_deg}°");
    assert!((involute(report.working_pressure_angle_rad) - 0.034316).abs() < 5e-7);
    assert!((report.centre_distance_m - 56.4999 * MM).abs() < 1e-4 * MM);
}

#[test]
fn inverse_involute_undoes_the_involute() {
    for i in 1..=140_u32 {
        let angle = 0.01 * f64::from(i);
        let back = inverse_involute(involute(angle)).unwrap();
        let tolerance = if angle < 0.05 { 1e-10 } else { 1e-13 };
        assert!((back - angle).abs() <= tolerance * angle, "{angle}: {back}");
    }
    assert_eq!(inverse_involute(0.0), Some(0.0));
    assert_eq!(inverse_involute(-1e-3), None);
    assert_eq!(inverse_involute(f64::NAN), None);
    assert_eq!(inverse_involute(f64::INFINITY), None);
}

#[test]
fn tip_thickness_of_a_standard_20_tooth_gear() {
    // s_a = 2 r_a [π/(2z) + inv α − inv α_a], cos α_a = r_b/r_a; Python: 0.6948799845712429 mm.
    let report = pair(20, 20).derived().unwrap();
    assert!(close(
        report.tip_thickness_m[0],
        0.6948799845712429 * MM,
        1e-12
    ));
}

#[test]
fn undercut_16_teeth_at_20_degrees_names_gear_z1_and_17_teeth() {
    let error = pair(16, 40).check().unwrap_err();
    assert_eq!(error.key, "gear.z1");
    assert_eq!(error.value, "16");
    // z_min = 2/sin²20° = 17.097 teeth.
    assert!(error.why.contains("17.1"), "{error}");
    assert!(error.to_string().starts_with("`gear.z1` = 16: "), "{error}");
}

#[test]
fn undercut_of_the_driven_gear_names_gear_z2() {
    let error = pair(40, 16).check().unwrap_err();
    assert_eq!(error.key, "gear.z2");
    assert_eq!(error.value, "16");
}

#[test]
fn a_shift_of_0_1_cures_the_undercut_of_16_teeth() {
    // z_min = 2 (1 − 0.1)/sin²20° = 15.39 < 16.
    assert!(shifted(16, 40, 0.1, 0.0).check().is_ok());
    // And 17 teeth without shift are still undercut (17 < 17.097), 18 are not.
    assert_eq!(pair(17, 40).check().unwrap_err().key, "gear.z1");
    assert!(pair(18, 40).check().is_ok());
}

#[test]
fn derived_refuses_what_check_refuses() {
    assert_eq!(
        pair(16, 40).derived().unwrap_err(),
        pair(16, 40).check().unwrap_err()
    );
}

#[test]
fn pointed_teeth_name_the_gear_and_its_shift() {
    // z = 10 with x = 1: Python gives s_a = −0.345 mm at m = 1 mm.
    let error = shifted(10, 40, 1.0, 0.0).check().unwrap_err();
    assert_eq!(error.key, "gear.shift1");
    assert!(
        error.why.contains("gear 1") && error.why.contains("pointed"),
        "{error}"
    );
}

#[test]
fn tip_of_the_mating_gear_below_the_base_circle_is_interference() {
    // z = 11/35, x = 0.4/−1.0: Python gives the start of contact on gear 1 at −0.443 mm of
    // roll length from T1 (inside its base circle); nothing else is wrong with the pair.
    let error = shifted(11, 35, 0.4, -1.0).check().unwrap_err();
    assert_eq!(error.key, "gear.z1");
    assert!(
        error.why.contains("base circle") && error.why.contains("gear 2"),
        "{error}"
    );
}

#[test]
fn tip_of_the_mating_gear_in_the_fillet_is_interference() {
    // z = 11/30, x = 0.4/−0.7: contact would start 0.061 mm of roll from T1, below the start
    // of the generated involute at 0.127 mm (Python).
    let error = shifted(11, 30, 0.4, -0.7).check().unwrap_err();
    assert_eq!(error.key, "gear.z1");
    assert!(error.why.contains("fillet"), "{error}");
}

#[test]
fn large_shifts_without_tip_shortening_leave_no_tip_clearance() {
    // z = 20/20, x = 1/1: a_w − r_a1 − r_f2 = −0.141 mm (Python).
    let error = shifted(20, 20, 1.0, 1.0).check().unwrap_err();
    assert_eq!(error.key, "gear.addendum_coef");
    assert!(error.why.contains("past the mating root"), "{error}");
}

#[test]
fn too_negative_shifts_cannot_mesh_tightly() {
    // inv α_w = inv 20° + 2 tan 20° (−2)/80 = −0.00329 < 0.
    let error = shifted(40, 40, -1.0, -1.0).check().unwrap_err();
    assert_eq!(error.key, "gear.shift1");
}

#[test]
fn short_teeth_lose_contact_between_pairs() {
    // h_a* = 0.5: ε_α = 0.857 (Python).
    let geometry = GearGeometry {
        addendum_coef: 0.5,
        dedendum_coef: 0.75,
        ..pair(20, 20)
    };
    let error = geometry.check().unwrap_err();
    assert_eq!(error.key, "gear.addendum_coef");
    assert!(error.why.contains("lose contact"), "{error}");
}

#[test]
fn out_of_range_inputs_name_their_key() {
    let base = pair(20, 40);
    let cases: [(GearGeometry, &str); 12] = [
        (GearGeometry { z1: 0, ..base }, "gear.z1"),
        (GearGeometry { z2: 0, ..base }, "gear.z2"),
        (
            GearGeometry {
                module_m: 0.0,
                ..base
            },
            "gear.module",
        ),
        (
            GearGeometry {
                module_m: f64::NAN,
                ..base
            },
            "gear.module",
        ),
        (
            GearGeometry {
                pressure_angle_rad: deg(45.0),
                ..base
            },
            "gear.pressure_angle",
        ),
        (
            GearGeometry {
                pressure_angle_rad: 0.0,
                ..base
            },
            "gear.pressure_angle",
        ),
        (
            GearGeometry {
                face_width_m: -1.0,
                ..base
            },
            "gear.face_width",
        ),
        (
            GearGeometry {
                addendum_coef: 2.5,
                dedendum_coef: 2.5,
                ..base
            },
            "gear.addendum_coef",
        ),
        (
            GearGeometry {
                dedendum_coef: 0.9,
                ..base
            },
            "gear.dedendum_coef",
        ),
        (
            GearGeometry {
                dedendum_coef: 2.6,
                ..base
            },
            "gear.dedendum_coef",
        ),
        (
            GearGeometry {
                shift1: 1.5,
                ..base
            },
            "gear.shift1",
        ),
        (
            GearGeometry {
                shift2: f64::NAN,
                ..base
            },
            "gear.shift2",
        ),
    ];
    for (geometry, key) in cases {
        let error = geometry.check().unwrap_err();
        assert_eq!(error.key, key, "{error}");
    }
    assert!(base.check().is_ok());
}

#[test]
fn iso_basic_rack_factor_is_the_standard_formula() {
    // [1 + 0.5 (1.2 − h_fP/m)] [1 − 0.02 (20° − α)] by hand.
    assert!(close(iso_basic_rack_factor(1.25, deg(20.0)), 0.975, 1e-14));
    assert!(close(iso_basic_rack_factor(1.2, deg(25.0)), 1.1, 1e-14));
    assert!(close(iso_basic_rack_factor(1.4, deg(20.0)), 0.9, 1e-14));
}

#[test]
fn iso_stiffness_of_a_standard_20_40_pair_by_hand() {
    // ISO 6336-1:2006 method B evaluated independently (Python, same formulas, ε from the
    // closed form): q′ = 0.04723 + 0.15551/20 + 0.25791/40 = 0.06145325 mm·µm/N,
    // c′_th = 16.272532, C_B = 0.975, c′ = 0.8 · 0.975 · c′_th = 12.692575 N/(mm·µm),
    // ε_α = 1.6351860, c_γα = c′ (0.75 ε_α + 0.25) = 18.739184 N/(mm·µm).
    assert!(close(
        iso_flexibility(20.0, 40.0, 0.0, 0.0),
        0.06145325,
        1e-13
    ));
    let report = pair(20, 40).derived().unwrap();
    assert!(close(report.contact_ratio, 1.6351859635714583, 1e-12));
    assert!(close(
        report.single_stiffness_n_per_mm_um,
        12.692575250291888,
        1e-12
    ));
    assert!(close(
        report.mesh_stiffness_n_per_mm_um,
        18.739184480711852,
        1e-12
    ));
    // b = 10 mm: c′ b = 126.93 N/µm = 1.2693e8 N/m.
    assert!(close(
        report.single_stiffness_n_per_m,
        126925752.50291888,
        1e-12
    ));
    assert!(close(
        report.mesh_stiffness_n_per_m,
        187391844.80711854,
        1e-12
    ));
}

#[test]
fn iso_stiffness_of_a_shifted_20_40_pair_by_hand() {
    // x = 0.5/0.5: every shift term of q′ counts; q′ = 0.05315375 (by hand), α_w = 24.1968°
    // (Python bisection), ε_α = 1.4918253, c′ = 14.674411, c_γα = 20.087347 N/(mm·µm).
    assert!(close(
        iso_flexibility(20.0, 40.0, 0.5, 0.5),
        0.05315375,
        1e-13
    ));
    let report = shifted(20, 40, 0.5, 0.5).derived().unwrap();
    assert!(close(
        report.working_pressure_angle_rad,
        0.4223131508186745,
        1e-12
    ));
    assert!(close(report.centre_distance_m, 0.03090608573027302, 1e-12));
    assert!(close(report.contact_ratio, 1.491825294489093, 1e-11));
    assert!(close(
        report.single_stiffness_n_per_mm_um,
        14.67441149495567,
        1e-12
    ));
    assert!(close(
        report.mesh_stiffness_n_per_mm_um,
        20.0873465611762,
        1e-11
    ));
}

#[test]
fn iso_stiffness_of_standard_steel_pairs_is_near_the_rule_of_thumb() {
    // ISO 6336-1's own estimate for standard steel spur gears (method C): c′ ≈ 14 and
    // c_γα ≈ 20 N/(mm·µm). Method B must stay within 30 % of it for usual tooth counts.
    for (z1, z2) in [(20, 20), (20, 40), (30, 60), (40, 100), (50, 75), (60, 60)] {
        let report = pair(z1, z2).derived().unwrap();
        let (single, mesh) = (
            report.single_stiffness_n_per_mm_um,
            report.mesh_stiffness_n_per_mm_um,
        );
        assert!(
            (14.0 / 1.3..=14.0 * 1.3).contains(&single),
            "{z1}/{z2}: c′ = {single}"
        );
        assert!(
            (20.0 / 1.3..=20.0 * 1.3).contains(&mesh),
            "{z1}/{z2}: c_γα = {mesh}"
        );
    }
}

#[test]
fn stiffness_per_width_times_width_is_the_pair_stiffness() {
    // c [N/(mm·µm)] × b [mm] = N/µm; × 10⁶ = N/m. ISO's c depends on z, x and the rack only.
    for (module_mm, width_mm) in [(1.0, 10.0), (0.8, 8.0), (4.0, 35.0)] {
        let geometry = GearGeometry {
            module_m: module_mm * MM,
            face_width_m: width_mm * MM,
            ..pair(30, 60)
        };
        let report = geometry.derived().unwrap();
        let want = report.single_stiffness_n_per_mm_um * width_mm * 1e6;
        assert!(close(report.single_stiffness_n_per_m, want, 1e-14));
        let want = report.mesh_stiffness_n_per_mm_um * width_mm * 1e6;
        assert!(close(report.mesh_stiffness_n_per_m, want, 1e-14));
        let reference = pair(30, 60).derived().unwrap();
        assert!(close(
            report.single_stiffness_n_per_mm_um,
            reference.single_stiffness_n_per_mm_um,
            1e-14
        ));
    }
}

#[test]
fn validity_lists_each_iso_condition_and_its_verdict() {
    let standard = pair(20, 40).derived().unwrap();
    assert!(standard
        .validity
        .iter()
        .any(|n| n.starts_with("holds: x1 ≥ x2")));
    assert!(standard
        .validity
        .iter()
        .any(|n| n.starts_with("holds: −0.5 ≤ x1 + x2")));
    assert!(standard
        .validity
        .iter()
        .any(|n| n.starts_with("not checked: specific load")));
    assert!(standard.stiffness_method.contains("ISO 6336-1"));

    let wrong_order = shifted(20, 40, 0.0, 0.3).derived().unwrap();
    assert!(wrong_order
        .validity
        .iter()
        .any(|n| n.starts_with("outside: x1 ≥ x2")));

    // x1 + x2 = −0.6 (a pair that passes every check, Python).
    let negative_sum = shifted(45, 85, -0.4, -0.2).derived().unwrap();
    assert!(negative_sum
        .validity
        .iter()
        .any(|n| n.starts_with("outside: −0.5 ≤ x1 + x2")));

    let few_teeth = shifted(12, 24, 0.6, 0.36).derived().unwrap();
    assert!(few_teeth
        .validity
        .iter()
        .any(|n| n.starts_with("holds: z1, z2 ≥ 12")));
    let low_contact = few_teeth.contact_ratio;
    assert!(low_contact > 1.2, "{low_contact}");
}
