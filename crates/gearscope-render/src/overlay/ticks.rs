//! Axis ticks and the typesetting of figure text as plain arithmetic (no egui, no GPU):
//! "nice" positions, 4 to 6 of them where their labels fit ([`fitted_axis_ticks`]), one label
//! format per axis (the same decimals on every tick), SI prefixes chosen from the range (one
//! per quantity across a figure with a [`PrefixPlan`]), the minus sign U+2212, powers of ten
//! on log axes, and plain notation (`f_m`, `θ1`, `1e-5`) set as a typesetter would
//! ([`typeset`]: fₘ, θ₁, 1e−5).

/// How an axis maps data to labels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisScale {
    Linear,
    /// The plotted data are log10 of the values; ticks are labelled with the values
    /// (decades where the range spans at least one).
    Log10,
}

/// The fewest and most ticks an axis gets where its labels fit (what a journal's style sheet
/// asks: enough to read values off, few enough to stay apart).
pub const MIN_TICKS: usize = 4;
pub const MAX_TICKS: usize = 6;

/// The room an axis's tick labels have.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickRoom {
    /// Length of the axis [pt].
    pub length_pt: f32,
    /// Size of the tick labels [pt].
    pub font_pt: f32,
    /// The labels stand side by side along the axis (an x axis), else stacked (a y axis or a
    /// colour bar).
    pub side_by_side: bool,
}

/// Quantities a [`PrefixPlan`] holds at most (a figure has a handful).
const PLAN_CAPACITY: usize = 16;

/// One SI prefix per quantity across a figure's panels: the largest magnitude each axis
/// label (a quantity with its unit, "time t [s]") reaches in any panel, so that every axis
/// of that label gets the prefix of the largest (not ms in one panel, s in the next).
/// A fixed-size table so that it can travel in `Copy` styles.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PrefixPlan {
    /// (hash of the label, largest magnitude in the label's base unit).
    entries: [(u64, f64); PLAN_CAPACITY],
    len: usize,
}

impl PrefixPlan {
    /// Counts an axis of `label` over `range` (data in the unit the label names).
    pub fn include(&mut self, label: &str, range: [f64; 2]) {
        let magnitude = range[0].abs().max(range[1].abs());
        if !magnitude.is_finite() || split_unit(label).is_none() {
            return;
        }
        let key = label_key(label);
        let len = self.len;
        if let Some(e) = self.entries[..len].iter_mut().find(|e| e.0 == key) {
            e.1 = e.1.max(magnitude);
        } else if len < PLAN_CAPACITY {
            self.entries[len] = (key, magnitude);
            self.len += 1;
        }
    }

    /// The largest magnitude counted for `label`, if any.
    pub fn magnitude(&self, label: &str) -> Option<f64> {
        let key = label_key(label);
        self.entries[..self.len]
            .iter()
            .find(|e| e.0 == key)
            .map(|e| e.1)
    }
}

fn label_key(label: &str) -> u64 {
    use std::hash::{Hash, Hasher};
    // Fixed keys: the same label gives the same key in every run.
    let mut h = std::collections::hash_map::DefaultHasher::new();
    label.hash(&mut h);
    h.finish()
}

/// "Nice" tick positions (1-2-5 × 10^k steps) inside [min, max], about `target_count` of
/// them; empty for an empty or non-finite range.
pub fn nice_ticks(min: f64, max: f64, target_count: usize) -> Vec<f64> {
    let (lo, hi) = if min <= max { (min, max) } else { (max, min) };
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return if lo.is_finite() { vec![lo] } else { Vec::new() };
    }
    let step = nice_step(span / target_count.max(1) as f64);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).take(1000).map(|i| i as f64 * step).collect()
}

fn nice_step(raw: f64) -> f64 {
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    // Round to the nearest of 1, 2, 5, 10 on a log scale (geometric midpoints), so the
    // count stays close to the target both ways.
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Formats a tick value for ticks spaced `step` apart: plain decimals for moderate
/// magnitudes, otherwise compact scientific notation such as `2.5e-5` (ASCII, for file
/// names and logs; figure ticks come from [`labelled_axis_ticks`] and
/// [`fitted_axis_ticks`], which write the minus sign).
pub fn format_tick(value: f64, step: f64) -> String {
    let step = step.abs();
    if value.abs() < step * 1e-6 || value == 0.0 {
        return "0".into();
    }
    let mag = value.abs();
    if !(1e-3..1e5).contains(&mag) {
        let e = mag.log10().floor();
        let decimals = (e - step.log10().floor()).clamp(0.0, 6.0) as usize;
        let mantissa = value / 10f64.powf(e);
        let m = format!("{mantissa:.decimals$}");
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            m
        };
        format!("{m}e{}", e as i32)
    } else {
        let decimals = (-(step.log10().floor())).clamp(0.0, 9.0) as usize;
        format!("{value:.decimals$}")
    }
}

