//! Spur-gear geometry: what a pair of profile-shifted external involute spur gears cut by the
//! standard rack is, whether it can run, and its mean mesh stiffness by ISO 6336-1.
//!
//! Self-contained: it uses nothing else of this crate (std, serde and thiserror only).
//!
//! # Geometry (ISO 21771 notation, basic rack as in ISO 53)
//! Gear i (i = 1 driving, 2 driven) has z_i teeth, module m, reference pressure angle α, profile
//! shift coefficient x_i, and the basic rack's addendum and dedendum coefficients h_a* and h_f*:
//! - reference radius r = m z/2, base radius r_b = r cos α;
//! - tip radius r_a = r + m (h_a* + x), root radius r_f = r − m (h_f* − x). The tips are **not**
//!   shortened for the centre-distance change of a shifted pair: instead the tip clearance at the
//!   working centre distance is checked (it must not be negative);
//! - working pressure angle from the tight-mesh (no backlash) condition
//!   inv α_w = inv α + 2 tan α (x1 + x2)/(z1 + z2), inv φ = tan φ − φ, solved by a bracketed
//!   Newton iteration ([`inverse_involute`]); working centre distance a_w = (r_b1 + r_b2)/cos α_w;
//! - length of action g_α = √(r_a1² − r_b1²) + √(r_a2² − r_b2²) − a_w sin α_w, base pitch
//!   p_b = π m cos α, transverse contact ratio ε_α = g_α/p_b.
//!
//! # What is checked (each error names the key, the value and what would be valid)
//! - ranges: z ≥ 1, m > 0, α in (0, 45°), b > 0, h_a* in (0, 2], h_f* in [h_a*, 2.5],
//!   x in [−1, 1];
//! - undercut by the generating rack: z < z_min = 2 (h_a* − x)/sin²α (17.1 teeth at α = 20°,
//!   x = 0); the rack's straight flank is taken to reach h_a* m below its datum line, as in the
//!   textbook condition, so the rack-generated involute starts where that line crosses the
//!   line of action (the *form circle*);
//! - a root circle that is not outside the centre, a tip circle that does not reach above the
//!   form circle, a pointed tooth (tip thickness
//!   s_a = 2 r_a [(π/2 + 2 x tan α)/z + inv α − inv α_a] ≤ 0, cos α_a = r_b/r_a);
//! - a pair that cannot mesh tightly (inv α_w ≤ 0), a negative tip clearance a_w − r_a1 − r_f2;
//! - interference: the mating tip meeting a flank below its base circle (the limit point T of
//!   the line of action) or below its form circle (tip–fillet interference), compared as roll
//!   lengths along the line of action from T;
//! - ε_α ≤ 1: the gears lose contact between tooth pairs.
//!
//! # Mean mesh stiffness: ISO 6336-1:2006, method B (clause 9)
//! Single (one tooth pair) stiffness c′ = c′_th C_M C_R C_B cos β, with 1/c′_th = q′ =
//! C1 + C2/z_n1 + C3/z_n2 + C4 x1 + C5 x1/z_n1 + C6 x2 + C7 x2/z_n2 + C8 x1² + C9 x2²
//! [mm·µm/N] (z_n = z for spur gears, β = 0), the theoretical correction C_M = 0.8,
//! the gear-blank factor C_R = 1 (solid blanks), and the basic-rack factor
//! C_B = [1 + 0.5 (1.2 − h_fP/m)] [1 − 0.02 (20° − α)] with h_fP/m = h_f* and α in degrees.
//! Mesh (mean over the path of contact) stiffness c_γα = c′ (0.75 ε_α + 0.25). Both are per
//! unit face width, in N/(mm·µm); the stiffness of the pair is k = c·b: c [N/(mm·µm)] × b [mm]
//! is N/µm, × 10⁶ is N/m, so k [N/m] = c × b [m] × 10⁹.
//!
//! The regression behind q′ is stated for steel on steel, x1 ≥ x2, −0.5 ≤ x1 + x2 ≤ 2 and a
//! specific load F_t K_A/b ≥ 100 N/mm; the report lists which of these hold, which are
//! assumed, and which cannot be known from the geometry ([`GeometryReport::validity`]).

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

#[cfg(test)]
mod tests;

/// The specific load F_t K_A/b above which ISO 6336-1's c′ applies as it is [N/m]
/// (100 N/mm). The geometry does not know the load: a caller that does can compare.
pub const ISO_MIN_SPECIFIC_LOAD_N_PER_M: f64 = 1.0e5;

