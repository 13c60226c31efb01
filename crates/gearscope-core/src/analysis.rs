//! Post-processing of a run: steady window, amplitude spectra, tooth-impact class, located
//! contact events, Poincaré points and period detection.

use crate::solver::Sample;
use serde::{Deserialize, Serialize};

/// Time grid of a fixed-step run, chosen so that every forcing harmonic falls on an FFT bin and
/// the Poincaré section (once per driving-gear revolution) falls on a step.
///
/// The step dt is shortened (never lengthened) from the requested value so that one revolution
/// 2π/ω1 is `samples_per_rev · stride` steps, and the common period Tc = (2π/ω1)·z2/gcd(z1, z2)
/// is a whole number of revolutions.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct TimeGrid {
    /// Driving-gear speed ω1 [rad/s].
    pub omega1: f64,
    /// Integration step [s] actually used.
    pub dt: f64,
    /// Analysis samples per revolution and integration steps per analysis sample.
    pub samples_per_rev: u64,
    pub stride: u64,
    /// Revolutions per common period (z2 / gcd(z1, z2)).
    pub revs_per_common_period: u64,
}

/// The analysis sampling rate is at least this many times the linear mesh-mode frequency, so
/// that impact ringing is resolved rather than aliased.
pub const SAMPLES_PER_MESH_MODE_PERIOD: f64 = 4.0;
/// ... and at least this many samples per mesh period.
pub const MIN_SAMPLES_PER_MESH_PERIOD: u64 = 16;

impl TimeGrid {
    /// `full_rate`: analyse every step (stride 1) instead of the decimated analysis rate.
    pub fn new(
        omega1: f64,
        dt_requested: f64,
        z1: u32,
        z2: u32,
        mesh_mode_rad_s: f64,
        full_rate: bool,
    ) -> TimeGrid {
        let t_rev = 2.0 * std::f64::consts::PI / omega1;
        let by_mode = (t_rev * mesh_mode_rad_s / (2.0 * std::f64::consts::PI)
            * SAMPLES_PER_MESH_MODE_PERIOD)
            .ceil() as u64;
        let mut samples_per_rev = by_mode.max(MIN_SAMPLES_PER_MESH_PERIOD * z1 as u64).max(1);
        let steps_needed = (t_rev / dt_requested).ceil().max(1.0) as u64;
        if samples_per_rev > steps_needed || full_rate {
            // The step itself is coarser than the analysis rate: sample every step.
            samples_per_rev = steps_needed;
        }
        // The largest stride that keeps at least the minimum sampling rate, then the fewest
        // samples per revolution that keep dt <= dt_requested: dt is shortened by < 1/samples.
        let stride = (steps_needed / samples_per_rev).max(1);
        let samples_per_rev = steps_needed.div_ceil(stride);
        let steps_per_rev = samples_per_rev * stride;
        TimeGrid {
            omega1,
            dt: t_rev / steps_per_rev as f64,
            samples_per_rev,
            stride,
            revs_per_common_period: crate::params::revolutions_per_common_period(z1, z2) as u64,
        }
    }

    pub fn steps_per_rev(&self) -> u64 {
        self.samples_per_rev * self.stride
    }
    pub fn revolution(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega1
    }
    pub fn common_period(&self) -> f64 {
        self.revolution() * self.revs_per_common_period as f64
    }
    pub fn steps_per_common_period(&self) -> u64 {
        self.steps_per_rev() * self.revs_per_common_period
    }
}

/// Which part of a run is analysed.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct SteadyWindow {
    /// Total steps of the run.
    pub total_steps: u64,
    /// First step of the window; the window runs to the end.
    pub start_step: u64,
    /// Whole common periods in the window (0 if only whole revolutions fit).
    pub common_periods: u64,
    /// Whole revolutions in the window.
    pub revolutions: u64,
}

