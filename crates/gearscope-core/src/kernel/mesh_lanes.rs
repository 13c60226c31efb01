//! The mesh's time-varying terms of L lanes in vector form: k_m(t)/k̄ and the transmission
//! error's harmonics 2, 3, …, evaluated every step without a call or a division.
//!
//! The shapes of `crate::mesh` are turned, once per lane load, into lane arrays: a rectangular
//! wave into its zone (start, length, low and high values: one floor and one select a step),
//! Fourier series and error harmonics into harmonic-major coefficient lanes (a recurrence on
//! the lanes' sin ψ, cos ψ, as wide as the batch's longest series). A user's table keeps each
//! lane's current piece (its cubic and the keys it holds): a step tests the key in lane
//! arithmetic and searches the table again, lane by lane, only where the phase left its piece
//! (a few steps in a hundred). Lanes whose mesh does not vary keep k̄ and e exactly.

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
    /// Table lanes (mask), their phase start and piece key, and each lane's current piece.
    table: [f64; L],
    table_start: [f64; L],
    key_offset: [f64; L],
    key_scale: [f64; L],
    pieces: Pieces<L>,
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
            table: [0.0; L],
            table_start: [0.0; L],
            key_offset: [0.0; L],
            key_scale: [1.0; L],
            pieces: Pieces::new(),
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
        (self.table[l], self.table_start[l]) = (0.0, 0.0);
        (self.key_offset[l], self.key_scale[l]) = (0.0, 1.0);
        (self.pieces.lo[l], self.pieces.hi[l]) = (f64::NEG_INFINITY, f64::INFINITY);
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
            StiffnessShape::Table(table) => {
                self.tables[l] = Some(table);
                self.table[l] = 1.0;
                self.table_start[l] = table.start();
                (self.key_offset[l], self.key_scale[l]) = table.piece_key();
                // No key is in [∞, −∞): the first step looks the piece up.
                (self.pieces.lo[l], self.pieces.hi[l]) = (f64::INFINITY, f64::NEG_INFINITY);
            }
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
        &mut self,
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
            // Each lane keeps its piece; those whose phase left it look it up again.
            let (t, key) = self.table_key(cycles);
            let inside = self.pieces.holds(key);
            if !all_nonzero(&inside.0) {
                look_up_pieces(&self.tables, &mut self.pieces, &t.0, &key.0, &inside.0);
            }
            rel = V::select(c(&self.table), self.pieces.value(t), rel);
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

impl<const L: usize> MeshLanes<L> {
    /// The phase moved into the knots' period as `PeriodicTable::piece_of` moves it, and its
    /// key.
    #[inline(always)]
    fn table_key(&self, cycles: V<L>) -> (V<L>, V<L>) {
        let c = V::of;
        let fraction = cycles - floor_lanes(cycles);
        let t = fraction + c(&self.table_start).gt(fraction);
        (t, (t - c(&self.key_offset)) * c(&self.key_scale))
    }
}

/// Each lane's table piece: the key (t − offset)·scale is in [lo, hi) while the phase stays in
/// it (other lanes: always, as lo = −∞, hi = ∞), and its cubic in u = (t − knot)/width.
#[derive(Debug, Clone, Copy)]
struct Pieces<const L: usize> {
    lo: [f64; L],
    hi: [f64; L],
    knot: [f64; L],
    inv_width: [f64; L],
    cubic: [[f64; L]; 4],
}

impl<const L: usize> Pieces<L> {
    fn new() -> Self {
        Pieces {
            lo: [f64::NEG_INFINITY; L],
            hi: [f64::INFINITY; L],
            knot: [0.0; L],
            inv_width: [0.0; L],
            cubic: [[0.0; L]; 4],
        }
    }

    /// 1 where the lane's key is inside its piece.
    #[inline(always)]
    fn holds(&self, key: V<L>) -> V<L> {
        key.ge(V::of(&self.lo)) * V::of(&self.hi).gt(key)
    }

    /// The pieces' cubics at phase t, in the order of `PeriodicTable::relative`.
    #[inline(always)]
    fn value(&self, t: V<L>) -> V<L> {
        let c = V::of;
        let u = (t - c(&self.knot)) * c(&self.inv_width);
        let k = &self.cubic;
        c(&k[0]) + u * (c(&k[1]) + u * (c(&k[2]) + u * c(&k[3])))
    }
}

/// The pieces of the table lanes outside theirs (`inside` 0), at phases `t` in the knots'
/// period. Out of line: with 8 lanes some lane changes piece most steps, but few lanes do.
#[inline(never)]
fn look_up_pieces<const L: usize>(
    tables: &[Option<&'static PeriodicTable>; L],
    pieces: &mut Pieces<L>,
    t: &[f64; L],
    key: &[f64; L],
    inside: &[f64; L],
) {
    for l in 0..L {
        let Some(table) = tables[l] else {
            continue;
        };
        if inside[l] != 0.0 {
            continue;
        }
        let (i, cubic, knot, inv_width) = table.piece_at(t[l]);
        (pieces.lo[l], pieces.hi[l]) = table.piece_key_bounds(i);
        debug_assert!(
            key[l].is_nan() || (pieces.lo[l] <= key[l] && key[l] < pieces.hi[l]),
            "lane {l}: key {} outside its piece {i}",
            key[l]
        );
        (pieces.knot[l], pieces.inv_width[l]) = (knot, inv_width);
        for (j, cj) in cubic.into_iter().enumerate() {
            pieces.cubic[j][l] = cj;
        }
    }
}

/// Whether every lane is nonzero (written out: no iterator closure in the target-feature step).
#[inline(always)]
fn all_nonzero<const L: usize>(x: &[f64; L]) -> bool {
    let mut all = true;
    for &v in x {
        all &= v != 0.0;
    }
    all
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
