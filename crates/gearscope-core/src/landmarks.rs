//! Landmarks of a parameter sweep, read as the paper reads its figures: where an order's
//! amplitude peaks, where it jumps between neighbouring parameter values, and which classes
//! (motion, impact) hold over a range. Series are (parameter value, quantity) in sweep order.

/// A change of amplitude between two neighbouring parameter values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    pub from: f64,
    pub to: f64,
    /// 20 log10(a_to / a_from) [dB]: negative for a drop.
    pub change_db: f64,
}

impl Jump {
    /// The parameter value midway between the two points.
    pub fn at(&self) -> f64 {
        0.5 * (self.from + self.to)
    }
}

fn finite_positive(series: &[(f64, f64)]) -> impl Iterator<Item = (f64, f64)> + '_ {
    series
        .iter()
        .copied()
        .filter(|(v, a)| v.is_finite() && a.is_finite() && *a > 0.0)
}

/// The point of largest amplitude (non-finite and non-positive values skipped).
pub fn peak(series: &[(f64, f64)]) -> Option<(f64, f64)> {
    finite_positive(series).fold(None, |best, p| match best {
        Some((_, a)) if a >= p.1 => best,
        _ => Some(p),
    })
}

/// Every change between neighbouring points (in sweep order), in dB. A pair with a point
/// that has no finite positive amplitude (a diverged run, a line absent) is no jump: the
/// points around it are not neighbours.
pub fn jumps(series: &[(f64, f64)]) -> Vec<Jump> {
    let ok = |(v, a): (f64, f64)| v.is_finite() && a.is_finite() && a > 0.0;
    series
        .windows(2)
        .filter(|w| ok(w[0]) && ok(w[1]))
        .map(|w| Jump {
            from: w[0].0,
            to: w[1].0,
            change_db: 20.0 * (w[1].1 / w[0].1).log10(),
        })
        .collect()
}

/// The largest drop (`down`) or rise between neighbours.
pub fn largest_jump(series: &[(f64, f64)], down: bool) -> Option<Jump> {
    let sign = if down { -1.0 } else { 1.0 };
    jumps(series)
        .into_iter()
        .filter(|j| sign * j.change_db > 0.0)
        .max_by(|a, b| (sign * a.change_db).total_cmp(&(sign * b.change_db)))
}

/// How many points of each class lie in `lo..=hi`, most frequent first (ties in order of
/// first appearance).
pub fn class_counts<T: PartialEq + Clone>(
    series: &[(f64, T)],
    lo: f64,
    hi: f64,
) -> Vec<(T, usize)> {
    let mut counts: Vec<(T, usize)> = Vec::new();
    for (v, c) in series {
        if !(*v >= lo && *v <= hi) {
            continue;
        }
        match counts.iter_mut().find(|(k, _)| k == c) {
            Some(e) => e.1 += 1,
            None => counts.push((c.clone(), 1)),
        }
    }
    // Stable: equal counts keep their order of appearance.
    counts.sort_by_key(|c| std::cmp::Reverse(c.1));
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    fn resonance(v: f64) -> f64 {
        // A Lorentzian of half-width 50 about 850, then a drop by a factor 10 past 900.
        let a = 1.0 / (1.0 + ((v - 850.0) / 50.0).powi(2));
        if v > 900.0 {
            0.1 * a
        } else {
            a
        }
    }

    #[test]
    fn a_resonance_peaks_at_its_centre_and_drops_where_it_was_cut() {
        let series: Vec<(f64, f64)> = (0..=40)
            .map(|i| 500.0 + 25.0 * i as f64)
            .map(|v| (v, resonance(v)))
            .collect();
        assert_eq!(peak(&series).map(|p| p.0), Some(850.0));
        let drop = largest_jump(&series, true).expect("a drop");
        assert_eq!((drop.from, drop.to), (900.0, 925.0));
        // The cut (−20 dB) and the flank between 900 and 925 together.
        let flank = 20.0 * (resonance(925.0) / 0.1 / resonance(900.0)).log10();
        assert!((drop.change_db - (-20.0 + flank)).abs() < 1e-9, "{drop:?}");
        let rise = largest_jump(&series, false).expect("a rise");
        assert!(rise.to <= 850.0 && rise.change_db > 0.0, "{rise:?}");
    }

    #[test]
    fn gaps_and_nan_are_skipped() {
        let series = [(1.0, 1.0), (2.0, f64::NAN), (3.0, 0.5), (4.0, 5.0)];
        assert_eq!(peak(&series), Some((4.0, 5.0)));
        // 1 → 3 spans a gap: not neighbours. 3 → 4 is a rise by ten.
        let j = jumps(&series);
        assert_eq!(j.len(), 1, "{j:?}");
        assert_eq!((j[0].from, j[0].to), (3.0, 4.0));
        assert!((j[0].change_db - 20.0).abs() < 1e-12);
        assert_eq!(peak(&[(1.0, f64::NAN)]), None);
    }

    #[test]
    fn classes_are_counted_within_the_range_only() {
        let series = [(1.0, "a"), (2.0, "b"), (3.0, "b"), (4.0, "a"), (5.0, "c")];
        assert_eq!(class_counts(&series, 1.5, 4.0), vec![("b", 2), ("a", 1)]);
        assert_eq!(class_counts(&series, 6.0, 7.0), Vec::<(&str, usize)>::new());
    }
}
