//! Type and axes as a production editor checks them, on every figure at one and two columns:
//! 4 to 6 ticks on every plot axis and colour bar, one number format an axis (the same
//! decimals on every tick; powers of ten on a log axis), the minus sign U+2212 in every
//! number, bold panel letters, one SI prefix per quantity across a figure's panels, no text
//! under 6 pt, off the page, over other text or over the data, `--no-title` without its title
//! or its room, and a PDF whose text is DejaVu Sans, embedded.

use super::*;
use gearscope_render::scene::{
    axes_ticks, panel_rects_pt, scene_drawing, text_layout_problems, typeset, AxisTicks, PanelKind,
    Scene, MAX_TICKS, MIN_TICKS,
};
use gearscope_render::MIN_TEXT_PT;

/// Every laid-out axis of every printed figure, with the figure's name.
fn every_axis() -> Vec<(String, AxisTicks)> {
    printed()
        .iter()
        .flat_map(|p| {
            axes_ticks(&p.figure.scene, p.print.size_px(), &p.typography)
                .into_iter()
                .map(move |a| (p.name(), a))
        })
        .collect()
}

fn describe(figure: &str, a: &AxisTicks) -> String {
    let labels: Vec<&str> = a.ticks.iter().map(|(_, t)| t.as_str()).collect();
    format!(
        "{figure}, panel {} {:?} \"{}\": {labels:?}",
        a.panel, a.axis, a.label
    )
}

#[test]
fn every_plot_axis_has_four_to_six_ticks() {
    // Gear views keep a length scale beside the drawing; plots and colour bars are read.
    let bad: Vec<String> = every_axis()
        .iter()
        .filter(|(_, a)| !a.gears && !(MIN_TICKS..=MAX_TICKS).contains(&a.ticks.len()))
        .map(|(f, a)| describe(f, a))
        .collect();
    assert!(
        bad.is_empty(),
        "axes without {MIN_TICKS} to {MAX_TICKS} ticks:\n{}",
        bad.join("\n")
    );
}

/// The number a tick label writes (with the minus sign U+2212 or a hyphen), if it is one.
fn number(label: &str) -> Option<f64> {
    label.replace('−', "-").parse().ok()
}

/// A power of ten as a log axis writes it: "10⁻⁴", "2×10⁵".
fn is_power_of_ten(label: &str) -> bool {
    let power = match label.split_once('×') {
        Some((mantissa, power)) => {
            if number(mantissa).is_none() {
                return false;
            }
            power
        }
        None => label,
    };
    power.strip_prefix("10").is_some_and(|exponent| {
        !exponent.is_empty() && exponent.chars().all(|c| "⁻⁰¹²³⁴⁵⁶⁷⁸⁹".contains(c))
    })
}

#[test]
fn every_axis_has_one_number_format() {
    let mut bad = Vec::new();
    for (figure, a) in every_axis() {
        let labels: Vec<&str> = a.ticks.iter().map(|(_, t)| t.as_str()).collect();
        let one_format = if a.log {
            // Powers of ten throughout, or whole numbers throughout (1, 10, 100).
            labels.iter().all(|l| is_power_of_ten(l))
                || labels
                    .iter()
                    .all(|l| number(l).is_some_and(|v| v.fract() == 0.0) && !l.contains('.'))
        } else {
            // Plain numbers, every one with the same decimals (not 0.2070 next to 0.21).
            let decimals: Vec<Option<usize>> = labels
                .iter()
                .map(|l| {
                    number(l)
                        .filter(|_| !l.contains(['e', 'E']))
                        .map(|_| l.split_once('.').map_or(0, |(_, d)| d.len()))
                })
                .collect();
            decimals.iter().all(|d| d.is_some()) && decimals.windows(2).all(|w| w[0] == w[1])
        };
        if !one_format {
            bad.push(describe(&figure, &a));
        }
    }
    assert!(
        bad.is_empty(),
        "axes whose ticks mix formats:\n{}",
        bad.join("\n")
    );
}

/// A hyphen-minus written where a minus sign belongs: before a digit, at the start, after a
/// space, a bracket or an operator, or as an exponent's sign (`1e-5`); not the hyphen of
/// `period-1` or `4-DOF`.
fn has_hyphen_minus(text: &str) -> bool {
    let c: Vec<char> = text.chars().collect();
    (0..c.len()).any(|i| {
        c[i] == '-'
            && c.get(i + 1).is_some_and(|d| d.is_ascii_digit())
            && match i.checked_sub(1).map(|k| c[k]) {
                None => true,
                Some(p) if p.is_alphanumeric() => {
                    matches!(p, 'e' | 'E') && i >= 2 && c[i - 2].is_ascii_digit()
                }
                Some(_) => true,
            }
    })
}