impl SteadyWindow {
    /// Discards `transient_fraction` of the run and trims the rest to whole common periods
    /// (or, if none fits, whole revolutions; or, if none fits, whole analysis samples).
    pub fn new(grid: &TimeGrid, t_end: f64, transient_fraction: f64) -> SteadyWindow {
        // Whole revolutions: the window then starts on a whole revolution too, so the Poincaré
        // points fall at the same shaft angle (φ1 = 2πk) whatever the speed.
        let per_rev_steps = grid.steps_per_rev();
        let total_steps =
            ((t_end / grid.dt).round().max(1.0) as u64).div_ceil(per_rev_steps) * per_rev_steps;
        let available =
            ((1.0 - transient_fraction.clamp(0.0, 1.0)) * total_steps as f64).floor() as u64;
        let per_tc = grid.steps_per_common_period();
        let per_rev = grid.steps_per_rev();
        let (window, common_periods, revolutions) = if available >= per_tc {
            let n = available / per_tc;
            (n * per_tc, n, n * grid.revs_per_common_period)
        } else if available >= per_rev {
            let n = available / per_rev;
            (n * per_rev, 0, n)
        } else {
            ((available / grid.stride).max(1) * grid.stride, 0, 0)
        };
        SteadyWindow {
            total_steps,
            start_step: total_steps - window.min(total_steps),
            common_periods,
            revolutions,
        }
    }
    pub fn steps(&self) -> u64 {
        self.total_steps - self.start_step
    }
}

/// Single-sided amplitude spectrum of a uniformly sampled real signal.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Spectrum {
    /// Bin spacing [Hz].
    pub df: f64,
    /// Amplitudes: bin 0 is the mean, bin k > 0 is 2|X_k|/N (the amplitude of a sinusoid).
    pub amplitude: Vec<f64>,
}

impl Spectrum {
    /// The amplitude at `f` [Hz] when f is one of the bins (to 1e-6 of a bin), else NaN.
    pub fn amplitude_at(&self, f: f64) -> f64 {
        if !(self.df > 0.0) {
            return f64::NAN;
        }
        let k = f / self.df;
        let bin = k.round();
        if (k - bin).abs() > 1e-6 || bin < 1.0 {
            return f64::NAN;
        }
        self.amplitude
            .get(bin as usize)
            .copied()
            .unwrap_or(f64::NAN)
    }

    pub fn of(signal: &[f64], sample_interval: f64) -> Spectrum {
        let n = signal.len();
        if n == 0 {
            return Spectrum {
                df: 0.0,
                amplitude: vec![],
            };
        }
        // A real-input FFT (half the work of a complex one), planned once per size and
        // thread: a sweep's points share few window lengths, and planning an awkward size
        // costs as much as transforming it.
        thread_local! {
            static PLANNER: std::cell::RefCell<realfft::RealFftPlanner<f64>> =
                std::cell::RefCell::new(realfft::RealFftPlanner::new());
        }
        let plan = PLANNER.with(|p| p.borrow_mut().plan_fft_forward(n));
        let mut input = signal.to_vec();
        let mut buf = plan.make_output_vec();
        if plan.process(&mut input, &mut buf).is_err() {
            // Only a length mismatch fails, and both buffers come from the plan.
            return Spectrum {
                df: 0.0,
                amplitude: vec![],
            };
        }
        let half = n / 2 + 1;
        let amplitude = (0..half)
            .map(|k| {
                let scale = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
                    1.0
                } else {
                    2.0
                };
                // |X_k| without hypot (no overflow at these magnitudes, and 3× cheaper).
                scale * (buf[k].re * buf[k].re + buf[k].im * buf[k].im).sqrt() / n as f64
            })
            .collect();
        Spectrum {
            df: 1.0 / (n as f64 * sample_interval),
            amplitude,
        }
    }

    pub fn frequency(&self, bin: usize) -> f64 {
        bin as f64 * self.df
    }

    /// Drops the bins above `f_max` [Hz] (the bin at or just below it is kept).
    pub fn truncate_at(&mut self, f_max: f64) {
        let keep = if self.df > 0.0 {
            ((f_max / self.df).floor().min(self.amplitude.len() as f64) as usize + 1)
                .min(self.amplitude.len())
        } else {
            0
        };
        self.amplitude.truncate(keep);
    }

    /// Amplitude at the bin nearest to `f` [Hz].
    pub fn at(&self, f: f64) -> f64 {
        let k = (f / self.df).round() as usize;
        self.amplitude.get(k).copied().unwrap_or(0.0)
    }

    /// The `count` largest local maxima (excluding the mean), largest first.
    pub fn peaks(&self, count: usize, f_r: f64, f_m: f64) -> Vec<Peak> {
        let a = &self.amplitude;
        let mut idx: Vec<usize> = (1..a.len())
            .filter(|&k| a[k] > 0.0 && a[k] >= a[k - 1] && (k + 1 >= a.len() || a[k] >= a[k + 1]))
            .collect();
        idx.sort_by(|&i, &j| a[j].total_cmp(&a[i]));
        idx.truncate(count);
        idx.into_iter()
            .map(|k| {
                let f = self.frequency(k);
                Peak {
                    frequency_hz: f,
                    amplitude: a[k],
                    order_fr: f / f_r,
                    order_fm: f / f_m,
                    label: order_label(f, f_r, f_m),
                }
            })
            .collect()
    }
}