/// C1 … C9 of ISO 6336-1:2006 for q′ [mm·µm/N] (method B, Table 9 of the standard).
const ISO_Q_COEFFICIENTS: [f64; 9] = [
    0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182,
];
/// ISO 6336-1's theoretical correction factor C_M (measured over calculated stiffness).
const ISO_CORRECTION_FACTOR: f64 = 0.8;
/// ISO 6336-1's gear-blank factor C_R for solid blanks.
const ISO_SOLID_BLANK_FACTOR: f64 = 1.0;
/// c [N/(mm·µm)] × b [m] × this = k [N/m]: 10³ mm per m times 10⁶ µm per m.
const N_PER_MM_UM_TIMES_M_TO_N_PER_M: f64 = 1.0e9;

/// Relative slack on the boundaries that exact arithmetic would meet (a gear exactly at
/// z_min, a clearance of exactly zero): rounding must not turn a limit case into an error.
const BOUNDARY_SLACK: f64 = 1e-9;

const TEETH_KEYS: [&str; 2] = ["gear.z1", "gear.z2"];
const SHIFT_KEYS: [&str; 2] = ["gear.shift1", "gear.shift2"];

/// A pair of external involute spur gears cut by the standard rack. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GearGeometry {
    /// Teeth of the driving gear.
    pub z1: u32,
    /// Teeth of the driven gear.
    pub z2: u32,
    /// Module m [m].
    pub module_m: f64,
    /// Reference (rack) pressure angle α [rad].
    pub pressure_angle_rad: f64,
    /// Face width b [m].
    pub face_width_m: f64,
    /// Addendum coefficient h_a* (tip height over the reference circle in modules, before shift).
    pub addendum_coef: f64,
    /// Dedendum coefficient h_f* (root depth below the reference circle in modules, before
    /// shift); it is also the basic rack's h_fP/m used by ISO 6336-1's C_B.
    pub dedendum_coef: f64,
    /// Profile shift coefficient x1 of the driving gear.
    pub shift1: f64,
    /// Profile shift coefficient x2 of the driven gear.
    pub shift2: f64,
}

/// What follows from a [`GearGeometry`]: index 0 is the driving gear, 1 the driven one.
#[derive(Debug, Clone, Serialize)]
pub struct GeometryReport {
    /// Reference radii r = m z/2 [m].
    pub pitch_radius_m: [f64; 2],
    /// Base radii r_b = r cos α [m].
    pub base_radius_m: [f64; 2],
    /// Tip radii r_a = r + m (h_a* + x) [m] (no tip shortening).
    pub tip_radius_m: [f64; 2],
    /// Root radii r_f = r − m (h_f* − x) [m].
    pub root_radius_m: [f64; 2],
    /// Tooth thickness on the tip circle [m] (arc).
    pub tip_thickness_m: [f64; 2],
    /// Working pressure angle α_w [rad].
    pub working_pressure_angle_rad: f64,
    /// Working centre distance a_w [m].
    pub centre_distance_m: f64,
    /// Transverse contact ratio ε_α.
    pub contact_ratio: f64,
    /// Base pitch p_b = π m cos α [m].
    pub base_pitch_m: f64,
    /// Length of the path of contact g_α [m].
    pub length_of_action_m: f64,
    /// ISO 6336-1 single stiffness per face width c′ [N/(mm·µm)].
    pub single_stiffness_n_per_mm_um: f64,
    /// ISO 6336-1 mesh stiffness per face width c_γα [N/(mm·µm)].
    pub mesh_stiffness_n_per_mm_um: f64,
    /// c′ times the face width [N/m]: one tooth pair in contact.
    pub single_stiffness_n_per_m: f64,
    /// c_γα times the face width [N/m]: the mean over a mesh cycle.
    pub mesh_stiffness_n_per_m: f64,
    /// The method, in words.
    pub stiffness_method: String,
    /// One line per condition of ISO's stiffness formulas, each starting with `holds:`,
    /// `outside:`, `assumed:` or `not checked:`.
    pub validity: Vec<String>,
}

/// What is wrong with a gear geometry: the key, its value and why (with the valid range).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{key}` = {value}: {why}")]
pub struct GeometryError {
    pub key: String,
    pub value: String,
    pub why: String,
}

impl GeometryError {
    fn new(key: &str, value: impl std::fmt::Display, why: impl Into<String>) -> Self {
        GeometryError {
            key: key.to_string(),
            value: value.to_string(),
            why: why.into(),
        }
    }
}