/// Units that get an SI prefix chosen from the axis range when an axis label ends in them
/// ("δ [m]" → "δ [µm]" with ticks in µm).
const PREFIXED_UNITS: &[&str] = &["m", "Hz", "rad", "s", "N", "m/s", "N·m", "N m"];

/// The SI prefix for values up to `max_abs` in size: none from 0.1 to 10⁴ (so 6000 rad/s stays
/// 6000), else the power 10^(3k) that brings them to 1..1000.
pub fn si_prefix(max_abs: f64) -> (f64, &'static str) {
    if !(max_abs.is_finite() && max_abs > 0.0) || (0.1..1e4).contains(&max_abs) {
        return (1.0, "");
    }
    let k = (max_abs.log10() / 3.0).floor().clamp(-4.0, 3.0) as i32;
    let prefix = match k {
        -4 => "p",
        -3 => "n",
        -2 => "µ",
        -1 => "m",
        1 => "k",
        2 => "M",
        3 => "G",
        _ => "",
    };
    (10f64.powi(3 * k), prefix)
}

/// `value` in `unit` with the SI prefix that suits it and `digits` significant digits, for
/// text: `si_text(-6.786e-5, "m", 4)` is "−67.86 µm", `si_text(0.0, "m", 3)` is "0 m".
pub fn si_text(value: f64, unit: &str, digits: usize) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value} {unit}");
    }
    // In text, 0.1 to 1 reads better in milli- (120 ms, not 0.120 s).
    let (factor, prefix) = match si_prefix(value.abs()) {
        (f, "") if value.abs() < 1.0 => (f * 1e-3, "m"),
        p => p,
    };
    let v = value / factor;
    let int_digits = (v.abs().log10().floor() as i32 + 1).max(1) as usize;
    let decimals = digits.saturating_sub(int_digits);
    let text = with_minus(&format!("{v:.decimals$}"));
    format!("{text} {prefix}{unit}")
}

/// A number's text with the minus sign U+2212 for a leading '-', and no sign on a zero
/// ("-0.00" is "0.00").
fn with_minus(number: &str) -> String {
    match number.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        Some(rest) => format!("−{rest}"),
        None => number.to_string(),
    }
}

/// Splits "name [unit]" into its name and unit.
fn split_unit(label: &str) -> Option<(&str, &str)> {
    let body = label.strip_suffix(']')?;
    let open = body.rfind(" [")?;
    Some((&body[..open], &body[open + 2..]))
}

/// The factor the values of an axis labelled `label` are divided by, and the label that says
/// so: the SI prefix of the quantity's largest magnitude (the plan's, across the figure, or
/// this range's) for a linear axis in an SI unit; a power of ten (×10⁻³) for other linear
/// axes whose numbers would be very large or small; else 1 and the label as it is.
fn axis_factor(range: [f64; 2], scale: AxisScale, label: &str, plan: &PrefixPlan) -> (f64, String) {
    if scale == AxisScale::Log10 {
        return (1.0, label.to_string());
    }
    let own = range[0].abs().max(range[1].abs());
    if let Some((name, unit)) = split_unit(label) {
        if PREFIXED_UNITS.contains(&unit) {
            let magnitude = plan.magnitude(label).map_or(own, |m| m.max(own));
            let (factor, prefix) = si_prefix(magnitude);
            return (factor, format!("{name} [{prefix}{unit}]"));
        }
    }
    if !(own.is_finite() && own > 0.0) || (1e-2..1e5).contains(&own) {
        return (1.0, label.to_string());
    }
    let e = 3 * (own.log10() / 3.0).floor() as i32;
    let times = format!("×10{}", superscript(i64::from(e)));
    let label = match split_unit(label) {
        Some((name, unit)) => format!("{name} [{times} {unit}]"),
        None if label.is_empty() => times,
        None => format!("{label} ({times})"),
    };
    (10f64.powi(e), label)
}