/// A spectral peak with its frequency in orders of f_r and f_m.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Peak {
    pub frequency_hz: f64,
    pub amplitude: f64,
    pub order_fr: f64,
    pub order_fm: f64,
    pub label: String,
}

/// "f_r", "2f_m", "f_m+3f_r", "0.5f_m" … or the frequency in Hz when no small order fits.
pub fn order_label(f: f64, f_r: f64, f_m: f64) -> String {
    let tol = 1e-6;
    let fr_orders = f / f_r;
    let z = (f_m / f_r).round() as i64;
    let n = fr_orders.round() as i64;
    if (fr_orders - n as f64).abs() < tol * fr_orders.max(1.0) && n > 0 {
        let m = (n as f64 / z as f64).round() as i64;
        let rem = n - m * z;
        let fm_part = match m {
            0 => String::new(),
            1 => "f_m".to_string(),
            m => format!("{m}f_m"),
        };
        if rem == 0 {
            return fm_part;
        }
        let fr_part = match rem.abs() {
            1 => "f_r".to_string(),
            r => format!("{r}f_r"),
        };
        if m == 0 {
            return fr_part;
        }
        let sign = if rem > 0 { "+" } else { "-" };
        if rem.abs() <= z / 4 {
            return format!("{fm_part}{sign}{fr_part}");
        }
        return format!("{n}f_r");
    }
    let half = 2.0 * f / f_m;
    if (half - half.round()).abs() < 1e-6 && half.round() > 0.0 {
        return format!("{}f_m", half.round() / 2.0);
    }
    format!("{f:.1} Hz")
}

/// Tooth-impact regime of a steady response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Impact {
    None,
    Single,
    Double,
}

impl Impact {
    /// Conventional classes (Kahraman & Singh): none if the teeth never separate (δmin > b),
    /// single-sided if they separate but never touch the back flank (−b ≤ δmin ≤ b),
    /// double-sided if the back flanks hit (δmin < −b).
    pub fn conventional(delta_min: f64, b: f64) -> Impact {
        if delta_min > b {
            Impact::None
        } else if delta_min >= -b {
            Impact::Single
        } else {
            Impact::Double
        }
    }

    /// The paper's literal definition (§3.2): none if δmax < b and δmin > −b; double if
    /// δmax > b and δmin < −b; single otherwise.
    pub fn paper(delta_max: f64, delta_min: f64, b: f64) -> Impact {
        match (delta_max > b, delta_min < -b) {
            (false, false) => Impact::None,
            (true, true) => Impact::Double,
            _ => Impact::Single,
        }
    }

    /// The class of a name that [`Impact::as_str`] writes.
    pub fn from_name(name: &str) -> Option<Impact> {
        [Impact::None, Impact::Single, Impact::Double]
            .into_iter()
            .find(|i| i.as_str() == name)
    }

    pub fn as_str(&self) -> &'static str {
        match self {
            Impact::None => "none",
            Impact::Single => "single",
            Impact::Double => "double",
        }
    }

    /// The class in two words, for titles and legends.
    pub fn short_name(&self) -> &'static str {
        match self {
            Impact::None => "no impact",
            Impact::Single => "single-sided",
            Impact::Double => "double-sided",
        }
    }

    pub fn describe(&self) -> &'static str {
        match self {
            Impact::None => "no tooth impact",
            Impact::Single => "single-sided impact",
            Impact::Double => "double-sided impact",
        }
    }
}

