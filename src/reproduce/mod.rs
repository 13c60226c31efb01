//! `gearscope reproduce`: what the paper states about its Figs. 2–11 beside what gearscope
//! computes with the default parameters, as a Markdown report (`docs/REPRODUCTION.md`), so
//! the comparison is regenerated from the runs, never typed by hand.
//!
//! Each statement of the paper is encoded once in `claims.rs` as a [`Claim`]: a peak or a jump of an
//! order's amplitude in a sweep, the motion over a range, the impact class at a value, or the
//! validation's comparison. The numbers come from the same sweeps and cases as the figures
//! (`figures::FigureData`, with λ1 and λ2 measured so motion is classified), read with the
//! core's landmark functions.

use crate::figures::{paper_sweep, FigureData, FigureError, FigureSettings, Quality};
use gearscope_core::analysis::Impact;
use gearscope_core::landmarks::{class_counts, jumps, peak};
use gearscope_core::linear::natural_modes;
use gearscope_core::params::{Params, Quantity, BACKLASH, ERROR_AMPLITUDE, OMEGA};
use gearscope_core::sim::Signal;
use gearscope_core::sweep::SweepPoint;
use std::fmt::Write as _;

mod claims;
use claims::{claims, Claim, Order};

/// How a statement compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Agree,
    Partly,
    Differ,
    /// Not compared: a run the statement reads diverged (no number, no verdict).
    Diverged,
}

impl Verdict {
    fn word(self) -> &'static str {
        match self {
            Verdict::Agree => "agree",
            Verdict::Partly => "partly",
            Verdict::Differ => "**differ**",
            Verdict::Diverged => "not compared",
        }
    }
}

/// What replaces a finding whose run diverged: it says which run and when.
fn diverged_row(row: Row, note: String) -> Row {
    Row {
        gearscope: note,
        verdict: Verdict::Diverged,
        why: "no statistic or verdict comes from a diverged run".into(),
        ..row
    }
}

/// The run a claim reads, if it diverged: which, and when.
fn diverged_note(d: &mut FigureData<'_>, claim: &Claim) -> Result<Option<String>, FigureError> {
    Ok(match *claim {
        Claim::Impact { axis, value, .. } => {
            let r = d.case(axis, value)?;
            r.diverged
                .as_ref()
                .map(|e| format!("the case at {} {e}", value_text(axis, value)))
        }
        Claim::Peak { axis, .. }
        | Claim::Jump { axis, .. }
        | Claim::Dominant { axis, .. }
        | Claim::Motion { axis, .. } => {
            let pts = d.sweep(axis)?;
            let bad: Vec<&SweepPoint> = pts.iter().filter(|p| p.diverged.is_some()).collect();
            bad.first().map(|p| {
                format!(
                    "{} of {} sweep points diverged, the first at {}: {}",
                    bad.len(),
                    pts.len(),
                    value_text(axis, p.value),
                    p.diverged.as_deref().unwrap_or("")
                )
            })
        }
    })
}

/// One statement of the paper and gearscope's finding.
#[derive(Debug, Clone)]
pub struct Row {
    pub statement: String,
    pub paper: String,
    pub gearscope: String,
    pub verdict: Verdict,
    pub why: String,
}

/// A figure's statements.
#[derive(Debug, Clone)]
pub struct FigureReport {
    pub figure: u32,
    pub title: &'static str,
    pub rows: Vec<Row>,
}

/// A located landmark agrees within 5 % of the sweep's range, partly within 15 %.
const AGREE_SHARE: f64 = 0.05;
/// A jump is a change of at least this much between neighbouring points [dB].
const JUMP_DB: f64 = 6.0;

/// A parameter value as the report writes it: ω in rad/s, lengths in µm.
fn value_text(axis: &Quantity, v: f64) -> String {
    if axis.key == OMEGA.key {
        format!("{} = {v:.0} {}", axis.symbol, axis.unit)
    } else if axis.key == BACKLASH.key {
        format!("{} = {:.1} µm", axis.symbol, v * 1e6)
    } else {
        format!("{} = {:.2} µm", axis.symbol, v * 1e6)
    }
}

fn span(axis: &'static Quantity) -> f64 {
    let (lo, hi) = paper_sweep(axis).range;
    hi - lo
}