/// Ticks of one axis with the label they go with, about `target_count` of them: a linear
/// axis whose label ends in an SI unit ([`PREFIXED_UNITS`]) is written with the prefix that
/// suits its range (the label says it), and every tick of an axis has one format (the same
/// decimals throughout; powers of ten on a log axis). See [`fitted_axis_ticks`] for ticks
/// chosen by the room their labels have.
pub fn labelled_axis_ticks(
    range: [f64; 2],
    scale: AxisScale,
    target_count: usize,
    label: &str,
) -> (Vec<(f64, String)>, String) {
    let (factor, label) = axis_factor(range, scale, label, &PrefixPlan::default());
    let Some((lo, hi)) = ordered(range) else {
        return (single_tick(range, factor), label);
    };
    let target = target_count.max(1) as f32;
    let best = candidates(lo, hi, scale, factor)
        .into_iter()
        .min_by(|a, b| {
            let da = (a.values.len() as f32 - target).abs();
            let db = (b.values.len() as f32 - target).abs();
            da.total_cmp(&db).then(a.niceness.cmp(&b.niceness))
        });
    (best.map(Candidate::ticks).unwrap_or_default(), label)
}

/// Ticks of one axis chosen for the room their labels have: 4 to 6 ([`MIN_TICKS`],
/// [`MAX_TICKS`]) at "nice" steps (1, 2, 2.5 or 5 × 10^k, 4 × 10^k where none of those gives
/// 4 to 6; decades, every one or every n-th, or 1-2-5 on a log axis)
/// whose labels do not touch, preferring the plainest steps and five ticks; where no such
/// choice fits, the count nearest that range that does (fewer rather than overlapping
/// labels). Labels as [`labelled_axis_ticks`], with the SI prefix of the quantity's largest
/// magnitude in `plan` (one prefix per quantity across a figure).
pub fn fitted_axis_ticks(
    range: [f64; 2],
    scale: AxisScale,
    label: &str,
    room: TickRoom,
    plan: &PrefixPlan,
) -> (Vec<(f64, String)>, String) {
    let (factor, label) = axis_factor(range, scale, label, plan);
    let Some((lo, hi)) = ordered(range) else {
        return (single_tick(range, factor), label);
    };
    let all = candidates(lo, hi, scale, factor);
    let outside = |n: usize| {
        if n < MIN_TICKS {
            MIN_TICKS - n
        } else {
            n.saturating_sub(MAX_TICKS)
        }
    };
    let score = |c: &Candidate| {
        let n = c.values.len();
        (
            outside(n),
            f32::from(c.niceness) + 0.6 * (n as f32 - 5.0).abs(),
        )
    };
    let fitting = all
        .iter()
        .filter(|c| !c.values.is_empty() && c.fits(lo, hi, &room))
        .min_by(|a, b| {
            let (oa, sa) = score(a);
            let (ob, sb) = score(b);
            oa.cmp(&ob).then(sa.total_cmp(&sb))
        });
    let chosen = fitting.or_else(|| {
        // Nothing fits: the fewest ticks (their labels are thinned where they still meet).
        all.iter().filter(|c| !c.values.is_empty()).min_by(|a, b| {
            a.values
                .len()
                .cmp(&b.values.len())
                .then(a.niceness.cmp(&b.niceness))
        })
    });
    (
        chosen.cloned().map(Candidate::ticks).unwrap_or_default(),
        label,
    )
}

/// The range in order, when it has a finite, positive span.
fn ordered(range: [f64; 2]) -> Option<(f64, f64)> {
    let (lo, hi) = (range[0].min(range[1]), range[0].max(range[1]));
    (hi - lo > 0.0 && (hi - lo).is_finite()).then_some((lo, hi))
}

/// The one tick of an empty range (none for a non-finite one).
fn single_tick(range: [f64; 2], factor: f64) -> Vec<(f64, String)> {
    let v = range[0];
    if !v.is_finite() {
        return Vec::new();
    }
    let scaled = v / factor;
    let decimals = if scaled == 0.0 {
        0
    } else {
        (3 - scaled.abs().log10().floor() as i32).clamp(0, 6) as usize
    };
    vec![(v, with_minus(&format!("{scaled:.decimals$}")))]
}

/// One choice of ticks: positions in data units, labels, and how plain its step is (0 for
/// 1 × 10^k; higher is less plain).
#[derive(Clone, Debug)]
struct Candidate {
    values: Vec<f64>,
    labels: Vec<String>,
    niceness: u8,
}

impl Candidate {
    fn ticks(self) -> Vec<(f64, String)> {
        self.values.into_iter().zip(self.labels).collect()
    }