/// The involute function inv φ = tan φ − φ.
pub fn involute(angle_rad: f64) -> f64 {
    angle_rad.tan() - angle_rad
}

/// The angle φ in [0, π/2) with inv φ = `value`, by Newton's method kept inside a bracket
/// (a step that would leave it bisects instead). `None` for a negative or non-finite value.
pub fn inverse_involute(value: f64) -> Option<f64> {
    if !(value >= 0.0) || !value.is_finite() {
        return None;
    }
    if value == 0.0 {
        return Some(0.0);
    }
    let (mut low, mut high) = (0.0_f64, FRAC_PI_2);
    // inv φ ≥ φ³/3, so the cube root over-estimates the root: a start on the convex side.
    let mut angle = (3.0 * value).cbrt();
    if !(angle < high) {
        angle = 0.5 * (low + high);
    }
    for _ in 0..200 {
        let residual = involute(angle) - value;
        if residual > 0.0 {
            high = angle;
        } else {
            low = angle;
        }
        let mut next = angle - residual / angle.tan().powi(2);
        if !(next > low && next < high) {
            next = 0.5 * (low + high);
        }
        if (next - angle).abs() <= 4.0 * f64::EPSILON * angle {
            return Some(next);
        }
        angle = next;
    }
    Some(angle)
}

/// ISO 6336-1's basic-rack factor C_B for a rack dedendum h_fP = `dedendum_coef`·m and
/// pressure angle α: [1 + 0.5 (1.2 − h_fP/m)] [1 − 0.02 (20° − α/°)].
fn iso_basic_rack_factor(dedendum_coef: f64, pressure_angle_rad: f64) -> f64 {
    (1.0 + 0.5 * (1.2 - dedendum_coef)) * (1.0 - 0.02 * (20.0 - pressure_angle_rad.to_degrees()))
}

/// ISO 6336-1's q′ = 1/c′_th [mm·µm/N] for spur gears (z_n = z).
fn iso_flexibility(z1: f64, z2: f64, x1: f64, x2: f64) -> f64 {
    let c = ISO_Q_COEFFICIENTS;
    c[0] + c[1] / z1
        + c[2] / z2
        + c[3] * x1
        + c[4] * x1 / z1
        + c[5] * x2
        + c[6] * x2 / z2
        + c[7] * x1 * x1
        + c[8] * x2 * x2
}

/// The numbers every check and the report need, once they are known to make sense.
struct Solved {
    pitch_radius: [f64; 2],
    base_radius: [f64; 2],
    tip_radius: [f64; 2],
    root_radius: [f64; 2],
    tip_thickness: [f64; 2],
    working_pressure_angle: f64,
    centre_distance: f64,
    base_pitch: f64,
    length_of_action: f64,
    contact_ratio: f64,
}

impl GearGeometry {
    /// h_a* of the standard basic rack (ISO 53).
    pub const DEFAULT_ADDENDUM: f64 = 1.0;
    /// h_f* of the standard basic rack (ISO 53).
    pub const DEFAULT_DEDENDUM: f64 = 1.25;

    /// A pair without profile shift, cut by the standard basic rack.
    pub fn standard(
        z1: u32,
        z2: u32,
        module_m: f64,
        pressure_angle_rad: f64,
        face_width_m: f64,
    ) -> Self {
        GearGeometry {
            z1,
            z2,
            module_m,
            pressure_angle_rad,
            face_width_m,
            addendum_coef: Self::DEFAULT_ADDENDUM,
            dedendum_coef: Self::DEFAULT_DEDENDUM,
            shift1: 0.0,
            shift2: 0.0,
        }
    }

    /// Ranges, undercut, pointed teeth, tip clearance, interference and contact ratio: the
    /// first thing found wrong.
    pub fn check(&self) -> Result<(), GeometryError> {
        self.solve().map(|_| ())
    }

