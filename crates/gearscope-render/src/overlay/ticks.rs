//! Axis ticks as plain arithmetic (no egui, no GPU): "nice" positions, one label format per
//! axis, SI prefixes chosen from the range, and the thinning of labels that would overlap.

/// How an axis maps data to labels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisScale {
    Linear,
    /// The plotted data are log10 of the values; ticks are labelled with the values
    /// (decades where the range spans at least one).
    Log10,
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

fn tick_step(ticks: &[f64]) -> f64 {
    match ticks {
        [a, b, ..] => (b - a).abs(),
        [a] => a.abs().max(1.0),
        [] => 1.0,
    }
}

/// Formats a tick value for ticks spaced `step` apart: plain decimals for moderate
/// magnitudes, otherwise compact scientific notation such as `2.5e-5`.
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
    let text = format!("{v:.decimals$}").replace('-', "−");
    format!("{text} {prefix}{unit}")
}

/// Splits "name [unit]" into its name and unit.
fn split_unit(label: &str) -> Option<(&str, &str)> {
    let body = label.strip_suffix(']')?;
    let open = body.rfind(" [")?;
    Some((&body[..open], &body[open + 2..]))
}

/// Ticks of one axis with the label they go with: a linear axis whose label ends in an SI unit
/// ([`PREFIXED_UNITS`]) is written with the prefix that suits its range (the label says it),
/// and every tick of an axis has one format (plain decimals, or scientific throughout).
pub fn labelled_axis_ticks(
    range: [f64; 2],
    scale: AxisScale,
    target_count: usize,
    label: &str,
) -> (Vec<(f64, String)>, String) {
    let prefixed = match (scale, split_unit(label)) {
        (AxisScale::Linear, Some((name, unit))) if PREFIXED_UNITS.contains(&unit) => {
            let (factor, prefix) = si_prefix(range[0].abs().max(range[1].abs()));
            Some((factor, format!("{name} [{prefix}{unit}]")))
        }
        _ => None,
    };
    match prefixed {
        Some((factor, label)) => {
            let t = nice_ticks(range[0], range[1], target_count);
            let step = tick_step(&t) / factor;
            let values: Vec<f64> = t.iter().map(|v| v / factor).collect();
            let labels = format_ticks(&values, step);
            (t.into_iter().zip(labels).collect(), label)
        }
        None => (axis_ticks(range, scale, target_count), label.to_string()),
    }
}

/// Labels for ticks `step` apart, one format for all: plain decimals when every value is
/// between 1e-3 and 1e5 in size, else scientific with one mantissa precision.
pub fn format_ticks(values: &[f64], step: f64) -> Vec<String> {
    let step = step.abs();
    let max = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let plain = max == 0.0 || (1e-3..1e5).contains(&max);
    values
        .iter()
        .map(|&v| {
            if v == 0.0 || v.abs() < step * 1e-6 {
                "0".to_string()
            } else if plain {
                let decimals = (-(step.log10().floor())).clamp(0.0, 9.0) as usize;
                format!("{v:.decimals$}")
            } else {
                let e = max.log10().floor();
                let decimals = (e - step.log10().floor()).clamp(0.0, 6.0) as usize;
                format!("{:.decimals$}e{}", v / 10f64.powf(e), e as i32)
            }
        })
        .collect()
}

/// Ticks for one axis of `range` with `scale`: positions in data units and labels.
pub(crate) fn axis_ticks(
    range: [f64; 2],
    scale: AxisScale,
    target_count: usize,
) -> Vec<(f64, String)> {
    match scale {
        AxisScale::Linear => {
            let t = nice_ticks(range[0], range[1], target_count);
            let labels = format_ticks(&t, tick_step(&t));
            t.into_iter().zip(labels).collect()
        }
        AxisScale::Log10 => {
            let (lo, hi) = (range[0].min(range[1]), range[0].max(range[1]));
            let decades = (lo.ceil() as i64..=hi.floor() as i64).count();
            let t = if decades >= 2 {
                // Integer exponents, thinned to about target_count labels.
                let every = decades.div_ceil(target_count.max(1)).max(1) as i64;
                (lo.ceil() as i64..=hi.floor() as i64)
                    .filter(|k| k.rem_euclid(every) == 0)
                    .map(|k| k as f64)
                    .collect()
            } else {
                nice_ticks(lo, hi, target_count)
            };
            t.iter()
                .map(|&e| {
                    let v = 10f64.powf(e);
                    let label = if e.fract() == 0.0 {
                        if (-3.0..=4.0).contains(&e) {
                            format_tick(v, v)
                        } else {
                            format!("1e{}", e as i32)
                        }
                    } else {
                        let exp = v.log10().floor();
                        format!("{:.1}e{}", v / 10f64.powf(exp), exp as i32)
                    };
                    (e, label)
                })
                .collect()
        }
    }
}

