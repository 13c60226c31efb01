//! The mesh's time-varying terms of L lanes in vector form: k_m(t)/k̄ and the transmission
//! error's harmonics 2, 3, …, evaluated every step without a call or a division.
//!
//! The shapes of `crate::mesh` are turned, once per lane load, into lane arrays: a rectangular
//! wave into its zone (start, length, low and high values: one floor and one select a step),
//! Fourier series and error harmonics into harmonic-major coefficient lanes (a recurrence on
//! the lanes' sin ψ, cos ψ, as wide as the batch's longest series). Only a user's table is
//! evaluated lane by lane. Lanes whose mesh does not vary keep k̄ and e exactly.

use super::V;
use crate::mesh::{PeriodicTable, RectangularZone, StiffnessShape};

/// ⌊x⌋ in lane arithmetic, exact for |x| < 2^51 (mesh phases in cycles are far below): the
/// round-to-nearest of adding and removing 1.5·2^52, one down where that rounded up.
#[inline(always)]
fn floor_lanes<const L: usize>(x: V<L>) -> V<L> {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let rounded = (x + V::splat(SHIFT)) - V::splat(SHIFT);
    rounded - rounded.gt(x)
}

#[derive(Debug, Clone)]
pub(super) struct MeshLanes<const L: usize> {
    /// 1 where the lane's stiffness or error varies.
    varies: [f64; L],
    /// Rectangular lanes (mask) and their zones.
    rect: [f64; L],
    rect_centre: [f64; L],
    rect_half_zone: [f64; L],
    rect_zone: [f64; L],
    rect_low: [f64; L],
    rect_high: [f64; L],
    /// Fourier lanes (mask) and their (cos, sin) coefficients, harmonic 1 first.
    fourier: [f64; L],
    fourier_coefficients: Vec<([f64; L], [f64; L])>,
    /// Error harmonics n = 2, 3, … as (a cos φ, a sin φ), and the lanes that have them.
    error: [f64; L],
    error_coefficients: Vec<([f64; L], [f64; L])>,
    tables: [Option<&'static PeriodicTable>; L],
    /// Batch-wide: any rectangular lane, any table lane.
    any_rect: bool,
    any_table: bool,
}

impl<const L: usize> MeshLanes<L> {
    pub(super) fn new() -> Self {
        MeshLanes {
            varies: [0.0; L],
            rect: [0.0; L],
            rect_centre: [0.0; L],
            rect_half_zone: [0.0; L],
            rect_zone: [0.0; L],
            rect_low: [1.0; L],
            rect_high: [1.0; L],
            fourier: [0.0; L],
            fourier_coefficients: Vec::new(),
            error: [0.0; L],
            error_coefficients: Vec::new(),
            tables: [None; L],
            any_rect: false,
            any_table: false,
        }
    }

    /// Lane l's shapes (from its constants).
    pub(super) fn load_lane(&mut self, l: usize, k: &super::ModelLanes<L>) {
        self.varies[l] = k.mesh_varies[l];
        self.rect[l] = 0.0;
        self.fourier[l] = 0.0;
        self.tables[l] = None;
        for c in &mut self.fourier_coefficients {
            (c.0[l], c.1[l]) = (0.0, 0.0);
        }
        match k.stiffness[l] {
            StiffnessShape::Constant => {}
            StiffnessShape::Rectangular {
                contact_ratio,
                centre,
            } => {
                let z = RectangularZone::of(contact_ratio, centre);
                self.rect[l] = 1.0;
                self.rect_centre[l] = z.centre;
                self.rect_half_zone[l] = z.half_zone;
                self.rect_zone[l] = z.zone;
                self.rect_low[l] = z.low;
                self.rect_high[l] = z.high;
            }
            StiffnessShape::Fourier(coefficients) => {
                self.fourier[l] = 1.0;
                fill(&mut self.fourier_coefficients, l, coefficients);
            }
            StiffnessShape::Table(table) => self.tables[l] = Some(table),
        }
        for c in &mut self.error_coefficients {
            (c.0[l], c.1[l]) = (0.0, 0.0);
        }
        let harmonics = k.error_harmonics[l].0;
        self.error[l] = if harmonics.is_empty() { 0.0 } else { 1.0 };
        fill(&mut self.error_coefficients, l, harmonics);
        self.any_rect = self.rect.iter().any(|&x| x != 0.0);
        self.any_table = self.tables.iter().any(|t| t.is_some());
        // A shorter series leaves trailing harmonics of zeros, which add nothing.
        while self
            .fourier_coefficients
            .last()
            .is_some_and(|c| c.0.iter().chain(&c.1).all(|&x| x == 0.0))
        {
            self.fourier_coefficients.pop();
        }
        while self
            .error_coefficients
            .last()
            .is_some_and(|c| c.0.iter().chain(&c.1).all(|&x| x == 0.0))
        {
            self.error_coefficients.pop();
        }
    }

    /// Whether any lane's mesh varies.
    #[inline(always)]
    pub(super) fn any(&self) -> bool {
        super::any_nonzero(&self.varies)
    }

    /// Whether only rectangular waves vary (their stiffness takes two values a lane: the
    /// kernel keeps a Newton factor for each).
    #[inline(always)]
    pub(super) fn rectangular_only(&self) -> bool {
        self.fourier_coefficients.is_empty()
            && self.error_coefficients.is_empty()
            && !self.any_table
    }