/// Note printed on every figure and summary that reports an impact class.
pub const IMPACT_DEFINITION_NOTE: &str =
    "impact classes (conventional): none = delta_min > b; single = -b <= delta_min <= b; double = delta_min < -b";

/// Statistics of δ over the steady window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DeltaStats {
    pub delta_max: f64,
    pub delta_min: f64,
    pub delta_mean: f64,
    pub delta_rms: f64,
    /// Share of the window with the teeth apart (|δ| ≤ b) and with back-flank contact (δ < −b).
    pub separated_fraction: f64,
    pub back_contact_fraction: f64,
}

impl DeltaStats {
    pub fn of(delta: &[f64], b: f64) -> DeltaStats {
        let n = delta.len().max(1) as f64;
        let mut max = f64::NEG_INFINITY;
        let mut min = f64::INFINITY;
        let mut sum = 0.0;
        let mut sum2 = 0.0;
        let mut sep = 0usize;
        let mut back = 0usize;
        for &d in delta {
            max = max.max(d);
            min = min.min(d);
            sum += d;
            sum2 += d * d;
            if d.abs() <= b {
                sep += 1;
            }
            if d < -b {
                back += 1;
            }
        }
        DeltaStats {
            delta_max: max,
            delta_min: min,
            delta_mean: sum / n,
            delta_rms: (sum2 / n).sqrt(),
            separated_fraction: sep as f64 / n,
            back_contact_fraction: back as f64 / n,
        }
    }
}

/// Which contact boundary a located event crosses (the zones of [`crate::model::Contact`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactEventKind {
    /// δ falls through +b: the drive flanks part (drive contact is lost).
    Separation,
    /// δ falls through −b: the back flanks meet.
    BackFlankHit,
}

impl ContactEventKind {
    /// The name tables and sidecars use: `separation`, `back-flank-hit`.
    pub fn name(self) -> &'static str {
        match self {
            ContactEventKind::Separation => "separation",
            ContactEventKind::BackFlankHit => "back-flank-hit",
        }
    }

    /// The deflection [m] the event crosses: +b or −b for the half backlash `b_m`.
    pub fn boundary_m(self, b_m: f64) -> f64 {
        match self {
            ContactEventKind::Separation => b_m,
            ContactEventKind::BackFlankHit => -b_m,
        }
    }
}

/// A contact event located between two samples: when δ crosses ±b, and δ there (exactly the
/// boundary).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactEvent {
    pub kind: ContactEventKind,
    /// Time of the crossing [s].
    pub t_s: f64,
    /// δ at the crossing [m]: +b for a separation, −b for a back-flank hit.
    pub delta_m: f64,
}

/// δ and dδ/dt [m, m/s] at `t_s` on the cubic Hermite interpolant between samples `a` and `b`
/// (their δ and dδ/dt at both ends): the dense output the figures draw and locate events on.
/// Exact for a cubic δ(t); `t_s` outside [a.t, b.t] extrapolates.
pub fn delta_hermite(a: &Sample, b: &Sample, t_s: f64) -> (f64, f64) {
    let h = b.t - a.t;
    if !(h > 0.0) {
        return (a.delta, a.delta_dot);
    }
    let s = (t_s - a.t) / h;
    let (s2, s3) = (s * s, s * s * s);
    let value = (2.0 * s3 - 3.0 * s2 + 1.0) * a.delta
        + (s3 - 2.0 * s2 + s) * h * a.delta_dot
        + (3.0 * s2 - 2.0 * s3) * b.delta
        + (s3 - s2) * h * b.delta_dot;
    let rate = ((6.0 * s2 - 6.0 * s) * a.delta
        + (3.0 * s2 - 4.0 * s + 1.0) * h * a.delta_dot
        + (6.0 * s - 6.0 * s2) * b.delta
        + (3.0 * s2 - 2.0 * s) * h * b.delta_dot)
        / h;
    (value, rate)
}