    /// Whether neighbouring labels stay apart on an axis of `room` over `lo..hi`: side by
    /// side, their estimated widths and 0.4 em between; stacked, 1.15 em from centre to
    /// centre (a digit's ink is 0.73 em tall).
    fn fits(&self, lo: f64, hi: f64, room: &TickRoom) -> bool {
        let pt_per_unit = f64::from(room.length_pt) / (hi - lo);
        self.values
            .windows(2)
            .zip(self.labels.windows(2))
            .all(|(v, l)| {
                let gap = ((v[1] - v[0]).abs() * pt_per_unit) as f32;
                let need = if room.side_by_side {
                    0.5 * (label_width_em(&l[0]) + label_width_em(&l[1])) * room.font_pt
                        + 0.4 * room.font_pt
                } else {
                    1.15 * room.font_pt
                };
                gap >= need
            })
    }
}

/// Every tick choice for `lo..hi` (data units; exponents on a log axis), labels divided by
/// `factor`.
fn candidates(lo: f64, hi: f64, scale: AxisScale, factor: f64) -> Vec<Candidate> {
    match scale {
        AxisScale::Linear => linear_candidates(lo, hi, factor),
        AxisScale::Log10 => log_candidates(lo, hi),
    }
}

/// Steps of 1, 5, 2, 2.5 and 4 × 10^k (in that order of plainness) from about a tenth of the
/// span to more than all of it.
fn linear_candidates(lo: f64, hi: f64, factor: f64) -> Vec<Candidate> {
    let span = hi - lo;
    let e0 = span.log10().floor() as i32;
    let mut out = Vec::new();
    for e in (e0 - 1)..=(e0 + 1) {
        // 4 × 10^k last: it fills the gap where 5 gives three ticks and 2.5 seven.
        for (niceness, mantissa) in [(0u8, 1.0), (1, 5.0), (2, 2.0), (3, 2.5), (4, 4.0)] {
            let step = mantissa * 10f64.powi(e);
            let first = (lo / step - 1e-9).ceil() as i64;
            let last = (hi / step + 1e-9).floor() as i64;
            if last < first || last - first > 120 {
                continue;
            }
            let values: Vec<f64> = (first..=last).map(|i| i as f64 * step).collect();
            let decimals = decimals_for(step / factor);
            let labels = values
                .iter()
                .map(|v| with_minus(&format!("{:.decimals$}", v / factor)))
                .collect();
            out.push(Candidate {
                values,
                labels,
                niceness,
            });
        }
    }
    out
}

/// The fewest decimals that write every multiple of `step` exactly.
fn decimals_for(step: f64) -> usize {
    let step = step.abs();
    (0..=9)
        .find(|&d| {
            let s = step * 10f64.powi(d as i32);
            (s - s.round()).abs() <= 1e-6 * s.max(1.0)
        })
        .unwrap_or(9)
}

/// Decades (every one, or every 2nd, 3rd, 5th, 10th), then 1-2-5 and 1-3 within decades
/// (short ranges); `lo..hi` in exponents. Labels are powers of ten (10⁻⁴, 2×10⁻⁵), or whole
/// numbers when every tick is one from 1 to 10⁴.
fn log_candidates(lo: f64, hi: f64) -> Vec<Candidate> {
    let mut out = Vec::new();
    let (d0, d1) = (lo.ceil() as i64, hi.floor() as i64);
    if d1 - d0 < 400 {
        for (niceness, every) in [
            (0u8, 1i64),
            (1, 2),
            (1, 5),
            (1, 10),
            (2, 3),
            (2, 4),
            (2, 20),
        ] {
            // Every `every`-th decade from each start (10⁻⁹, 10⁻⁷ … as well as 10⁻⁸, 10⁻⁶ …).
            for offset in 0..every.min(4) {
                let decades: Vec<i64> = (d0..=d1)
                    .filter(|k| (k - offset).rem_euclid(every) == 0)
                    .collect();
                if !decades.is_empty() {
                    let values: Vec<(i64, f64)> = decades.iter().map(|&k| (k, 1.0)).collect();
                    out.push(log_candidate(&values, niceness));
                }
            }
        }
    }
    if hi - lo < 6.0 {
        for (niceness, mantissas) in [(3u8, &[1.0, 2.0, 5.0][..]), (3, &[1.0, 3.0][..])] {
            let mut values = Vec::new();
            for k in (lo.floor() as i64)..=(hi.floor() as i64) {
                for &m in mantissas {
                    let v = (m * 10f64.powi(k as i32)).log10();
                    if v >= lo - 1e-9 && v <= hi + 1e-9 {
                        values.push((k, m));
                    }
                }
            }
            if !values.is_empty() {
                out.push(log_candidate(&values, niceness));
            }
        }
    }
    out
}