    /// Radii, working pressure angle and centre distance, contact ratio and ISO 6336-1's
    /// stiffness, after [`GearGeometry::check`].
    pub fn derived(&self) -> Result<GeometryReport, GeometryError> {
        let s = self.solve()?;
        let (z1, z2) = (f64::from(self.z1), f64::from(self.z2));
        let theoretical = 1.0 / iso_flexibility(z1, z2, self.shift1, self.shift2);
        // Spur gears: cos β = 1.
        let single = theoretical
            * ISO_CORRECTION_FACTOR
            * ISO_SOLID_BLANK_FACTOR
            * iso_basic_rack_factor(self.dedendum_coef, self.pressure_angle_rad);
        let mesh = single * (0.75 * s.contact_ratio + 0.25);
        let to_n_per_m = self.face_width_m * N_PER_MM_UM_TIMES_M_TO_N_PER_M;
        Ok(GeometryReport {
            pitch_radius_m: s.pitch_radius,
            base_radius_m: s.base_radius,
            tip_radius_m: s.tip_radius,
            root_radius_m: s.root_radius,
            tip_thickness_m: s.tip_thickness,
            working_pressure_angle_rad: s.working_pressure_angle,
            centre_distance_m: s.centre_distance,
            contact_ratio: s.contact_ratio,
            base_pitch_m: s.base_pitch,
            length_of_action_m: s.length_of_action,
            single_stiffness_n_per_mm_um: single,
            mesh_stiffness_n_per_mm_um: mesh,
            single_stiffness_n_per_m: single * to_n_per_m,
            mesh_stiffness_n_per_m: mesh * to_n_per_m,
            stiffness_method: "ISO 6336-1:2006 method B: c' = c'_th C_M C_R C_B cos(beta) with \
                               1/c'_th = q' (the standard's regression in z and x), C_M = 0.8, \
                               C_R = 1 (solid blanks), C_B from the basic rack, beta = 0; \
                               c_gamma_alpha = c' (0.75 eps_alpha + 0.25); k = c b"
                .to_string(),
            validity: self.iso_validity(s.contact_ratio),
        })
    }

    fn check_ranges(&self) -> Result<(), GeometryError> {
        for (key, z) in TEETH_KEYS.iter().zip([self.z1, self.z2]) {
            if z == 0 {
                return Err(GeometryError::new(
                    key,
                    z,
                    "a gear needs at least one tooth (z ≥ 1)",
                ));
            }
        }
        let m = self.module_m;
        if !(m > 0.0 && m.is_finite()) {
            return Err(GeometryError::new(
                "gear.module",
                m,
                "the module must be a positive length in metres (e.g. 0.002 for m = 2 mm)",
            ));
        }
        let alpha = self.pressure_angle_rad;
        if !(alpha > 0.0 && alpha < FRAC_PI_4) {
            return Err(GeometryError::new(
                "gear.pressure_angle",
                alpha,
                format!(
                    "the pressure angle must lie in (0, 45°) exclusive, in radians \
                     (0 < α < {FRAC_PI_4:.6}; 20° = {:.6})",
                    20f64.to_radians()
                ),
            ));
        }
        let b = self.face_width_m;
        if !(b > 0.0 && b.is_finite()) {
            return Err(GeometryError::new(
                "gear.face_width",
                b,
                "the face width must be a positive length in metres",
            ));
        }
        let ha = self.addendum_coef;
        if !(ha > 0.0 && ha <= 2.0) {
            return Err(GeometryError::new(
                "gear.addendum_coef",
                ha,
                "the addendum coefficient h_a* must lie in (0, 2] (standard rack: 1)",
            ));
        }
        let hf = self.dedendum_coef;
        if !(ha..=2.5).contains(&hf) {
            return Err(GeometryError::new(
                "gear.dedendum_coef",
                hf,
                format!(
                    "the dedendum coefficient h_f* must lie in [h_a*, 2.5] = [{ha}, 2.5] so that \
                     the tips clear the mating roots (standard rack: 1.25)"
                ),
            ));
        }
        for (key, x) in SHIFT_KEYS.iter().zip([self.shift1, self.shift2]) {
            if !(-1.0..=1.0).contains(&x) {
                return Err(GeometryError::new(
                    key,
                    x,
                    "the profile shift coefficient must lie in [-1, 1]",
                ));
            }
        }
        Ok(())
    }