/// The amplitude of `order` in `signal`'s spectrum at each point (NaN where it diverged, so
/// that its neighbours are not taken for neighbours).
fn order_series(pts: &[SweepPoint], signal: Signal, order: Order) -> Vec<(f64, f64)> {
    pts.iter()
        .map(|p| {
            if p.diverged.is_some() {
                return (p.value, f64::NAN);
            }
            let f = match order {
                Order::Rotation => p.f_r,
                Order::Mesh => p.f_m,
            };
            let a = p
                .spectra
                .iter()
                .find(|(s, _)| *s == signal)
                .map_or(f64::NAN, |(_, sp)| sp.at(f));
            (p.value, a)
        })
        .collect()
}

fn located(axis: &'static Quantity, paper: f64, found: f64) -> (Verdict, String) {
    let d = found - paper;
    let share = d.abs() / span(axis);
    let verdict = if share <= AGREE_SHARE {
        Verdict::Agree
    } else if share <= 3.0 * AGREE_SHARE {
        Verdict::Partly
    } else {
        Verdict::Differ
    };
    let by = if axis.key == OMEGA.key {
        format!("{d:+.0} {}", axis.unit)
    } else {
        format!("{:+.1} µm", d * 1e6)
    };
    (
        verdict,
        format!("{by} ({:.0} % of the sweep's range)", 100.0 * share),
    )
}

/// The speeds at which the linear modes meet the mesh order (z1·ω = ω_n) and the rotation
/// order (ω = ω_n) within the ω sweep: where resonance peaks are expected.
fn resonance_note(p: &Params) -> String {
    let (lo, hi) = paper_sweep(&OMEGA).range;
    let modes = natural_modes(p);
    let list = |f: &dyn Fn(&gearscope_core::linear::Mode) -> f64| {
        let v: Vec<String> = modes
            .iter()
            .map(f)
            .filter(|w| (lo..=hi).contains(w))
            .map(|w| format!("{w:.0}"))
            .collect();
        if v.is_empty() {
            "none in range".into()
        } else {
            format!("{} rad/s", v.join(", "))
        }
    };
    format!(
        "the linear modes meet f_m at ω = {} and f_r at ω = {}; they move with k_m, the inertias, masses and support stiffnesses (re-derived: Table 1 is missing)",
        list(&|m| m.mesh_resonance_speed),
        list(&|m| m.omega)
    )
}