/// A log axis's ticks at `mantissa × 10^exponent`.
fn log_candidate(ticks: &[(i64, f64)], niceness: u8) -> Candidate {
    let whole = ticks.iter().all(|&(k, _)| (0..=4).contains(&k));
    let labels = ticks
        .iter()
        .map(|&(k, m)| {
            if whole {
                format!("{}", (m * 10f64.powi(k as i32)).round())
            } else if m == 1.0 {
                format!("10{}", superscript(k))
            } else {
                format!("{m}×10{}", superscript(k))
            }
        })
        .collect();
    Candidate {
        values: ticks
            .iter()
            .map(|&(k, m)| (m * 10f64.powi(k as i32)).log10())
            .collect(),
        labels,
        niceness,
    }
}

/// An integer in superscript digits: -4 is "⁻⁴".
fn superscript(n: i64) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            '9' => '⁹',
            c => c,
        })
        .collect()
}

/// A label's width [em] in DejaVu Sans, from its characters' advances (digits 0.64 em, the
/// minus sign 0.84 em, …), as an estimate for arithmetic that has no font at hand.
pub fn label_width_em(label: &str) -> f32 {
    label
        .chars()
        .map(|c| match c {
            '0'..='9' => 0.636,
            '.' | ',' | ' ' | ':' => 0.3185,
            '-' => 0.361,
            '−' | '×' | '+' | '=' => 0.838,
            '⁰'..='⁹' | '¹' | '²' | '³' | '⁻' => 0.401,
            'e' => 0.615,
            _ => 0.62,
        })
        .sum()
}

/// Keeps every k-th x tick (counted from the one nearest zero) so that no two labels overlap
/// in a narrow plot: label widths are estimated ([`label_width_em`]) at `font_size_pt`.
pub(super) fn thin_x_ticks(ticks: Vec<(f32, String)>, font_size_pt: f32) -> Vec<(f32, String)> {
    if ticks.len() < 2 {
        return ticks;
    }
    // The most room two neighbours need, centre to centre (a hair below the fitting rule's,
    // so that ticks it chose are never thinned).
    let need = ticks
        .windows(2)
        .map(|w| (0.5 * (label_width_em(&w[0].1) + label_width_em(&w[1].1)) + 0.35) * font_size_pt)
        .fold(0.0f32, f32::max);
    let spacing = ticks
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).abs())
        .fold(f32::INFINITY, f32::min);
    let every = (need / spacing.max(1e-3)).ceil().max(1.0) as usize;
    if every <= 1 {
        return ticks;
    }
    let anchor = ticks
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let za = is_zero_label(&a.1 .1);
            let zb = is_zero_label(&b.1 .1);
            zb.cmp(&za).then(a.0.cmp(&b.0))
        })
        .map_or(0, |(i, _)| i);
    ticks
        .into_iter()
        .enumerate()
        .filter(|(i, _)| i.abs_diff(anchor) % every == 0)
        .map(|(_, t)| t)
        .collect()
}

/// "0", "0.00", "−0.0": a label of zero.
fn is_zero_label(label: &str) -> bool {
    let digits = label.trim_start_matches(['-', '−']);
    !digits.is_empty() && digits.chars().all(|c| c == '0' || c == '.')
}

/// Plain notation set as a typesetter would, for figure text:
/// - a symbol's subscript written with `_` becomes Unicode subscripts where every character
///   has one: `f_m` → fₘ, `e_r` → eᵣ, `2f_m` → 2fₘ, `k_s1` → kₛ₁ (`r_b1`, `T_dm` stay: Unicode
///   has no subscript b or d);
/// - a one-letter symbol followed by digits becomes subscripted: `θ1` → θ₁, `y1` → y₁,
///   `dθ1/dt` → dθ₁/dt (not `2e5`, `A4x`, `Fig. 2`);
/// - a hyphen before a digit that is a minus sign becomes U+2212: `-5`, `= -5`, `1e-5`, `(-2`
///   (not the hyphen of `period-1` or `4-DOF`).
///
/// Text already set so is left as it is.
pub fn typeset(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len() + 8);
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c == '-' && starts_number(&chars, i + 1) && is_minus_context(&chars, i) {
            out.push('−');
            i += 1;
            continue;
        }
        if c.is_alphabetic() {
            // `x_abc`: a run of letters and digits after the underscore.
            if chars.get(i + 1) == Some(&'_') && starts_symbol(&chars, i, true) {
                let end = (i + 2..chars.len())
                    .find(|&j| !chars[j].is_alphanumeric())
                    .unwrap_or(chars.len());
                let run: Option<String> = chars[i + 2..end].iter().map(|&r| subscript(r)).collect();
                match run {
                    Some(run) if !run.is_empty() && chars.get(end) != Some(&'_') => {
                        out.push(c);
                        out.push_str(&run);
                        i = end;
                        continue;
                    }
                    _ => {}
                }
            }
            // `θ1`: digits right after a one-letter symbol, then the end of the word.
            if starts_symbol(&chars, i, false) {
                let end = (i + 1..chars.len())
                    .find(|&j| !chars[j].is_ascii_digit())
                    .unwrap_or(chars.len());
                let word_ends = match chars.get(end) {
                    None => true,
                    Some('.') => !chars.get(end + 1).is_some_and(|d| d.is_ascii_digit()),
                    Some(&n) => !(n.is_alphanumeric() || n == '_'),
                };
                if end > i + 1 && word_ends {
                    out.push(c);
                    chars[i + 1..end]
                        .iter()
                        .filter_map(|&d| subscript(d))
                        .for_each(|s| out.push(s));
                    i = end;
                    continue;
                }
            }
        }
        out.push(c);
        i += 1;
    }
    out
}