/// Keeps every k-th x tick (counted from the one nearest zero) so that no two labels overlap
/// in a narrow plot: label widths are estimated from their length at `font_size_pt`.
pub(super) fn thin_x_ticks(ticks: Vec<(f32, String)>, font_size_pt: f32) -> Vec<(f32, String)> {
    if ticks.len() < 2 {
        return ticks;
    }
    let widest = ticks
        .iter()
        .map(|(_, l)| l.chars().count() as f32 * 0.58 * font_size_pt)
        .fold(0.0f32, f32::max);
    let spacing = ticks
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).abs())
        .fold(f32::INFINITY, f32::min);
    let every = ((widest + 0.6 * font_size_pt) / spacing.max(1e-3))
        .ceil()
        .max(1.0) as usize;
    if every <= 1 {
        return ticks;
    }
    let anchor = ticks
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let za = a.1 .1.trim_start_matches('-') == "0";
            let zb = b.1 .1.trim_start_matches('-') == "0";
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn si_prefixes_follow_the_range_and_name_the_unit() {
        let (ticks, label) = labelled_axis_ticks([-9e-5, 9e-5], AxisScale::Linear, 6, "δ [m]");
        assert_eq!(label, "δ [µm]");
        assert!(ticks.iter().any(|(_, t)| t == "40"), "{ticks:?}");
        let (ticks, label) =
            labelled_axis_ticks([0.0, 62_000.0], AxisScale::Linear, 6, "frequency [Hz]");
        assert_eq!(label, "frequency [kHz]");
        assert!(ticks.iter().any(|(_, t)| t == "20"), "{ticks:?}");
        // Moderate values keep their unit; unknown units are left alone.
        let (_, label) = labelled_axis_ticks([200.0, 6000.0], AxisScale::Linear, 6, "ω [rad/s]");
        assert_eq!(label, "ω [rad/s]");
        let (_, label) = labelled_axis_ticks([0.0, 1e-3], AxisScale::Linear, 6, "λ [1/s]");
        assert_eq!(label, "λ [1/s]");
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
    fn one_axis_has_one_tick_format() {
        // Plain decimals throughout, or scientific throughout: never both on one axis.
        for (lo, hi) in [
            (-1e-3, 1e-3),
            (-5e-4, 1.0e-3),
            (0.0, 2e5),
            (1e-7, 9e-7),
            (-3.0, 7.0),
        ] {
            let t = nice_ticks(lo, hi, 6);
            let labels = format_ticks(&t, tick_step(&t));
            let sci = labels.iter().filter(|l| l.contains('e')).count();
            let zero = labels.iter().filter(|l| *l == "0").count();
            assert!(
                sci == 0 || sci + zero == labels.len(),
                "{lo}..{hi}: {labels:?}"
            );
        }
    }
    #[test]
    fn narrow_axes_thin_their_labels() {
        let ticks: Vec<(f32, String)> = [-0.001, 0.0, 0.001]
            .iter()
            .enumerate()
            .map(|(i, v)| (i as f32 * 25.0, super::format_tick(*v, 0.001)))
            .collect();
        // 25 pt apart, labels of up to 6 characters at 12 pt (~42 pt): only zero stays.
        let kept = super::thin_x_ticks(ticks.clone(), 12.0);
        assert_eq!(kept.iter().map(|t| t.1.as_str()).collect::<Vec<_>>(), ["0"]);
        // 100 pt apart: all stay.
        let wide: Vec<(f32, String)> = ticks.into_iter().map(|(x, l)| (x * 4.0, l)).collect();
        assert_eq!(super::thin_x_ticks(wide, 12.0).len(), 3);
    }
}