    /// 1 where lane l is inside its rectangular wave's zone at `cycles`, else 0.
    #[inline(always)]
    fn inside_zone(&self, cycles: V<L>) -> V<L> {
        let c = V::of;
        let shifted = cycles - c(&self.rect_centre) + c(&self.rect_half_zone);
        let from_zone_start = shifted - floor_lanes(shifted);
        c(&self.rect_zone).gt(from_zone_start)
    }

    /// The lanes' low and high relative stiffness (1 where not rectangular).
    pub(super) fn rect_levels(&self, l: usize) -> (f64, f64) {
        (self.rect_low[l], self.rect_high[l])
    }

    /// k_m(t) [N/m] into `km` and the error harmonics added to `e`, `e_dot`, for the mesh
    /// phase `cycles` = ψ/2π and sin ψ, cos ψ of every lane (`trig`, asked for only where a
    /// series needs them). The same arithmetic, in the same order, as
    /// `StiffnessShape::relative_trig` and `ErrorHarmonics::value_and_slope`. Returns the
    /// rectangular lanes' zone mask (1 inside the zone, 0 outside and in other lanes).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn evaluate(
        &self,
        km_mean: &[f64; L],
        omega_mesh: &[f64; L],
        cycles: V<L>,
        trig: impl Fn() -> (V<L>, V<L>),
        km: &mut [f64; L],
        e: &mut [f64; L],
        e_dot: &mut [f64; L],
    ) -> V<L> {
        let c = V::of;
        let mut rel = V::splat(1.0);
        let mut zone = V::splat(0.0);
        if self.any_rect {
            zone = self.inside_zone(cycles) * c(&self.rect);
            let wave = V::select(zone, c(&self.rect_high), c(&self.rect_low));
            rel = V::select(c(&self.rect), wave, rel);
        }
        let needs_trig =
            !self.fourier_coefficients.is_empty() || !self.error_coefficients.is_empty();
        let (sin_psi, cos_psi) = if needs_trig {
            trig()
        } else {
            (V::splat(0.0), V::splat(0.0))
        };
        if !self.fourier_coefficients.is_empty() {
            let (mut sin_n, mut cos_n) = (sin_psi, cos_psi);
            let mut sum = V::splat(1.0);
            for (a, b) in &self.fourier_coefficients {
                sum = sum + (c(a) * cos_n + c(b) * sin_n);
                (sin_n, cos_n) = (
                    sin_n * cos_psi + cos_n * sin_psi,
                    cos_n * cos_psi - sin_n * sin_psi,
                );
            }
            rel = V::select(c(&self.fourier), sum, rel);
        }
        if self.any_table {
            // The piece of each table lane found lane by lane; its cubic in lane arithmetic.
            let fraction = cycles - floor_lanes(cycles);
            let (mut t, mut knot, mut inv_width) = ([0.0; L], [0.0; L], [0.0; L]);
            let mut cubic = [[0.0; L]; 4];
            let mut is_table = [0.0; L];
            for l in 0..L {
                if let Some(table) = self.tables[l] {
                    // (Written out: iterator adaptors stay calls inside the target-feature step.)
                    let (tl, [y0, m0, c2, c3], kl, wl) = table.piece_of(fraction.0[l]);
                    (t[l], knot[l], inv_width[l]) = (tl, kl, wl);
                    (cubic[0][l], cubic[1][l], cubic[2][l], cubic[3][l]) = (y0, m0, c2, c3);
                    is_table[l] = 1.0;
                }
            }
            let u = (c(&t) - c(&knot)) * c(&inv_width);
            let value = c(&cubic[0]) + u * (c(&cubic[1]) + u * (c(&cubic[2]) + u * c(&cubic[3])));
            rel = V::select(c(&is_table), value, rel);
        }
        *km = V::select(c(&self.varies), c(km_mean) * rel, c(km_mean)).0;
        if !self.error_coefficients.is_empty() {
            let (mut sin_n, mut cos_n) = (
                V::splat(2.0) * sin_psi * cos_psi,
                cos_psi * cos_psi - sin_psi * sin_psi,
            );
            let (mut value, mut slope, mut n) = (V::splat(0.0), V::splat(0.0), 2.0);
            for (a_cos, a_sin) in &self.error_coefficients {
                value = value + (c(a_cos) * sin_n + c(a_sin) * cos_n);
                slope = slope + V::splat(n) * (c(a_cos) * cos_n - c(a_sin) * sin_n);
                (sin_n, cos_n) = (
                    sin_n * cos_psi + cos_n * sin_psi,
                    cos_n * cos_psi - sin_n * sin_psi,
                );
                n += 1.0;
            }
            let lanes = c(&self.error);
            *e = V::select(lanes, c(e) + value, c(e)).0;
            *e_dot = V::select(lanes, c(e_dot) + c(omega_mesh) * slope, c(e_dot)).0;
        }
        zone
    }
}

/// Writes `coefficients` into lane l of the harmonic-major `lanes`, growing them as needed.
fn fill<const L: usize>(
    lanes: &mut Vec<([f64; L], [f64; L])>,
    l: usize,
    coefficients: &[(f64, f64)],
) {
    if lanes.len() < coefficients.len() {
        lanes.resize(coefficients.len(), ([0.0; L], [0.0; L]));
    }
    for (slot, &(a, b)) in lanes.iter_mut().zip(coefficients) {
        (slot.0[l], slot.1[l]) = (a, b);
    }
}