/// A number starts at `chars[i]`: a digit, or a point and a digit.
fn starts_number(chars: &[char], i: usize) -> bool {
    match chars.get(i) {
        Some(d) if d.is_ascii_digit() => true,
        Some('.') => chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()),
        _ => false,
    }
}

/// The hyphen at `chars[i]` (before a number) is a minus sign: it starts the text or follows
/// a space, an opening bracket or an operator, or it is an exponent's sign (`1e-5`).
fn is_minus_context(chars: &[char], i: usize) -> bool {
    let Some(&prev) = i.checked_sub(1).and_then(|p| chars.get(p)) else {
        return true;
    };
    if prev.is_whitespace() || "([{=,;:/<>±×≈~|".contains(prev) {
        return true;
    }
    // `1e-5`, `2.5E-3`.
    matches!(prev, 'e' | 'E')
        && i.checked_sub(2)
            .and_then(|p| chars.get(p))
            .is_some_and(|d| d.is_ascii_digit() || *d == '.')
}

/// The letter at `chars[i]` begins a symbol: nothing alphanumeric (nor a path's or key's
/// separator) before it, except `d` (a derivative, `dθ1/dt`) at the start of a word, or
/// digits (a multiple, `2f_m`) where `after_digits`.
fn starts_symbol(chars: &[char], i: usize, after_digits: bool) -> bool {
    let before = |k: usize| i.checked_sub(k).and_then(|p| chars.get(p)).copied();
    match before(1) {
        None => true,
        // Names in paths and keys (`out/a_1`, `mesh.e0`) are no symbols.
        Some('_' | '/' | '\\' | '.' | '-') => false,
        Some('d') => !before(2).is_some_and(|c| c.is_alphanumeric() || c == '_'),
        Some(p) if p.is_ascii_digit() => {
            after_digits && {
                // The digits themselves start the word.
                let mut k = 1;
                while before(k).is_some_and(|c| c.is_ascii_digit()) {
                    k += 1;
                }
                !before(k).is_some_and(|c| c.is_alphanumeric() || c == '.' || c == '_')
            }
        }
        Some(p) => !p.is_alphanumeric(),
    }
}