#[test]
fn numbers_are_written_with_the_minus_sign() {
    assert!(has_hyphen_minus("-5") && has_hyphen_minus("b = -5 µm") && has_hyphen_minus("1e-5"));
    assert!(!has_hyphen_minus("period-1") && !has_hyphen_minus("4-DOF") && !has_hyphen_minus("−5"));
    let mut bad = Vec::new();
    for (figure, a) in every_axis() {
        if a.ticks.iter().any(|(_, t)| t.contains('-')) {
            bad.push(format!("tick labels: {}", describe(&figure, &a)));
        }
    }
    for p in printed() {
        for t in p.drawing.texts() {
            if has_hyphen_minus(&t.text) {
                bad.push(format!("{}: \"{}\"", p.name(), t.text));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "hyphens where a minus sign (U+2212) belongs:\n{}",
        bad.join("\n")
    );
}

/// The panels' titles of a scene.
fn panel_titles(scene: &Scene) -> Vec<&str> {
    scene
        .panels
        .iter()
        .map(|panel| match &panel.kind {
            PanelKind::Plot(p) => p.title.as_str(),
            PanelKind::Waterfall(w) => w.title.as_str(),
            PanelKind::Gears(g) => g.title.as_str(),
        })
        .collect()
}

/// The panel letter "(a)" a title begins with.
fn panel_letter(title: &str) -> Option<&str> {
    let close = title.find(')')?;
    (title.starts_with('(') && close <= 4 && title[close + 1..].starts_with(' '))
        .then(|| &title[..=close])
}

#[test]
fn panel_letters_are_bold() {
    let mut bad = Vec::new();
    let mut letters = 0;
    for p in printed() {
        for letter in panel_titles(&p.figure.scene)
            .into_iter()
            .filter_map(panel_letter)
        {
            letters += 1;
            let runs: Vec<_> = p
                .drawing
                .texts()
                .filter(|t| t.text.starts_with(letter))
                .collect();
            if !runs.iter().any(|t| t.bold && t.text == letter) || runs.iter().any(|t| !t.bold) {
                let found: Vec<(&str, bool)> =
                    runs.iter().map(|t| (t.text.as_str(), t.bold)).collect();
                bad.push(format!("{}: {letter} drawn as {found:?}", p.name()));
            }
        }
        // Nothing else is bold.
        for t in p.drawing.texts().filter(|t| t.bold) {
            if panel_letter(&format!("{} x", t.text)).is_none() {
                bad.push(format!("{}: \"{}\" is bold", p.name(), t.text));
            }
        }
    }
    assert!(letters > 20, "only {letters} panel letters found");
    assert!(
        bad.is_empty(),
        "panel letters not set in bold on their own:\n{}",
        bad.join("\n")
    );
}

/// The unit of an axis name, "time t [ms]" → "ms".
fn unit(label: &str) -> Option<&str> {
    let body = label.strip_suffix(']')?;
    Some(&body[body.rfind('[')? + 1..])
}

#[test]
fn axes_of_one_quantity_share_one_prefix_across_a_figure() {
    let mut bad = Vec::new();
    for p in printed() {
        let axes = axes_ticks(&p.figure.scene, p.print.size_px(), &p.typography);
        let mut units: std::collections::BTreeMap<&str, std::collections::BTreeSet<&str>> =
            Default::default();
        for a in &axes {
            if let (Some(_), Some(u)) = (unit(&a.scene_label), unit(&a.label)) {
                units.entry(a.scene_label.as_str()).or_default().insert(u);
            }
        }
        for (label, u) in units.iter().filter(|(_, u)| u.len() > 1) {
            bad.push(format!("{}: \"{label}\" written in {u:?}", p.name()));
        }
        // The drawing shows the ticks as laid out (the same prefixes, so the same numbers).
        for a in &axes {
            for (_, tick) in &a.ticks {
                if !p.drawing.texts().any(|t| &t.text == tick) {
                    bad.push(format!(
                        "{}: tick \"{tick}\" of {} not drawn",
                        p.name(),
                        describe("", a)
                    ));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "one quantity in two prefixes, or ticks the drawing does not show:\n{}",
        bad.join("\n")
    );
}

#[test]
fn text_is_legible_apart_and_off_the_data() {
    let problems: Vec<String> = printed()
        .iter()
        .flat_map(|p| {
            text_layout_problems(
                &p.figure.scene,
                p.print.size_px(),
                &p.typography,
                MIN_TEXT_PT,
            )
            .into_iter()
            .map(move |problem| format!("{}: {problem}", p.name()))
        })
        .collect();
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn no_title_leaves_out_the_title_and_its_room() {
    use gearscope::figures::FigureKind as K;
    let kinds = [
        K::Validation,
        K::ImpactB,
        K::BifurcationB,
        K::Phase,
        K::Gears,
        K::MapOmegaB,
    ];
    for p in printed_of(&kinds) {
        let scene = &p.figure.scene;
        let title = typeset(&scene.title);
        // The title is painted first: its first row is the titled drawing's first text.
        let first = p
            .drawing
            .texts()
            .next()
            .unwrap_or_else(|| panic!("{}: no text", p.name()));
        assert!(
            first.text.len() > 8 && title.starts_with(&first.text),
            "{}: the first text \"{}\" is not the title's start \"{title}\"",
            p.name(),
            first.text
        );
        let untitled = gearscope_render::scene::Typography {
            show_title: false,
            ..p.typography
        };
        let size = p.print.size_px();
        let drawing = scene_drawing(scene, size, &untitled);
        let title_rows: Vec<&str> = p
            .drawing
            .texts()
            .take_while(|t| t.size_pt == first.size_pt && title.contains(t.text.as_str()))
            .map(|t| t.text.as_str())
            .collect();
        let left: Vec<&str> = drawing
            .texts()
            .filter(|t| title_rows.contains(&t.text.as_str()))
            .map(|t| t.text.as_str())
            .collect();
        assert!(left.is_empty(), "{}: title text drawn: {left:?}", p.name());
        // The panels move up by the title's room (at least its row), none kept empty.
        let top = |typo| {
            panel_rects_pt(scene, size, typo)
                .iter()
                .map(|r| r[1])
                .fold(f32::INFINITY, f32::min)
        };
        let (with, without) = (top(&p.typography), top(&untitled));
        assert!(
            without < with - 0.8 * p.typography.figure_title_pt,
            "{}: the panels start at {without:.1} pt without the title, {with:.1} pt with it",
            p.name()
        );
    }
}

#[test]
fn the_no_title_option_records_the_title_in_the_sidecar_only() {
    let dir = common::temp_dir("no-title");
    let out = dir.join("validation.svg");
    let (code, _, err) = common::gearscope(&[
        "figure",
        "validation",
        "--size",
        "one-column",
        "--no-title",
        "--out",
        common::s(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.with_extension("json")).expect("the sidecar"),
    )
    .expect("json");
    assert_eq!(meta["title_drawn"], false, "{meta}");
    let title = meta["title"].as_str().expect("the title's text");
    assert!(title.len() > 10, "{title}");
    let svg = std::fs::read_to_string(&out).expect("the svg");
    // The document's <title> keeps it (metadata); no drawn text does.
    let drawn = match (svg.find("<title>"), svg.find("</title>")) {
        (Some(a), Some(b)) => format!("{}{}", &svg[..a], &svg[b..]),
        _ => svg.clone(),
    };
    let start: String = typeset(title).chars().take(16).collect();
    assert!(
        !drawn.contains(&start),
        "the title \"{start}…\" is drawn in {}",
        out.display()
    );
    // Without a printed size there is no page to leave it off.
    let (code, _, err) = common::gearscope(&[
        "figure",
        "validation",
        "--no-title",
        "--out",
        common::s(&dir.join("screen.png")),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("--size"), "{err}");
}

fn tool(name: &str) -> bool {
    let found = std::process::Command::new(name).arg("-v").output().is_ok();
    if !found && std::env::var_os("GEARSCOPE_REQUIRE_PDF_TOOLS").is_some() {
        panic!("{name} is required (GEARSCOPE_REQUIRE_PDF_TOOLS) but not installed");
    }
    found
}

#[test]
fn the_pdf_embeds_dejavu_sans_and_nothing_else() {
    if !tool("pdffonts") {
        eprintln!("note: pdffonts (poppler-utils) missing: the PDF font check is skipped");
        return;
    }
    let dir = common::temp_dir("pdf-fonts");
    for p in printed_of(&[gearscope::figures::FigureKind::ImpactB]) {
        let svg = gearscope_render::vector::to_svg(&p.drawing, false);
        let pdf = gearscope_render::vector::svg_to_pdf(&svg).expect("the pdf");
        let path = dir.join(format!("impact-b-{}.pdf", p.size));
        std::fs::write(&path, pdf).expect("writing the pdf");
        let out = std::process::Command::new("pdffonts")
            .arg(&path)
            .output()
            .expect("pdffonts");
        assert!(
            out.status.success(),
            "pdffonts failed on {}",
            path.display()
        );
        let listing = String::from_utf8_lossy(&out.stdout);
        // Name, type, encoding, then "emb sub uni" as yes/no; the header is two lines.
        let fonts: Vec<(&str, bool)> = listing
            .lines()
            .skip(2)
            .filter_map(|l| {
                let name = l.split_whitespace().next()?;
                Some((name, l.split_whitespace().any(|f| f == "yes")))
            })
            .collect();
        let has = |face: &str| {
            fonts
                .iter()
                .any(|(n, emb)| *emb && n.rsplit('+').next() == Some(face))
        };
        assert!(has("DejaVuSans"), "{}: {listing}", p.name());
        assert!(
            has("DejaVuSans-Bold"),
            "{} (panel letters): {listing}",
            p.name()
        );
        assert!(
            fonts.iter().all(|(n, _)| n
                .rsplit('+')
                .next()
                .is_some_and(|f| f.starts_with("DejaVuSans"))),
            "{}: fonts other than DejaVu Sans: {listing}",
            p.name()
        );
    }
}