/// Where the Hermite interpolant of δ between `a` and `b` crosses `level` [m] between
/// `from_s` and `b.t`, given a sign change there (δ − level ≥ 0 at `from_s`, ≤ 0 at `b.t`,
/// one of them nonzero): Newton steps kept inside a shrinking bracket, bisection where a step would
/// leave it, so it always converges; to about 1e-15 of the step.
fn falling_crossing(a: &Sample, b: &Sample, from_s: f64, level: f64) -> f64 {
    let g = |t: f64| delta_hermite(a, b, t).0 - level;
    let (mut lo, mut hi) = (from_s, b.t);
    let (g_lo, g_hi) = (g(lo), g(hi));
    if g_lo == 0.0 {
        return lo;
    }
    if g_hi == 0.0 {
        return hi;
    }
    // Start at the chord's crossing (what linear interpolation would give).
    let mut t = lo + (hi - lo) * g_lo / (g_lo - g_hi);
    // 1e-15 of the step, or a few units in the last place of t where those are coarser.
    let resolution = (1e-15 * (b.t - a.t))
        .max(4.0 * f64::EPSILON * a.t.abs().max(b.t.abs()))
        .max(f64::MIN_POSITIVE);
    for _ in 0..100 {
        let (value, rate) = delta_hermite(a, b, t);
        let gt = value - level;
        if gt == 0.0 {
            return t;
        }
        if gt > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = t - gt / rate;
        let next = if rate != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= resolution || hi - lo <= resolution {
            return next.clamp(from_s, b.t);
        }
        t = next;
    }
    t.clamp(from_s, b.t)
}

/// The contact events of `samples` (in time order) with half backlash `b_m` [m]: every
/// separation (δ falls through +b, leaving drive contact) and every back-flank hit (δ falls
/// through −b, entering back contact), with the zones of [`crate::model::Contact::of`]. Each is
/// located inside its step on the cubic Hermite interpolant of δ from δ and dδ/dt at both
/// ends, not placed on a sample; its `delta_m` is exactly ±b. A step from drive to back
/// contact holds both, the separation first.
pub fn contact_events(samples: &[Sample], b_m: f64) -> Vec<ContactEvent> {
    use crate::model::Contact;
    let mut events = Vec::new();
    for w in samples.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if !(b.t > a.t) {
            continue;
        }
        let (c0, c1) = (Contact::of(a.delta, b_m), Contact::of(b.delta, b_m));
        // The back-flank crossing is sought after the separation's: δ is +b there, above −b.
        let mut from_s = a.t;
        if c0 == Contact::Drive && c1 != Contact::Drive {
            let t_s = falling_crossing(a, b, a.t, b_m);
            events.push(ContactEvent {
                kind: ContactEventKind::Separation,
                t_s,
                delta_m: b_m,
            });
            from_s = t_s;
        }
        if c0 != Contact::Back && c1 == Contact::Back {
            events.push(ContactEvent {
                kind: ContactEventKind::BackFlankHit,
                t_s: falling_crossing(a, b, from_s, -b_m),
                delta_m: -b_m,
            });
        }
    }
    events
}

/// Motion type from the Poincaré points (once per driving-gear revolution).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", tag = "kind", content = "period")]
pub enum Motion {
    /// n distinct clusters: period-n (in driving-gear revolutions).
    Periodic(u32),
    /// More clusters than the detector resolves: quasi-periodic or chaotic.
    Aperiodic,
    /// Too few Poincaré points to decide.
    Undetermined,
}

impl Motion {
    /// With `revs_per_common_period` r: a period of n·r revolutions is "period-n" (of the
    /// common period Tc, the period of the forcing); others are given in revolutions.
    pub fn describe_with(&self, revs_per_common_period: u64) -> String {
        match *self {
            Motion::Periodic(p)
                if revs_per_common_period > 0
                    && (p as u64).is_multiple_of(revs_per_common_period) =>
            {
                format!("period-{} (of Tc)", p as u64 / revs_per_common_period)
            }
            Motion::Periodic(p) => format!("period of {p} revolutions"),
            _ => self.describe(),
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Motion::Periodic(n) => format!("period of {n} revolutions"),
            Motion::Aperiodic => "aperiodic (quasi-periodic or chaotic)".into(),
            Motion::Undetermined => "undetermined (too few revolutions)".into(),
        }
    }
}

/// The motion the paper names: periodic with period n common periods Tc, quasi-periodic,
/// chaotic, or not decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionClass {
    Periodic(u32),
    QuasiPeriodic,
    Chaotic,
    Undetermined,
}