/// The Unicode subscript of a digit or of one of the letters that have one.
fn subscript(c: char) -> Option<char> {
    Some(match c {
        '0' => '₀',
        '1' => '₁',
        '2' => '₂',
        '3' => '₃',
        '4' => '₄',
        '5' => '₅',
        '6' => '₆',
        '7' => '₇',
        '8' => '₈',
        '9' => '₉',
        'a' => 'ₐ',
        'e' => 'ₑ',
        'h' => 'ₕ',
        'i' => 'ᵢ',
        'j' => 'ⱼ',
        'k' => 'ₖ',
        'l' => 'ₗ',
        'm' => 'ₘ',
        'n' => 'ₙ',
        'o' => 'ₒ',
        'p' => 'ₚ',
        'r' => 'ᵣ',
        's' => 'ₛ',
        't' => 'ₜ',
        'u' => 'ᵤ',
        'v' => 'ᵥ',
        'x' => 'ₓ',
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(ticks: &[(f64, String)]) -> Vec<&str> {
        ticks.iter().map(|(_, t)| t.as_str()).collect()
    }

    /// Room for 7-pt tick labels along `length_pt`.
    fn room_7pt(length_pt: f32, side_by_side: bool) -> TickRoom {
        TickRoom {
            length_pt,
            font_pt: 7.0,
            side_by_side,
        }
    }

    /// The ticks and label of an axis fitted on its own (no prefix plan).
    fn fitted(
        range: [f64; 2],
        scale: AxisScale,
        label: &str,
        room: TickRoom,
    ) -> (Vec<(f64, String)>, String) {
        fitted_axis_ticks(range, scale, label, room, &PrefixPlan::default())
    }

    #[test]
    fn si_prefixes_follow_the_range_and_name_the_unit() {
        let (ticks, label) = labelled_axis_ticks([-9e-5, 9e-5], AxisScale::Linear, 6, "δ [m]");
        assert_eq!(label, "δ [µm]");
        assert!(ticks.iter().any(|(_, t)| t == "50"), "{ticks:?}");
        assert!(ticks.iter().any(|(_, t)| t == "−50"), "{ticks:?}");
        let (ticks, label) =
            labelled_axis_ticks([0.0, 62_000.0], AxisScale::Linear, 6, "frequency [Hz]");
        assert_eq!(label, "frequency [kHz]");
        assert!(ticks.iter().any(|(_, t)| t == "20"), "{ticks:?}");
        // Moderate values keep their unit; unknown units are left alone.
        let (_, label) = labelled_axis_ticks([200.0, 6000.0], AxisScale::Linear, 6, "ω [rad/s]");
        assert_eq!(label, "ω [rad/s]");
        let (_, label) = labelled_axis_ticks([0.0, 0.5], AxisScale::Linear, 6, "λ [1/s]");
        assert_eq!(label, "λ [1/s]");
    }

    #[test]
    fn a_plan_gives_one_prefix_to_a_quantity_across_panels() {
        let mut plan = PrefixPlan::default();
        plan.include("time t [s]", [0.0, 0.5]);
        plan.include("time t [s]", [0.0, 0.05]);
        plan.include("δ [m]", [-1e-4, 1e-4]);
        let room = room_7pt(180.0, true);
        // Alone, 0..0.05 s would be written in ms; with the plan, in s as the other panel.
        let (_, alone) = fitted([0.0, 0.05], AxisScale::Linear, "time t [s]", room);
        assert_eq!(alone, "time t [ms]");
        let (ticks, label) =
            fitted_axis_ticks([0.0, 0.05], AxisScale::Linear, "time t [s]", room, &plan);
        assert_eq!(label, "time t [s]");
        assert!(texts(&ticks).contains(&"0.02"), "{ticks:?}");
        assert_eq!(plan.magnitude("δ [m]"), Some(1e-4));
        assert_eq!(plan.magnitude("y [m]"), None);
    }

    #[test]
    fn fitted_axes_get_four_to_six_ticks_of_one_format() {
        let wide = room_7pt(180.0, true);
        let tall = room_7pt(90.0, false);
        for (lo, hi) in [
            (0.0, 1.0),
            (20e-6, 100e-6),
            (-6e-5, 6e-5),
            (0.05027, 0.05052),
            (200.0, 6000.0),
            (-35e-6, 0.0),
            (0.0, 0.207),
            (3.0, 3.7),
            (-1.0e-3, 2.5e-3),
        ] {
            for room in [wide, tall] {
                let (ticks, label) = fitted([lo, hi], AxisScale::Linear, "x [m]", room);
                assert!(
                    (MIN_TICKS..=MAX_TICKS).contains(&ticks.len()),
                    "{lo}..{hi} {room:?}: {ticks:?} {label}"
                );
                let decimals: Vec<usize> = ticks
                    .iter()
                    .map(|(_, t)| t.split('.').nth(1).map_or(0, str::len))
                    .collect();
                assert!(
                    decimals.windows(2).all(|w| w[0] == w[1]),
                    "{lo}..{hi}: {ticks:?}"
                );
                assert!(ticks
                    .iter()
                    .all(|(v, _)| *v >= lo - 1e-12 && *v <= hi + 1e-12));
                assert!(!ticks.iter().any(|(_, t)| t.contains('-')), "{ticks:?}");
            }
        }
    }

    #[test]
    fn crowded_axes_get_fewer_ticks_rather_than_overlapping_labels() {
        let narrow = room_7pt(40.0, true);
        let (ticks, _) = fitted([0.05027, 0.05052], AxisScale::Linear, "t [s]", narrow);
        assert!(!ticks.is_empty() && ticks.len() < MIN_TICKS, "{ticks:?}");
        let pts: Vec<f32> = ticks
            .iter()
            .map(|(v, _)| ((v - 0.05027) / 0.00025 * 40.0) as f32)
            .collect();
        for (w, l) in pts.windows(2).zip(ticks.windows(2)) {
            let need = 0.5 * (label_width_em(&l[0].1) + label_width_em(&l[1].1)) * 7.0;
            assert!(w[1] - w[0] >= need, "{ticks:?}");
        }
    }

    #[test]
    fn log_axes_are_written_in_powers_of_ten() {
        let tall = room_7pt(60.0, false);
        let (ticks, label) = fitted([-10.0, -3.0], AxisScale::Log10, "amplitude [m]", tall);
        assert_eq!(label, "amplitude [m]");
        assert!((MIN_TICKS..=MAX_TICKS).contains(&ticks.len()), "{ticks:?}");
        assert!(
            ticks
                .iter()
                .all(|(_, t)| t.starts_with("10") && t.contains('⁻')),
            "{ticks:?}"
        );
        let (ticks, _) = fitted([0.0, 3.0], AxisScale::Log10, "", tall);
        assert_eq!(texts(&ticks), ["1", "10", "100", "1000"]);
    }

    #[test]
    fn tick_labels_use_the_minus_sign() {
        let (ticks, _) = labelled_axis_ticks([-3.0, 7.0], AxisScale::Linear, 6, "");
        assert!(texts(&ticks).contains(&"−2"), "{ticks:?}");
        assert!(ticks.iter().all(|(_, t)| !t.contains('-')), "{ticks:?}");
        assert_eq!(with_minus("-0.00"), "0.00");
    }

    #[test]
    fn si_text_reads_as_an_engineer_writes() {
        assert_eq!(si_text(-6.786e-5, "m", 4), "−67.86 µm");
        assert_eq!(si_text(1.05e-5, "m", 3), "10.5 µm");
        assert_eq!(si_text(0.0, "m", 3), "0 m");
        assert_eq!(si_text(-11210.1, "N", 4), "−11.21 kN");
        assert_eq!(si_text(0.056549, "s", 4), "56.55 ms");
        assert_eq!(si_text(3850.0, "rad/s", 4), "3850 rad/s");
    }

    #[test]
    fn plain_notation_is_typeset() {
        for (plain, set) in [
            ("f_m", "fₘ"),
            ("2f_m", "2fₘ"),
            ("e_r [m]", "eᵣ [m]"),
            ("f_r2", "fᵣ₂"),
            ("y1 − y1,static [m]", "y₁ − y₁,static [m]"),
            ("dθ1/dt [rad/s]", "dθ₁/dt [rad/s]"),
            (
                "largest Lyapunov exponent λ1 per",
                "largest Lyapunov exponent λ₁ per",
            ),
            ("z1 = 50, z2 = 75", "z₁ = 50, z₂ = 75"),
            ("F_m = −11.21 kN", "Fₘ = −11.21 kN"),
            ("dt = 2.500e-7 s", "dt = 2.500e−7 s"),
            ("b = -5 µm (-2)", "b = −5 µm (−2)"),
            ("-0.5", "−0.5"),
            // Left alone: hyphens, words, numbers, names with underscores.
            ("period-1 … period-4", "period-1 … period-4"),
            ("4-DOF model (paper Fig. 2)", "4-DOF model (paper Fig. 2)"),
            ("Eq. 16", "Eq. 16"),
            ("2e5 and A4x", "2e5 and A4x"),
            ("default_params.toml", "default_params.toml"),
            ("r_b1, T_dm", "r_b1, T_dm"),
            ("mesh.b", "mesh.b"),
            ("mesh.e0 in out/a_1.csv", "mesh.e0 in out/a_1.csv"),
            ("θ₁ and fₘ", "θ₁ and fₘ"),
        ] {
            assert_eq!(typeset(plain), set, "{plain}");
        }
    }

    #[test]
    fn narrow_axes_thin_their_labels() {
        let ticks: Vec<(f32, String)> = [-0.001, 0.0, 0.001]
            .iter()
            .enumerate()
            .map(|(i, v)| (i as f32 * 25.0, super::format_tick(*v, 0.001)))
            .collect();
        // 25 pt apart, labels of up to 6 characters at 12 pt (~38 pt): only zero stays.
        let kept = super::thin_x_ticks(ticks.clone(), 12.0);
        assert_eq!(kept.iter().map(|t| t.1.as_str()).collect::<Vec<_>>(), ["0"]);
        // 100 pt apart: all stay.
        let wide: Vec<(f32, String)> = ticks.into_iter().map(|(x, l)| (x * 4.0, l)).collect();
        assert_eq!(super::thin_x_ticks(wide, 12.0).len(), 3);
    }
}
