//! Colours that survive print and colour blindness (issue #22, item 3): the categorical
//! palettes measured, and every printed figure's keys, marks, map axes and map cells.
//!
//! How colours are measured:
//! - colour difference: CIEDE2000 (ΔE00; Sharma, Wu and Dalal, "The CIEDE2000
//!   color-difference formula", Color Res. Appl. 30, 2005) between the CIELAB (D65) values
//!   of the sRGB colours; about 2 is just noticeable, 10 clearly different, 20 a different
//!   colour at a glance;
//! - deuteranopia (the commonest colour blindness, and the one that merges reds and greens):
//!   the simulation of Machado, Oliveira and Fernandes, "A physiologically-based model for
//!   simulation of color vision deficiency" (IEEE TVCG 15(6), 2009), at severity 1.0, applied
//!   to linear RGB; a pair must differ by the same ΔE00 in normal vision and in the simulation;
//! - greyscale: the grey a colour prints as is its WCAG 2.1 relative luminance, spaced as
//!   CIE lightness L* (0 black … 100 white), so steps read evenly;
//! - contrast: the WCAG 2.1 ratio against the white page, at least 3:1 for a mark (WCAG
//!   1.4.11, non-text contrast) and 4.5:1 for words (1.4.3).
//!
//! The palette before issue #22 fails these checks: the impact classes blue, orange, red
//! (orange 2.8:1 on white, blue and red 2.5 L* apart in grey, orange and red ΔE00 16 under
//! deuteranopia); period-1 … period-4 of the maps four light blues (ΔE00 4 to 17); the λ1
//! strip reusing blue and red for motion types under the impact-coloured diagrams; every
//! Poincaré point a disc; the maps' keys coloured words at about 1.8:1 and their axes named
//! by file keys (`mesh.b [µm]`); the map cells drawn as 1.6-px lines from fractional edges,
//! so that pixel rows of one cell differ (bands).
use super::*;
use gearscope::figures::map::{motion_class_color, strip_motion_color};
use gearscope::figures::{impact_color, impact_shape, palette};
use gearscope_core::analysis::{Impact, MotionClass};
use gearscope_core::params::{Quantity, BACKLASH, ERROR_AMPLITUDE, FIELDS, OMEGA};
use gearscope_render::scene::{render_scene_with, PanelKind, Plot2d, Scene, SceneRenderer};
use gearscope_render::{GpuContext, PassFormat, Rgba};
use std::collections::BTreeSet;

/// The impact classes (three colours, marks on white in the diagrams): ΔE00 between any two.
const IMPACT_MIN_DE: f64 = 20.0;
/// … and their step in greyscale [L*].
const IMPACT_MIN_GREY_STEP: f64 = 15.0;
/// The motion classes of a regime map (eight colours: period-1 … period-4, period ≥ 5,
/// quasi-periodic, chaotic, undetermined): ΔE00 between any two.
const MOTION_MIN_DE: f64 = 15.0;
/// The λ1 strip's four motion marks: ΔE00 between any two …
const STRIP_MIN_DE: f64 = 20.0;
/// … and their step in greyscale [L*].
const STRIP_MIN_GREY_STEP: f64 = 8.0;
/// The two contact events of the impact figures: ΔE00 between them …
const EVENT_MIN_DE: f64 = 20.0;
/// … and from every impact class (whose colour the trace under them may have).
const EVENT_FROM_CLASS_MIN_DE: f64 = 15.0;
/// Two things one figure names (its keys' entries of one kind; the impact against the
/// motion classes, which share the map and the bifurcation figures): ΔE00 at least.
const ONE_FIGURE_MIN_DE: f64 = 10.0;
/// A mark against the white page (WCAG 1.4.11).
const MARK_MIN_CONTRAST: f64 = 3.0;
/// Words against the white page (WCAG 1.4.3, level AA).
const TEXT_MIN_CONTRAST: f64 = 4.5;

const WHITE: Rgba = [1.0, 1.0, 1.0, 1.0];
const MAPS: [FigureKind; 2] = [FigureKind::MapOmegaB, FigureKind::MapOmegaEr];

// --- colour measures -------------------------------------------------------------------------