    /// Every check, in the order a designer would fix them, and the numbers they need.
    fn solve(&self) -> Result<Solved, GeometryError> {
        self.check_ranges()?;
        let m = self.module_m;
        let alpha = self.pressure_angle_rad;
        let (ha, hf) = (self.addendum_coef, self.dedendum_coef);
        let teeth = [self.z1, self.z2];
        let z = teeth.map(f64::from);
        let x = [self.shift1, self.shift2];
        let sin2 = alpha.sin().powi(2);
        let mm = |length_m: f64| length_m * 1e3;

        let pitch_radius = z.map(|zi| m * zi / 2.0);
        let base_radius = pitch_radius.map(|r| r * alpha.cos());
        let tip_radius = [0usize, 1].map(|i| pitch_radius[i] + m * (ha + x[i]));
        let root_radius = [0usize, 1].map(|i| pitch_radius[i] - m * (hf - x[i]));
        // Roll length from the base-circle tangent point T to where the rack-generated
        // involute begins (the rack's straight flank ends h_a* m below its datum line).
        let mut form_roll = [0.0; 2];
        let mut tip_thickness = [0.0; 2];
        for i in 0..2 {
            let n = i + 1;
            if !(root_radius[i] > 0.0) {
                return Err(GeometryError::new(
                    TEETH_KEYS[i],
                    teeth[i],
                    format!(
                        "the root circle of gear {n} (r_f = m (z/2 − h_f* + x) = {:.4} mm) is not \
                         outside its centre: it needs z{n} > 2 (h_f* − x{n}) = {:.2}",
                        mm(root_radius[i]),
                        2.0 * (hf - x[i])
                    ),
                ));
            }
            let z_min = 2.0 * (ha - x[i]) / sin2;
            if z[i] < z_min * (1.0 - BOUNDARY_SLACK) {
                let shift_needed = ha - z[i] * sin2 / 2.0;
                return Err(GeometryError::new(
                    TEETH_KEYS[i],
                    teeth[i],
                    format!(
                        "gear {n} with {} teeth is undercut by the generating rack: at α = {:.4}° \
                         with h_a* = {ha} and shift x{n} = {} it needs at least z_min = \
                         2 (h_a* − x)/sin²α = {z_min:.1} teeth, or a shift x{n} ≥ {shift_needed:.3}",
                        teeth[i],
                        alpha.to_degrees(),
                        x[i]
                    ),
                ));
            }
            form_roll[i] = (pitch_radius[i] * alpha.sin() - m * (ha - x[i]) / alpha.sin()).max(0.0);
            let form_radius = base_radius[i].hypot(form_roll[i]);
            if !(tip_radius[i] > form_radius) {
                return Err(GeometryError::new(
                    SHIFT_KEYS[i],
                    x[i],
                    format!(
                        "the tip circle of gear {n} (r_a = {:.4} mm) does not reach above the start \
                         of its involute (r = {:.4} mm): the tooth has no working flank; raise \
                         x{n} or addendum_coef",
                        mm(tip_radius[i]),
                        mm(form_radius)
                    ),
                ));
            }
            let tip_angle = (base_radius[i] / tip_radius[i]).acos();
            tip_thickness[i] = 2.0
                * tip_radius[i]
                * ((FRAC_PI_2 + 2.0 * x[i] * alpha.tan()) / z[i] + involute(alpha)
                    - involute(tip_angle));
            if !(tip_thickness[i] > 0.0) {
                return Err(GeometryError::new(
                    SHIFT_KEYS[i],
                    x[i],
                    format!(
                        "gear {n} ({} teeth) has pointed teeth: the flanks cross below the tip \
                         circle (tip thickness s_a = {:.4} mm ≤ 0); lower x{n} or addendum_coef",
                        teeth[i],
                        mm(tip_thickness[i])
                    ),
                ));
            }
        }

        let shift_sum = x[0] + x[1];
        let working_involute = involute(alpha) + 2.0 * alpha.tan() * shift_sum / (z[0] + z[1]);
        let working_pressure_angle = inverse_involute(working_involute)
            .filter(|&a| a > 0.0)
            .ok_or_else(|| {
                let i = if x[0] <= x[1] { 0 } else { 1 };
                let min_sum = -involute(alpha) * (z[0] + z[1]) / (2.0 * alpha.tan());
                GeometryError::new(
                    SHIFT_KEYS[i],
                    x[i],
                    format!(
                        "with x1 + x2 = {shift_sum:.4} the teeth are too thin to mesh without \
                         backlash (inv α_w = inv α + 2 tan α (x1 + x2)/(z1 + z2) = \
                         {working_involute:.3e} ≤ 0): it needs x1 + x2 > {min_sum:.4}"
                    ),
                )
            })?;
        let centre_distance = (base_radius[0] + base_radius[1]) / working_pressure_angle.cos();

        // Both clearances equal (a_w − a) − m (x1 + x2) + m (h_f* − h_a*); the smaller is
        // taken against rounding.
        let clearance = (centre_distance - tip_radius[0] - root_radius[1])
            .min(centre_distance - tip_radius[1] - root_radius[0]);
        if clearance < -BOUNDARY_SLACK * m {
            return Err(GeometryError::new(
                "gear.addendum_coef",
                ha,
                format!(
                    "the tips reach {:.4} mm past the mating root circles at the working centre \
                     distance a_w = {:.4} mm (x1 + x2 = {shift_sum:.4}); the tips are not \
                     shortened here: lower addendum_coef or the shifts, or raise dedendum_coef",
                    mm(-clearance),
                    mm(centre_distance)
                ),
            ));
        }

        // Roll lengths along the line of action, from each gear's tangent point T_i.
        let tangent_span = centre_distance * working_pressure_angle.sin();
        let tip_roll = [0usize, 1].map(|i| (tip_radius[i].powi(2) - base_radius[i].powi(2)).sqrt());
        for i in 0..2 {
            let j = 1 - i;
            let (n, nj) = (i + 1, j + 1);
            let contact_start = tangent_span - tip_roll[j];
            if contact_start < form_roll[i] - BOUNDARY_SLACK * m {
                let where_ = if contact_start < 0.0 {
                    format!(
                        "below its base circle (r_b = {:.4} mm): involute interference",
                        mm(base_radius[i])
                    )
                } else {
                    format!(
                        "at r = {:.4} mm, below the start of its rack-generated involute (form \
                         circle r = {:.4} mm): tip–fillet interference",
                        mm(base_radius[i].hypot(contact_start)),
                        mm(base_radius[i].hypot(form_roll[i]))
                    )
                };
                return Err(GeometryError::new(
                    TEETH_KEYS[i],
                    teeth[i],
                    format!(
                        "the tip of gear {nj} ({} teeth, r_a = {:.4} mm) meets gear {n} ({} \
                         teeth) {where_}; choose other profile shifts or a smaller addendum_coef",
                        teeth[j],
                        mm(tip_radius[j]),
                        teeth[i]
                    ),
                ));
            }
        }

        let length_of_action = tip_roll[0] + tip_roll[1] - tangent_span;
        let base_pitch = PI * m * alpha.cos();
        let contact_ratio = length_of_action / base_pitch;
        if !(contact_ratio > 1.0) {
            return Err(GeometryError::new(
                "gear.addendum_coef",
                ha,
                format!(
                    "the transverse contact ratio ε_α = {contact_ratio:.4} is not above 1 (path of \
                     contact {:.4} mm, base pitch {:.4} mm): the gears lose contact between tooth \
                     pairs; raise addendum_coef or the tooth counts, or lower the pressure angle",
                    mm(length_of_action),
                    mm(base_pitch)
                ),
            ));
        }
        Ok(Solved {
            pitch_radius,
            base_radius,
            tip_radius,
            root_radius,
            tip_thickness,
            working_pressure_angle,
            centre_distance,
            base_pitch,
            length_of_action,
            contact_ratio,
        })
    }