impl MotionClass {
    /// The class of a name that [`MotionClass::name`] writes.
    pub fn from_name(name: &str) -> Option<MotionClass> {
        match name {
            "quasi-periodic" => Some(MotionClass::QuasiPeriodic),
            "chaotic" => Some(MotionClass::Chaotic),
            "undetermined" => Some(MotionClass::Undetermined),
            _ => {
                let n: u32 = name.strip_prefix("period-")?.parse().ok()?;
                Some(MotionClass::Periodic(n))
            }
        }
    }

    /// `period-N`, `quasi-periodic`, `chaotic` or `undetermined` (the names scripts read).
    pub fn name(&self) -> String {
        match self {
            MotionClass::Periodic(n) => format!("period-{n}"),
            MotionClass::QuasiPeriodic => "quasi-periodic".into(),
            MotionClass::Chaotic => "chaotic".into(),
            MotionClass::Undetermined => "undetermined".into(),
        }
    }
    /// The period in common periods Tc, for periodic motion.
    pub fn period(&self) -> Option<u32> {
        match self {
            MotionClass::Periodic(n) => Some(*n),
            _ => None,
        }
    }
}

/// A section that repeats every `period_revs` revolutions, with `revs_per_tc` revolutions in a
/// common period Tc, is periodic with lcm(period_revs, revs_per_tc) / revs_per_tc periods Tc.
pub fn period_in_common_periods(period_revs: u32, revs_per_tc: u32) -> u32 {
    let (p, r) = (period_revs.max(1), revs_per_tc.max(1));
    p / crate::params::gcd(p, r)
}

impl Motion {
    /// The verdict of the section alone: a closed section is periodic (its period in common
    /// periods Tc), anything else undetermined, since a section cannot tell quasi-periodic
    /// motion from chaos (the exponents can: [`crate::lyapunov::classify`]).
    pub fn class(&self, revs_per_common_period: u64) -> MotionClass {
        match *self {
            Motion::Periodic(n) => MotionClass::Periodic(period_in_common_periods(
                n,
                revs_per_common_period.min(u32::MAX as u64) as u32,
            )),
            _ => MotionClass::Undetermined,
        }
    }
}

/// Smallest period p (in samples) such that the sequence repeats itself within a relative
/// tolerance: point i and i + p agree for all i. Needs at least two full periods.
/// `points` are vectors of equal length, `scale` the per-component scale for the tolerance.
pub fn detect_period(
    points: &[Vec<f64>],
    scale: &[f64],
    rel_tol: f64,
    max_period: usize,
) -> Motion {
    let n = points.len();
    if n < 2 {
        return Motion::Undetermined;
    }
    for p in 1..=max_period.min(n / 2) {
        let repeats = (0..n - p).all(|i| {
            points[i]
                .iter()
                .zip(&points[i + p])
                .zip(scale)
                .all(|((a, b), s)| (a - b).abs() <= rel_tol * s.max(f64::MIN_POSITIVE))
        });
        if repeats {
            return Motion::Periodic(p as u32);
        }
    }
    if n / 2 < max_period {
        // Could not rule out a longer period with this few points.
        return Motion::Undetermined;
    }
    Motion::Aperiodic
}

/// Number of distinct clusters among the points: a point joins the first cluster whose seed is
/// within `rel_tol · scale` in every component, else seeds a new one.
pub fn count_clusters(points: &[Vec<f64>], scale: &[f64], rel_tol: f64) -> usize {
    let mut seeds: Vec<&Vec<f64>> = Vec::new();
    for p in points {
        let near = seeds.iter().any(|s| {
            s.iter()
                .zip(p)
                .zip(scale)
                .all(|((a, b), sc)| (a - b).abs() <= rel_tol * sc.max(f64::MIN_POSITIVE))
        });
        if !near {
            seeds.push(p);
        }
    }
    seeds.len()
}

/// Poincaré points closer than this share of each signal's steady range count as one point
/// (period detection and cluster counts).
pub const SECTION_REL_TOL: f64 = 1e-3;
/// Longest period looked for, in section points.
pub const MAX_SECTION_PERIOD: usize = 16;