/// Every figure's statements with gearscope's findings, at `quality`.
pub fn compare(params: &Params, quality: Quality) -> Result<Vec<FigureReport>, FigureError> {
    let settings = FigureSettings {
        quality,
        lyapunov: true,
        ..FigureSettings::default()
    };
    let mut d = FigureData::new(params, settings);
    let omega = d.settings.omega;
    let mut reports = vec![validation(&mut d)?];
    let resonances = resonance_note(params);
    let step_note = |axis: &'static Quantity, n: usize| {
        format!(
            "sweep of {n} points, {} apart",
            value_text(axis, span(axis) / (n.max(2) - 1) as f64)
                .split(" = ")
                .nth(1)
                .unwrap_or("")
        )
    };
    for (figure, title, claims) in claims() {
        let mut rows = Vec::new();
        for claim in claims {
            let diverged = diverged_note(&mut d, &claim)?;
            let row = match claim {
                Claim::Peak {
                    axis,
                    signal,
                    order,
                    at,
                    within,
                    text,
                } => {
                    let pts = d.sweep(axis)?;
                    let series: Vec<(f64, f64)> = order_series(pts, signal, order)
                        .into_iter()
                        .filter(|(v, _)| *v >= within.0 && *v <= within.1)
                        .collect();
                    match peak(&series) {
                        Some((v, a)) => {
                            let (verdict, by) = located(axis, at, v);
                            Row {
                                statement: text.into(),
                                paper: value_text(axis, at),
                                gearscope: format!(
                                    "{} peaks at {}{} ({}: {a:.3e}); off by {by}",
                                    order.name(),
                                    value_text(axis, v),
                                    if within == paper_sweep(axis).range {
                                        String::new()
                                    } else {
                                        format!(
                                            " (the largest from {} to {})",
                                            value_text(axis, within.0),
                                            value_text(axis, within.1)
                                        )
                                    },
                                    signal.name()
                                ),
                                verdict,
                                why: if axis.key == OMEGA.key {
                                    resonances.clone()
                                } else {
                                    format!("{}; the paper does not state the speed of its b and e_r sweeps (here ω = {} rad/s)", step_note(axis, pts.len()), omega)
                                },
                            }
                        }
                        None => Row {
                            statement: text.into(),
                            paper: value_text(axis, at),
                            gearscope: "no finite amplitude in the range".into(),
                            verdict: Verdict::Differ,
                            why: String::new(),
                        },
                    }
                }
                Claim::Jump {
                    axis,
                    signal,
                    order,
                    at,
                    down,
                    text,
                } => {
                    let pts = d.sweep(axis)?;
                    let series = order_series(pts, signal, order);
                    let sign = if down { -1.0 } else { 1.0 };
                    let nearest = jumps(&series)
                        .into_iter()
                        .filter(|j| sign * j.change_db >= JUMP_DB)
                        .min_by(|a, b| (a.at() - at).abs().total_cmp(&(b.at() - at).abs()));
                    let word = if down { "drop" } else { "rise" };
                    match nearest {
                        Some(j) => {
                            let (verdict, by) = located(axis, at, j.at());
                            Row {
                                statement: text.into(),
                                paper: value_text(axis, at),
                                gearscope: format!(
                                    "nearest {word} of ≥ {JUMP_DB:.0} dB: {:+.1} dB between {} and {}; off by {by}",
                                    j.change_db,
                                    value_text(axis, j.from),
                                    value_text(axis, j.to)
                                ),
                                verdict,
                                why: step_note(axis, pts.len()),
                            }
                        }
                        None => Row {
                            statement: text.into(),
                            paper: value_text(axis, at),
                            gearscope: format!(
                                "no {word} of {} of ≥ {JUMP_DB:.0} dB between neighbouring points",
                                order.name()
                            ),
                            verdict: Verdict::Differ,
                            why: step_note(axis, pts.len()),
                        },
                    }
                }
                Claim::Dominant {
                    axis,
                    signal,
                    lo,
                    hi,
                    text,
                } => {
                    let pts = d.sweep(axis)?;
                    let inside = |series: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
                        series
                            .into_iter()
                            .filter(|(v, _)| *v >= lo - 1e-12 && *v <= hi + 1e-12)
                            .collect()
                    };
                    let fr = inside(order_series(pts, signal, Order::Rotation));
                    let fm = inside(order_series(pts, signal, Order::Mesh));
                    let larger = fr.iter().zip(&fm).filter(|(r, m)| r.1 > m.1).count();
                    let n = fr.len();
                    let ratio: Vec<f64> = fr
                        .iter()
                        .zip(&fm)
                        .map(|(r, m)| 20.0 * (r.1 / m.1).log10())
                        .filter(|v| v.is_finite())
                        .collect();
                    let (lo_db, hi_db) = ratio
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                            (a.min(v), b.max(v))
                        });
                    Row {
                        statement: text.into(),
                        paper: "f_r > f_m".into(),
                        gearscope: if ratio.is_empty() {
                            format!("f_r > f_m at {larger} of {n} points; no finite ratio")
                        } else {
                            format!(
                                "f_r > f_m at {larger} of {n} points; f_r re f_m from {lo_db:+.0} to {hi_db:+.0} dB"
                            )
                        },
                        verdict: if n > 0 && larger == n {
                            Verdict::Agree
                        } else if larger > 0 {
                            Verdict::Partly
                        } else {
                            Verdict::Differ
                        },
                        why: format!(
                            "the f_r line comes from the eccentricities ρ1, ρ2 (re-derived values); here ω = {} rad/s",
                            omega
                        ),
                    }
                }
                Claim::Motion {
                    axis,
                    lo,
                    hi,
                    classes,
                    text,
                } => {
                    let pts = d.sweep(axis)?;
                    let series: Vec<(f64, String)> = pts
                        .iter()
                        .map(|p| {
                            let name = if p.diverged.is_some() {
                                "diverged".to_string()
                            } else {
                                p.motion_class.name()
                            };
                            (p.value, name)
                        })
                        .collect();
                    let counts = class_counts(&series, lo - 1e-12, hi + 1e-12);
                    let total: usize = counts.iter().map(|c| c.1).sum();
                    let matching: usize = counts
                        .iter()
                        .filter(|(c, _)| classes.iter().any(|k| c.starts_with(k)))
                        .map(|c| c.1)
                        .sum();
                    let verdict = if total > 0 && 2 * matching >= total {
                        Verdict::Agree
                    } else if matching > 0 {
                        Verdict::Partly
                    } else {
                        Verdict::Differ
                    };
                    let found = if counts.is_empty() {
                        "no sweep point in the range".to_string()
                    } else {
                        counts
                            .iter()
                            .map(|(c, n)| format!("{c} {n}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    };
                    Row {
                        statement: text.into(),
                        paper: classes
                            .iter()
                            .map(|c| if *c == "period" { "periodic (period-n)" } else { c })
                            .collect::<Vec<_>>()
                            .join(" / "),
                        gearscope: format!("{found} (of {total} points)"),
                        verdict,
                        why: "the paper's classes are read off its diagrams by eye, per direction; gearscope classifies the whole state by λ1, λ2 and the Poincaré section".into(),
                    }
                }
                Claim::Impact { axis, value, paper } => {
                    let r = d.case(axis, value)?;
                    let steady = r.steady();
                    let verdict = if steady.impact == paper {
                        Verdict::Agree
                    } else {
                        Verdict::Differ
                    };
                    Row {
                        statement: format!("{} at {}", paper.describe(), value_text(axis, value)),
                        paper: paper.short_name().into(),
                        gearscope: format!(
                            "{} (δ from {:.1} to {:.1} µm, b = {:.1} µm; the paper's literal rule: {})",
                            steady.impact.short_name(),
                            steady.stats.delta_min * 1e6,
                            steady.stats.delta_max * 1e6,
                            r.b * 1e6,
                            steady.impact_paper.short_name()
                        ),
                        verdict,
                        why: if axis.key == OMEGA.key {
                            "classes by the contact the teeth make: teeth apart, back flank hit (README \"Tooth impact\"); the paper's literal rule on δ beside".into()
                        } else {
                            format!("classes by the contact the teeth make (README \"Tooth impact\"); the class moves with the sweep's speed, which the paper does not state (here ω = {} rad/s)", omega)
                        },
                    }
                }
            };
            rows.push(match diverged {
                Some(note) => diverged_row(row, note),
                None => row,
            });
        }
        reports.push(FigureReport {
            figure,
            title,
            rows,
        });
    }
    Ok(reports)
}