    /// The conditions of ISO 6336-1's c′ and c_γα, one line each.
    fn iso_validity(&self, contact_ratio: f64) -> Vec<String> {
        let verdict = |holds: bool| if holds { "holds" } else { "outside" };
        let (x1, x2) = (self.shift1, self.shift2);
        let sum = x1 + x2;
        let fewest_teeth = self.z1.min(self.z2);
        vec![
            format!("{}: x1 ≥ x2 (x1 = {x1}, x2 = {x2})", verdict(x1 >= x2)),
            format!(
                "{}: −0.5 ≤ x1 + x2 ≤ 2.0 (x1 + x2 = {sum:.4})",
                verdict((-0.5..=2.0).contains(&sum))
            ),
            format!(
                "{}: z1, z2 ≥ 12 (fewest teeth {fewest_teeth}; a guide for the fitted q′, not a \
                 bound printed with it)",
                verdict(fewest_teeth >= 12)
            ),
            format!(
                "{}: ε_α ≥ 1.2 for c_γα = c′ (0.75 ε_α + 0.25) (ε_α = {contact_ratio:.4}; below \
                 1.2 ISO expects c_γα up to about 10 % lower)",
                verdict(contact_ratio >= 1.2)
            ),
            "assumed: steel on steel (E = 206 GPa); for other materials ISO scales c′ by \
             E_eq/E_steel"
                .to_string(),
            "assumed: solid gear blanks (C_R = 1), ISO's C_M = 0.8, spur gears (β = 0)".to_string(),
            "not checked: specific load F_t K_A/b ≥ 100 N/mm (the load is not part of the \
             geometry); ISO gives a lower c′ for lighter loads"
                .to_string(),
        ]
    }
}