/// A sample as the vector the section compares: (y1, θ1, y2, θ2, δ).
fn section_vector(s: &Sample) -> [f64; 5] {
    [s.q[0], s.q[1], s.q[2], s.q[3], s.delta]
}

/// Each section component's range over `samples` (the steady motion's amplitude), the scale of
/// the section's tolerance.
fn section_scale(samples: &[Sample]) -> Vec<f64> {
    let mut lo = [f64::INFINITY; 5];
    let mut hi = [f64::NEG_INFINITY; 5];
    for s in samples {
        for (i, x) in section_vector(s).into_iter().enumerate() {
            lo[i] = lo[i].min(x);
            hi[i] = hi[i].max(x);
        }
    }
    (0..5).map(|i| (hi[i] - lo[i]).max(1e-15)).collect()
}

/// Motion type and number of distinct clusters of the Poincaré points `section`, with the
/// tolerance scaled by each signal's range over `range_over` (the steady samples).
pub fn section_motion(section: &[Sample], range_over: &[Sample]) -> (Motion, usize) {
    let scale = section_scale(range_over);
    let vecs: Vec<Vec<f64>> = section.iter().map(|s| section_vector(s).to_vec()).collect();
    let clusters = count_clusters(&vecs, &scale, SECTION_REL_TOL);
    let motion = if vecs.len() < 4 {
        Motion::Undetermined
    } else {
        detect_period(
            &vecs,
            &scale,
            SECTION_REL_TOL,
            (vecs.len() / 2).min(MAX_SECTION_PERIOD),
        )
    };
    (motion, clusters)
}