/// Fig. 2: the 2-DOF torsional reference (Eq. 16) against the 4-DOF model, from the
/// validation figure's own runs.
fn validation(d: &mut FigureData<'_>) -> Result<FigureReport, FigureError> {
    let omega = d.settings.omega;
    let runs = crate::figures::validation_runs(d)?;
    let out: Vec<(f64, f64, f64, f64)> = runs
        .iter()
        .map(|r| {
            let st = r.steady();
            let sp = r.spectrum(Signal::Delta);
            let fm = r.f_m();
            let rel_db = |k: f64| 20.0 * (sp.at(k * fm) / sp.at(fm)).log10();
            (
                st.stats.delta_max - st.stats.delta_min,
                st.stats.delta_rms,
                rel_db(2.0),
                rel_db(3.0),
            )
        })
        .collect();
    let (two, four) = (out[0], out[1]);
    let grows = four.0 > two.0;
    let diverged = runs
        .iter()
        .zip(["2-DOF reference", "4-DOF model"])
        .find_map(|(r, name)| {
            r.diverged
                .as_ref()
                .map(|e| format!("the {name} at ω = {omega} rad/s {e}"))
        });
    let mut report = FigureReport {
        figure: 2,
        title: "Model validation: Eq. 16 reference against the 4-DOF model",
        rows: vec![
            Row {
                statement: "the vibration displacement increases and the fluctuation intensifies in the 4-DOF model".into(),
                paper: "4-DOF range of δ larger".into(),
                gearscope: format!(
                    "range of δ: 2-DOF {:.1} µm, 4-DOF {:.1} µm (×{:.2}); RMS {:.1} and {:.1} µm",
                    two.0 * 1e6,
                    four.0 * 1e6,
                    four.0 / two.0,
                    two.1 * 1e6,
                    four.1 * 1e6
                ),
                verdict: if grows { Verdict::Agree } else { Verdict::Differ },
                why: format!("both at ω = {omega} rad/s (the paper does not state its speed)"),
            },
            Row {
                statement: "the multiples 2f_m, 3f_m exist in the 4-DOF model".into(),
                paper: "2f_m, 3f_m visible".into(),
                gearscope: format!(
                    "4-DOF: 2f_m {:+.0} dB, 3f_m {:+.0} dB re f_m (2-DOF: {:+.0}, {:+.0} dB)",
                    four.2, four.3, two.2, two.3
                ),
                verdict: if four.2 > -40.0 && four.3 > -40.0 {
                    Verdict::Agree
                } else {
                    Verdict::Differ
                },
                why: "visible: within 40 dB of f_m (the figure shows 6 decades)".into(),
            },
        ],
    };
    if let Some(note) = diverged {
        report.rows = report
            .rows
            .into_iter()
            .map(|row| diverged_row(row, note.clone()))
            .collect();
    }
    Ok(report)
}

