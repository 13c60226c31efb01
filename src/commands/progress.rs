//! Progress on stderr for every command that can take more than a few seconds (sweep points,
//! map cells, figures). Drawn only when stderr is a terminal (indicatif hides its bar
//! otherwise), so logs and pipes stay quiet.
//!
//! The time left is the plain linear estimate elapsed · (left / done), shown only once a unit
//! has finished: the first units of a parallel run finish together after the thread pool and
//! lanes fill, so a rate taken before then (indicatif's `{eta}`) says minutes for a job of
//! seconds.

use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use std::fmt::Write;

/// A bar over `total` units called `unit` ("points", "cells", "figures").
pub(crate) fn bar(total: u64, unit: &str) -> ProgressBar {
    let template =
        format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{left}}) {{msg}}");
    let bar = ProgressBar::new(total);
    let style = ProgressStyle::with_template(&template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .with_key("left", |s: &ProgressState, w: &mut dyn Write| {
            let _ = w.write_str(&time_left(s.pos(), s.len(), s.elapsed().as_secs_f64()));
        });
    bar.set_style(style);
    bar
}

/// "estimating" until a unit is done, then "about 1 min 5 s left" from the mean time a unit.
fn time_left(done: u64, total: Option<u64>, elapsed_s: f64) -> String {
    let Some(total) = total.filter(|_| done > 0) else {
        return "estimating the time left".into();
    };
    let left_s = elapsed_s * (total.saturating_sub(done) as f64) / done as f64;
    let s = left_s.round() as u64;
    match s {
        0 => "almost done".into(),
        1..=59 => format!("about {s} s left"),
        60..=3599 => format!("about {} min {} s left", s / 60, s % 60),
        _ => format!("about {} h {} min left", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::time_left;

    #[test]
    fn the_estimate_waits_for_a_finished_unit_then_is_linear() {
        assert_eq!(time_left(0, Some(200), 5.0), "estimating the time left");
        // 16 of 200 points in 2 s: 184 more at 0.125 s each.
        assert_eq!(time_left(16, Some(200), 2.0), "about 23 s left");
        assert_eq!(time_left(1, Some(100), 10.0), "about 16 min 30 s left");
        assert_eq!(time_left(200, Some(200), 25.0), "almost done");
    }
}