/// An sRGB channel (0..1) in linear light (IEC 61966-2-1).
fn to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A linear-light channel back in sRGB, clipped to 0..1.
fn to_srgb(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

fn linear_rgb(c: Rgba) -> [f64; 3] {
    [0, 1, 2].map(|i| to_linear(f64::from(c[i])))
}

/// WCAG 2.1 relative luminance (0 black, 1 white).
fn relative_luminance(c: Rgba) -> f64 {
    let [r, g, b] = linear_rgb(c);
    0.2126 * r + 0.7152 * g + 0.0722 * b
}

/// WCAG 2.1 contrast ratio, 1 to 21.
fn contrast(a: Rgba, b: Rgba) -> f64 {
    let (la, lb) = (relative_luminance(a), relative_luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// The CIELAB companding function.
fn lab_f(t: f64) -> f64 {
    const D: f64 = 6.0 / 29.0;
    if t > D * D * D {
        t.cbrt()
    } else {
        t / (3.0 * D * D) + 4.0 / 29.0
    }
}

/// The grey a colour prints as, as CIE lightness L* of its relative luminance.
fn grey_lightness(c: Rgba) -> f64 {
    116.0 * lab_f(relative_luminance(c)) - 16.0
}

/// CIELAB (D65 white) of an sRGB colour.
fn lab(c: Rgba) -> [f64; 3] {
    let [r, g, b] = linear_rgb(c);
    let x = 0.412_456_4 * r + 0.357_576_1 * g + 0.180_437_5 * b;
    let y = 0.212_672_9 * r + 0.715_152_2 * g + 0.072_175_0 * b;
    let z = 0.019_333_9 * r + 0.119_192_0 * g + 0.950_304_1 * b;
    let (fx, fy, fz) = (lab_f(x / 0.950_47), lab_f(y), lab_f(z / 1.088_83));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The colour as a deuteranope sees it (Machado et al. 2009, severity 1.0, on linear RGB).
fn deuteranope(c: Rgba) -> Rgba {
    const M: [[f64; 3]; 3] = [
        [0.367_322, 0.860_646, -0.227_968],
        [0.280_085, 0.672_501, 0.047_413],
        [-0.011_820, 0.042_940, 0.968_881],
    ];
    let l = linear_rgb(c);
    let s = M.map(|row| to_srgb(row[0] * l[0] + row[1] * l[1] + row[2] * l[2]) as f32);
    [s[0], s[1], s[2], c[3]]
}

/// CIEDE2000 colour difference of two CIELAB colours (kL = kC = kH = 1).
fn ciede2000(p: [f64; 3], q: [f64; 3]) -> f64 {
    let ([l1, a1, b1], [l2, a2, b2]) = (p, q);
    let pow7 = |x: f64| x.powi(7);
    let c_mean = 0.5 * (a1.hypot(b1) + a2.hypot(b2));
    let g = 0.5 * (1.0 - (pow7(c_mean) / (pow7(c_mean) + pow7(25.0))).sqrt());
    let (a1p, a2p) = ((1.0 + g) * a1, (1.0 + g) * a2);
    let (c1p, c2p) = (a1p.hypot(b1), a2p.hypot(b2));
    let hue = |b: f64, a: f64| {
        if a == 0.0 && b == 0.0 {
            0.0
        } else {
            b.atan2(a).to_degrees().rem_euclid(360.0)
        }
    };
    let (h1p, h2p) = (hue(b1, a1p), hue(b2, a2p));
    let chromatic = c1p * c2p != 0.0;
    let dh = if !chromatic {
        0.0
    } else if h2p - h1p > 180.0 {
        h2p - h1p - 360.0
    } else if h2p - h1p < -180.0 {
        h2p - h1p + 360.0
    } else {
        h2p - h1p
    };
    let dl = l2 - l1;
    let dc = c2p - c1p;
    let dh_big = 2.0 * (c1p * c2p).sqrt() * (0.5 * dh).to_radians().sin();
    let l_mean = 0.5 * (l1 + l2);
    let cp_mean = 0.5 * (c1p + c2p);
    let h_mean = if !chromatic {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        0.5 * (h1p + h2p)
    } else if h1p + h2p < 360.0 {
        0.5 * (h1p + h2p + 360.0)
    } else {
        0.5 * (h1p + h2p - 360.0)
    };
    let cos = |deg: f64| deg.to_radians().cos();
    let t =
        1.0 - 0.17 * cos(h_mean - 30.0) + 0.24 * cos(2.0 * h_mean) + 0.32 * cos(3.0 * h_mean + 6.0)
            - 0.20 * cos(4.0 * h_mean - 63.0);
    let d_theta = 30.0 * (-((h_mean - 275.0) / 25.0).powi(2)).exp();
    let r_c = 2.0 * (pow7(cp_mean) / (pow7(cp_mean) + pow7(25.0))).sqrt();
    let s_l = 1.0 + 0.015 * (l_mean - 50.0).powi(2) / (20.0 + (l_mean - 50.0).powi(2)).sqrt();
    let s_c = 1.0 + 0.045 * cp_mean;
    let s_h = 1.0 + 0.015 * cp_mean * t;
    let r_t = -(2.0 * d_theta).to_radians().sin() * r_c;
    let (x, y, z) = (dl / s_l, dc / s_c, dh_big / s_h);
    (x * x + y * y + z * z + r_t * y * z).sqrt()
}

/// ΔE00 of two colours in normal vision and under deuteranopia.
fn difference(a: Rgba, b: Rgba) -> (f64, f64) {
    (
        ciede2000(lab(a), lab(b)),
        ciede2000(lab(deuteranope(a)), lab(deuteranope(b))),
    )
}

/// A colour as the 8-bit values it is drawn with.
fn rgba8(c: Rgba) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
}

#[test]
fn colour_measures_match_published_values() {
    // Pairs of the CIEDE2000 test data (Sharma, Wu and Dalal 2005, Table 1).
    let pairs: [([f64; 3], [f64; 3], f64); 6] = [
        ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
        ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
        ([50.0, 2.49, -0.001], [50.0, -2.49, 0.0011], 7.2195),
        ([50.0, 2.5, 0.0], [73.0, 25.0, -18.0], 27.1492),
        (
            [60.2574, -34.0099, 36.2677],
            [60.4626, -34.1751, 39.4387],
            1.2644,
        ),
        (
            [2.0776, 0.0795, -1.1350],
            [0.9033, -0.0636, -0.5514],
            0.9082,
        ),
    ];
    for (p, q, want) in pairs {
        let got = ciede2000(p, q);
        assert!(
            (got - want).abs() < 1e-4,
            "ΔE00 {p:?} {q:?}: {got}, not {want}"
        );
        assert!((ciede2000(q, p) - want).abs() < 1e-4, "ΔE00 is symmetric");
    }
    // sRGB red in CIELAB (D65): L* 53.24, a* 80.09, b* 67.20; white: 100, 0, 0.
    let red = lab([1.0, 0.0, 0.0, 1.0]);
    for (got, want) in red.iter().zip([53.24, 80.09, 67.20]) {
        assert!((got - want).abs() < 0.01, "red in CIELAB: {red:?}");
    }
    let white = lab(WHITE);
    assert!((white[0] - 100.0).abs() < 1e-3 && white[1].abs() < 1e-3 && white[2].abs() < 1e-3);
    // WCAG: black on white is 21:1; mid grey #777777 is 4.48:1.
    assert!((contrast([0.0, 0.0, 0.0, 1.0], WHITE) - 21.0).abs() < 1e-9);
    let grey = palette::hex(0x777777);
    assert!(
        (contrast(grey, WHITE) - 4.48).abs() < 0.01,
        "{}",
        contrast(grey, WHITE)
    );
    // The simulation keeps greys grey (each row of the matrix sums to 1) and merges what
    // deuteranopes confuse: a red and an olive green of about its lightness come out alike.
    let d = deuteranope(grey);
    assert!(
        d.iter().take(3).all(|v| (v - grey[0]).abs() < 1e-3),
        "{d:?}"
    );
    let (normal, deutan) = difference(palette::hex(0xCC3311), palette::hex(0x6B8E00));
    assert!(
        normal > 25.0 && deutan < 10.0,
        "red and olive green: {normal}, {deutan}"
    );
}

// --- the palettes ----------------------------------------------------------------------------

const IMPACTS: [Impact; 3] = [Impact::None, Impact::Single, Impact::Double];

fn impact_classes() -> Vec<(String, Rgba)> {
    IMPACTS
        .iter()
        .map(|i| (i.short_name().to_string(), impact_color(*i)))
        .collect()
}

/// The classes of a regime map's motion key (period 5 stands for all the longer ones).
fn motion_classes() -> Vec<(String, Rgba)> {
    let mut classes: Vec<MotionClass> = (1..=5).map(MotionClass::Periodic).collect();
    classes.extend([
        MotionClass::QuasiPeriodic,
        MotionClass::Chaotic,
        MotionClass::Undetermined,
    ]);
    classes
        .into_iter()
        .map(|m| (m.name(), motion_class_color(m)))
        .collect()
}

/// The λ1 strip's classes (periodic of any period as one).
fn strip_classes() -> Vec<(String, Rgba)> {
    [
        MotionClass::Periodic(1),
        MotionClass::QuasiPeriodic,
        MotionClass::Chaotic,
        MotionClass::Undetermined,
    ]
    .into_iter()
    .map(|m| (m.name(), strip_motion_color(m)))
    .collect()
}

fn event_marks() -> Vec<(String, Rgba)> {
    vec![
        ("contact lost".to_string(), palette::CONTACT_LOST),
        ("back-flank hit".to_string(), palette::BACK_FLANK_HIT),
    ]
}

/// Every pair of `entries` (of `what`) at least `min_de` apart, in normal vision and under
/// deuteranopia; `others` too when given (each entry against each of them).
fn apart(
    what: &str,
    entries: &[(String, Rgba)],
    others: Option<&[(String, Rgba)]>,
    min_de: f64,
    problems: &mut Vec<String>,
) {
    let pairs: Vec<(&(String, Rgba), &(String, Rgba))> = match others {
        None => entries
            .iter()
            .enumerate()
            .flat_map(move |(i, a)| entries[i + 1..].iter().map(move |b| (a, b)))
            .collect(),
        Some(others) => entries
            .iter()
            .flat_map(move |a| others.iter().map(move |b| (a, b)))
            .collect(),
    };
    for ((na, a), (nb, b)) in pairs {
        let (normal, deutan) = difference(*a, *b);
        if normal < min_de || deutan < min_de {
            problems.push(format!(
                "{what}: {na} and {nb} differ by ΔE00 {normal:.1} (normal vision) and \
                 {deutan:.1} (deuteranopia); at least {min_de} wanted"
            ));
        }
    }
}

/// [`apart`] against the impact classes, which stand in the same figure.
fn apart_from_impacts(
    what: &str,
    entries: &[(String, Rgba)],
    min_de: f64,
    problems: &mut Vec<String>,
) {
    let impacts = impact_classes();
    apart(what, entries, Some(impacts.as_slice()), min_de, problems);
}

/// Every pair of `entries` at least `min_step` apart in greyscale [L*].
fn grey_steps(what: &str, entries: &[(String, Rgba)], min_step: f64, problems: &mut Vec<String>) {
    for (i, (na, a)) in entries.iter().enumerate() {
        for (nb, b) in &entries[i + 1..] {
            let step = (grey_lightness(*a) - grey_lightness(*b)).abs();
            if step < min_step {
                problems.push(format!(
                    "{what}: {na} and {nb} print {step:.1} L* apart in grey; at least \
                     {min_step} wanted"
                ));
            }
        }
    }
}

/// Every colour of `entries` at least 3:1 against the white page.
fn marks_on_white(what: &str, entries: &[(String, Rgba)], problems: &mut Vec<String>) {
    for (n, c) in entries {
        let ratio = contrast(*c, WHITE);
        if ratio < MARK_MIN_CONTRAST {
            problems.push(format!(
                "{what}: {n} has {ratio:.2}:1 against white; at least {MARK_MIN_CONTRAST}:1 wanted"
            ));
        }
    }
}

fn assert_none(problems: Vec<String>) {
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn impact_classes_stay_apart_in_colour_under_deuteranopia_and_in_grey() {
    let classes = impact_classes();
    let mut problems = Vec::new();
    apart(
        "impact classes",
        &classes,
        None,
        IMPACT_MIN_DE,
        &mut problems,
    );
    grey_steps(
        "impact classes",
        &classes,
        IMPACT_MIN_GREY_STEP,
        &mut problems,
    );
    marks_on_white("impact classes", &classes, &mut problems);
    // Their marks differ in shape too, so that they part even where colour does not.
    let shapes: BTreeSet<char> = IMPACTS.iter().map(|i| impact_shape(*i).glyph()).collect();
    if shapes.len() != IMPACTS.len() {
        problems.push(format!("impact classes share a mark shape: {shapes:?}"));
    }
    assert_none(problems);
}

#[test]
fn motion_classes_have_hues_of_their_own_apart_from_the_impact_classes() {
    let motions = motion_classes();
    let mut problems = Vec::new();
    apart(
        "motion classes",
        &motions,
        None,
        MOTION_MIN_DE,
        &mut problems,
    );
    // The impact and the motion maps stand side by side in one figure.
    apart_from_impacts(
        "motion against impact classes",
        &motions,
        ONE_FIGURE_MIN_DE,
        &mut problems,
    );
    assert_none(problems);
}

#[test]
fn lyapunov_strip_marks_keep_apart_from_the_impact_classes_above_them() {
    let strip = strip_classes();
    let mut problems = Vec::new();
    apart("λ1 strip marks", &strip, None, STRIP_MIN_DE, &mut problems);
    grey_steps("λ1 strip marks", &strip, STRIP_MIN_GREY_STEP, &mut problems);
    marks_on_white("λ1 strip marks", &strip, &mut problems);
    apart_from_impacts(
        "λ1 strip marks against impact classes",
        &strip,
        ONE_FIGURE_MIN_DE,
        &mut problems,
    );
    assert_none(problems);
}

#[test]
fn contact_event_marks_differ_from_each_other_and_from_every_impact_class() {
    let events = event_marks();
    let mut problems = Vec::new();
    apart("contact events", &events, None, EVENT_MIN_DE, &mut problems);
    marks_on_white("contact events", &events, &mut problems);
    apart_from_impacts(
        "contact events against impact classes",
        &events,
        EVENT_FROM_CLASS_MIN_DE,
        &mut problems,
    );
    assert_none(problems);
}

// --- the printed figures ---------------------------------------------------------------------

/// What a key entry's leading glyph draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum KeyKind {
    /// A mark or a swatch (●■▲▼◆), and an entry with no glyph (coloured words).
    Mark,
    /// A line (━).
    Line,
    /// A band (▬).
    Band,
}

const MARK_GLYPHS: [char; 5] = ['●', '■', '▲', '▼', '◆'];

/// A key entry's kind, its glyph, and its words.
fn key_parts(label: &str) -> (KeyKind, Option<char>, &str) {
    let mut chars = label.chars();
    let kind = match chars.next() {
        Some(g) if MARK_GLYPHS.contains(&g) => KeyKind::Mark,
        Some('━') => KeyKind::Line,
        Some('▬') => KeyKind::Band,
        _ => return (KeyKind::Mark, None, label),
    };
    (kind, label.chars().next(), chars.as_str().trim_start())
}

/// Every entry of a figure's keys: the figure's and each plot's.
fn keys(p: &Printed) -> Vec<(String, Rgba)> {
    let mut all = p.figure.scene.legend.clone();
    for plot in plots(&p.figure.scene) {
        all.extend(plot.legend.iter().cloned());
    }
    all
}

fn plots(scene: &Scene) -> impl Iterator<Item = &Plot2d> {
    scene.panels.iter().filter_map(|panel| match &panel.kind {
        PanelKind::Plot(plot) => Some(plot),
        _ => None,
    })
}

#[test]
fn no_colour_of_a_key_stands_for_two_things_in_a_figure() {
    let mut problems = Vec::new();
    for p in printed() {
        let k = keys(p);
        for (i, (la, ca)) in k.iter().enumerate() {
            for (lb, cb) in &k[i + 1..] {
                let ((kind_a, _, words_a), (kind_b, _, words_b)) = (key_parts(la), key_parts(lb));
                // One thing named twice (a mark and its swatch) is one meaning; a line and
                // a band of one grey are told apart by their glyphs.
                if words_a == words_b || kind_a != kind_b {
                    continue;
                }
                let (normal, deutan) = difference(*ca, *cb);
                if normal.min(deutan) < ONE_FIGURE_MIN_DE {
                    problems.push(format!(
                        "{}: \"{la}\" and \"{lb}\" are ΔE00 {normal:.1} apart (deuteranopia: \
                         {deutan:.1}); at least {ONE_FIGURE_MIN_DE} wanted",
                        p.name()
                    ));
                }
            }
        }
    }
    assert_none(problems);
}

#[test]
fn every_mark_reads_on_white_and_differs_in_shape_where_it_differs_in_colour() {
    let mut problems = Vec::new();
    for p in printed() {
        let k = keys(p);
        for plot in plots(&p.figure.scene) {
            for (i, a) in plot.clouds.iter().enumerate() {
                let ratio = contrast(a.color, WHITE);
                if ratio < MARK_MIN_CONTRAST {
                    problems.push(format!(
                        "{}, \"{}\": marks of {:?} have {ratio:.2}:1 against white",
                        p.name(),
                        plot.title,
                        rgba8(a.color)
                    ));
                }
                for b in &plot.clouds[i + 1..] {
                    if rgba8(a.color) != rgba8(b.color) && a.shape == b.shape {
                        problems.push(format!(
                            "{}, \"{}\": marks of {:?} and {:?} are both {:?}: the shape is \
                             the second cue where colour fails",
                            p.name(),
                            plot.title,
                            rgba8(a.color),
                            rgba8(b.color),
                            a.shape
                        ));
                    }
                }
                // The key shows the mark as drawn.
                let glyphs: Vec<char> = k
                    .iter()
                    .filter(|(_, c)| rgba8(*c) == rgba8(a.color))
                    .filter_map(|(label, _)| match key_parts(label) {
                        (KeyKind::Mark, Some(g), _) => Some(g),
                        _ => None,
                    })
                    .collect();
                if !glyphs.is_empty() && !glyphs.contains(&a.shape.glyph()) {
                    problems.push(format!(
                        "{}, \"{}\": marks drawn as {} but keyed as {glyphs:?}",
                        p.name(),
                        plot.title,
                        a.shape.glyph()
                    ));
                }
            }
        }
    }
    assert_none(problems);
}

#[test]
fn map_keys_are_swatches_with_their_words_in_ink() {
    let mut problems = Vec::new();
    for p in printed_of(&MAPS) {
        let k = keys(p);
        if k.is_empty() {
            problems.push(format!("{}: no key", p.name()));
        }
        for (label, color) in &k {
            if !label.starts_with("■ ") {
                problems.push(format!(
                    "{}: key entry \"{label}\" is not a ■ swatch",
                    p.name()
                ));
            }
            let c8 = rgba8(*color);
            let in_colour: Vec<&str> = p
                .drawing
                .texts()
                .filter(|t| rgba8(t.color)[..3] == c8[..3])
                .map(|t| t.text.as_str())
                .collect();
            // The swatch in the cells' colour …
            if !in_colour.iter().any(|t| t.contains('■')) {
                problems.push(format!(
                    "{}: no ■ drawn in the colour of \"{label}\"",
                    p.name()
                ));
            }
            // … and no words in a colour too light to read as text.
            let ratio = contrast(*color, WHITE);
            if ratio < TEXT_MIN_CONTRAST {
                if let Some(t) = in_colour
                    .iter()
                    .find(|t| t.chars().any(char::is_alphanumeric))
                {
                    problems.push(format!(
                        "{}: \"{t}\" is written in the swatch colour of \"{label}\" \
                         ({ratio:.2}:1 on white)",
                        p.name()
                    ));
                }
            }
        }
    }
    assert_none(problems);
}

/// The first file key (or `omega`) that `text` contains.
fn raw_key(text: &str) -> Option<&'static str> {
    FIELDS
        .iter()
        .map(|q| q.key)
        .chain([OMEGA.key])
        .find(|key| text.contains(key))
}

#[test]
fn map_axes_are_named_by_symbol_and_unit_not_by_file_key() {
    let mut problems = Vec::new();
    for p in printed_of(&MAPS) {
        let swept: &Quantity = match p.kind {
            FigureKind::MapOmegaB => &BACKLASH,
            _ => &ERROR_AMPLITUDE,
        };
        for plot in plots(&p.figure.scene) {
            for (label, q) in [(&plot.x_label, &OMEGA), (&plot.y_label, swept)] {
                if !label.contains(q.symbol) || !label.contains(&format!("[{}]", q.unit)) {
                    problems.push(format!(
                        "{}: axis \"{label}\" does not name {} by its symbol {} and unit {}",
                        p.name(),
                        q.name,
                        q.symbol,
                        q.unit
                    ));
                }
            }
        }
        for t in p.drawing.texts() {
            if let Some(key) = raw_key(&t.text) {
                problems.push(format!(
                    "{}: \"{}\" shows the file key {key}",
                    p.name(),
                    t.text
                ));
            }
        }
    }
    assert_none(problems);
}

/// `scene` without its keys, every filled cell in `fill` (or left empty with alpha 0).
fn cells_only(scene: &Scene, fill: Rgba) -> Scene {
    let mut s = scene.clone();
    s.legend.clear();
    for panel in &mut s.panels {
        if let PanelKind::Plot(plot) = &mut panel.kind {
            plot.legend.clear();
            if let Some(grid) = &mut plot.cells {
                for c in grid.colors.iter_mut().filter(|c| c[3] > 0.0) {
                    *c = fill;
                }
            }
        }
    }
    s
}

/// The regime maps as the PNG draws them (the GPU path, at each printed size): with every
/// cell in one colour, every pixel between the first and the last pixel of that colour of
/// each pixel row and column of a panel has exactly that colour, but where grid lines or
/// the frame lie (found by drawing the same plot with no cells). Cells drawn half a pixel
/// twice, or from fractional edges, show up as rows a level or more off: the bands.
#[test]
fn map_cells_fill_whole_pixels_without_bands() {
    super::common::private_runtime_dir();
    let gpu = GpuContext::new_headless().unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = SceneRenderer::new(&gpu, PassFormat::figure(1), 4).expect("renderer");
    let fill = palette::IMPACT_NONE;
    let want = rgba8(fill);
    let mut problems = Vec::new();
    for p in printed_of(&MAPS) {
        let size = p.print.size_px();
        let filled = cells_only(&p.figure.scene, fill);
        let bare = cells_only(&p.figure.scene, [0.0; 4]);
        let img = render_scene_with(&gpu, &mut renderer, &filled, size, &p.typography)
            .expect("render the filled map");
        let under = render_scene_with(&gpu, &mut renderer, &bare, size, &p.typography)
            .expect("render the map without cells");
        let (w, h) = img.dimensions();
        let at = |im: &image::RgbaImage, x: u32, y: u32| im.get_pixel(x, y).0;
        // Pixels that the grid, the frame or text cover in the plot without cells.
        let covered = |x: u32, y: u32| at(&under, x, y) != [255, 255, 255, 255];
        let mut off: BTreeSet<(u32, u32)> = BTreeSet::new();
        let mut checked = 0usize;
        let mut scan = |line: &[(u32, u32)], off: &mut BTreeSet<(u32, u32)>| {
            let inside: Vec<usize> = (0..line.len())
                .filter(|&i| at(&img, line[i].0, line[i].1) == want)
                .collect();
            if let (Some(&first), Some(&last)) = (inside.first(), inside.last()) {
                for &(x, y) in &line[first..=last] {
                    checked += 1;
                    if at(&img, x, y) != want && !covered(x, y) {
                        off.insert((x, y));
                    }
                }
            }
        };
        // Each plot's data rectangle [px] (stacked panels leave white between them).
        let ppp = p.typography.pixels_per_point;
        let layouts = gearscope_render::scene::panel_layouts(&filled, size, &p.typography);
        for layout in &layouts {
            let [l, t, r, b] = layout.data_pt.map(|v| v * ppp);
            let (x0, x1) = (l.floor().max(0.0) as u32, (r.ceil() as u32).min(w));
            let (y0, y1) = (t.floor().max(0.0) as u32, (b.ceil() as u32).min(h));
            for x in x0..x1 {
                let column: Vec<(u32, u32)> = (y0..y1).map(|y| (x, y)).collect();
                scan(&column, &mut off);
            }
            for y in y0..y1 {
                let row: Vec<(u32, u32)> = (x0..x1).map(|x| (x, y)).collect();
                scan(&row, &mut off);
            }
        }
        if checked == 0 {
            problems.push(format!("{}: no cell drawn in the fill colour", p.name()));
        }
        if let Some(&(x, y)) = off.iter().next() {
            let rows: BTreeSet<u32> = off.iter().map(|q| q.1).collect();
            problems.push(format!(
                "{}: {} pixels inside the cells differ from {want:?}, on {} pixel rows; \
                 the first at ({x}, {y}): {:?}",
                p.name(),
                off.len(),
                rows.len(),
                at(&img, x, y)
            ));
        }
    }
    assert_none(problems);
}