/// The report as Markdown: the reasons that apply throughout, then a table per figure.
pub fn markdown(
    reports: &[FigureReport],
    quality: Quality,
    command: &str,
    default_params: bool,
) -> String {
    let omega = FigureSettings::default().omega;
    let mut s = String::new();
    let count = |v: Verdict| {
        reports
            .iter()
            .flat_map(|r| &r.rows)
            .filter(|r| r.verdict == v)
            .count()
    };
    let _ = writeln!(s, "# The paper's Figs. 2–11, reproduced\n");
    let _ = writeln!(
        s,
        "Generated by `{command}` ({} quality; do not edit by hand). For each statement the paper \
         makes about a figure: what it states, what gearscope computes with {}, whether they \
         agree, and the reasons known.\n",
        match quality {
            Quality::Paper => "paper",
            Quality::Draft => "draft",
        },
        if default_params {
            "the default parameters (`assets/default-params.toml`)"
        } else {
            "the parameters given (not the default set)"
        }
    );
    let _ = writeln!(
        s,
        "**{} statements: {} agree, {} agree partly, {} differ{}.**\n",
        reports.iter().map(|r| r.rows.len()).sum::<usize>(),
        count(Verdict::Agree),
        count(Verdict::Partly),
        count(Verdict::Differ),
        match count(Verdict::Diverged) {
            0 => String::new(),
            n => format!(", {n} not compared (a run they read diverged)"),
        }
    );
    let _ = writeln!(
        s,
        "Reasons that apply throughout:\n\n\
         - **Table 1 is missing.** The parameters are re-derived (`docs/MODEL.md`, `assets/default-params.toml`); \
         every resonance speed, and so every peak and jump location, moves with the mesh \
         stiffness, the inertias and masses and the support stiffnesses.\n\
         - **The paper's matrices have errors**: gearscope integrates the \
         re-derived equations of `docs/MODEL.md`.\n\
         - **Unstated speed.** The b and e_r sweeps and Fig. 2 run at ω = {omega} rad/s here.\n\
         - **Classes by eye.** The paper names motions from its diagrams, per direction; \
         gearscope classifies the whole 4-DOF state (λ1, λ2, Poincaré section; README \
         \"Lyapunov exponents\"). A located landmark agrees within {:.0} % of the sweep's range \
         and partly within {:.0} %; a jump is a change of at least {JUMP_DB:.0} dB between \
         neighbouring points.\n",
        100.0 * AGREE_SHARE,
        300.0 * AGREE_SHARE
    );
    for r in reports {
        let _ = writeln!(s, "## Fig. {}: {}\n", r.figure, r.title);
        let _ = writeln!(
            s,
            "| the paper states | paper | gearscope | agree? | reasons known |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|");
        for row in &r.rows {
            let cell = |t: &str| t.replace('|', "\\|");
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                cell(&row.statement),
                cell(&row.paper),
                cell(&row.gearscope),
                row.verdict.word(),
                cell(&row.why)
            );
        }
        s.push('\n');
    }
    s
}