/// How far the Poincaré points `section` are from closing: for the period p (1 to
/// [`MAX_SECTION_PERIOD`] points) that the last points come closest to repeating with, the
/// largest mismatch |P_(i+p) − P_i| over the first p points and over the last p points, in units
/// of the section's tolerance (as [`section_motion`] scales it): (start, end). A section
/// converging onto a periodic orbit has start > 1 ≥ end. None with fewer than two periods.
pub fn section_mismatch(section: &[Sample], range_over: &[Sample]) -> Option<(f64, f64)> {
    let scale = section_scale(range_over);
    let vecs: Vec<[f64; 5]> = section.iter().map(section_vector).collect();
    let n = vecs.len();
    let over = |p: usize, from: usize| -> f64 {
        (from..from + p)
            .flat_map(|i| (0..5).map(move |c| (i, c)))
            .map(|(i, c)| {
                (vecs[i + p][c] - vecs[i][c]).abs()
                    / (SECTION_REL_TOL * scale[c].max(f64::MIN_POSITIVE))
            })
            .fold(0.0f64, f64::max)
    };
    (1..=MAX_SECTION_PERIOD.min(n / 2))
        .map(|p| (over(p, 0), over(p, n - 2 * p)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The analysis of one steady window: what a finished case, a sweep point, the live run and
/// the figures all report, computed in one place.
#[derive(Debug, Clone)]
pub struct SteadyAnalysis {
    pub stats: DeltaStats,
    /// Conventional and literal (the paper's) impact classes.
    pub impact: Impact,
    pub impact_paper: Impact,
    /// Amplitude spectrum of δ over the window.
    pub delta_spectrum: Spectrum,
    /// Motion type from the Poincaré points, and their distinct clusters.
    pub motion: Motion,
    pub poincare_clusters: usize,
}

impl SteadyAnalysis {
    /// `window`: the whole-period window's samples, `sample_interval_s` apart; `section`: its
    /// Poincaré points; `b`: the half backlash [m]; `range_over`: the samples whose ranges
    /// scale the section's tolerance.
    pub fn of(
        window: &[Sample],
        section: &[Sample],
        range_over: &[Sample],
        b: f64,
        sample_interval_s: f64,
    ) -> SteadyAnalysis {
        let delta: Vec<f64> = window.iter().map(|s| s.delta).collect();
        let stats = DeltaStats::of(&delta, b);
        let (motion, poincare_clusters) = section_motion(section, range_over);
        SteadyAnalysis {
            stats,
            impact: Impact::conventional(stats.delta_min, b),
            impact_paper: Impact::paper(stats.delta_max, stats.delta_min, b),
            delta_spectrum: Spectrum::of(&delta, sample_interval_s),
            motion,
            poincare_clusters,
        }
    }
}

#[cfg(test)]
mod contact_event_tests {
    use super::*;

    /// δ = 2b cos ωt sampled 11 times a period: it falls through +b at ωt = π/3 and through
    /// −b at ωt = 2π/3 (mod 2π). The located times are within 1/1000 of the sample spacing
    /// of those (a placement on the next sample is 0.47 to 0.63 spacings off here).
    #[test]
    fn located_crossings_of_a_cosine_are_its_exact_crossings() {
        let (b, omega) = (3e-5, 2.0 * std::f64::consts::PI * 800.0);
        let period = std::f64::consts::TAU / omega;
        let h = period / 11.0;
        let samples: Vec<Sample> = (0..=44)
            .map(|k| {
                let t = 0.3 * h + k as f64 * h;
                let phase = omega * t;
                Sample::of_delta(t, 2.0 * b * phase.cos(), -2.0 * b * omega * phase.sin())
            })
            .collect();
        let events = contact_events(&samples, b);
        assert_eq!(events.len(), 8, "four periods: four of each, {events:?}");
        for (i, e) in events.iter().enumerate() {
            let (kind, base) = if i % 2 == 0 {
                (ContactEventKind::Separation, std::f64::consts::FRAC_PI_3)
            } else {
                (
                    ContactEventKind::BackFlankHit,
                    2.0 * std::f64::consts::FRAC_PI_3,
                )
            };
            assert_eq!(e.kind, kind, "event {i}");
            assert_eq!(e.delta_m, kind.boundary_m(b), "δ is exactly the boundary");
            let k = ((omega * e.t_s - base) / std::f64::consts::TAU).round();
            let exact = (base + k * std::f64::consts::TAU) / omega;
            assert!(
                (e.t_s - exact).abs() < 1e-3 * h,
                "event {i} at {:e} s, exact {exact:e} s: {:.2e} spacings off",
                e.t_s,
                (e.t_s - exact).abs() / h
            );
        }
    }

    /// The interpolant is exact for a cubic, so a cubic's crossing is found to round-off.
    #[test]
    fn a_cubic_crossing_is_located_to_round_off() {
        let (b, t_root) = (5e-5, 0.0137);
        let delta = |t: f64| {
            let x = t - t_root;
            (b - 4e3 * x * x * x - 2e-2 * x, -1.2e4 * x * x - 2e-2)
        };
        let (t0, t1) = (0.0130, 0.0150);
        let (d0, r0) = delta(t0);
        let (d1, r1) = delta(t1);
        let events = contact_events(
            &[Sample::of_delta(t0, d0, r0), Sample::of_delta(t1, d1, r1)],
            b,
        );
        assert_eq!(events.len(), 1);
        assert!(
            (events[0].t_s - t_root).abs() < 1e-12,
            "at {:e}, root {t_root:e}",
            events[0].t_s
        );
    }

    /// One step from drive to back contact holds both events, the separation first, and both
    /// inside the step; rising through the boundaries is no event.
    #[test]
    fn a_step_through_the_whole_gap_holds_both_events_in_order() {
        let b = 2e-5;
        let down = [
            Sample::of_delta(1.0, 2.0 * b, -4.0 * b),
            Sample::of_delta(2.0, -2.0 * b, -4.0 * b),
        ];
        let events = contact_events(&down, b);
        let kinds: Vec<_> = events.iter().map(|e| e.kind).collect();
        assert_eq!(
            kinds,
            [ContactEventKind::Separation, ContactEventKind::BackFlankHit]
        );
        assert!(1.0 < events[0].t_s && events[0].t_s < events[1].t_s && events[1].t_s < 2.0);
        // A straight line through ±b (the slopes agree with the chord): at 1.25 and 1.75.
        assert!((events[0].t_s - 1.25).abs() < 1e-12 && (events[1].t_s - 1.75).abs() < 1e-12);
        let up = [
            Sample::of_delta(1.0, -2.0 * b, 4.0 * b),
            Sample::of_delta(2.0, 2.0 * b, 4.0 * b),
        ];
        assert!(contact_events(&up, b).is_empty());
    }
}
