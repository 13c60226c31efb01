//! Every figure as SVG and PDF at one-column size, checked as a reader would: the SVG is XML
//! with a physical size and its text as `<text>`; the PDF passes `qpdf --check`, its page is
//! the size asked for, and `pdftotext` finds the title and axis names; SVG, PDF and the PNG
//! share one layout (the same texts, the title where the scene put it).
//!
//! qpdf and pdftotext (poppler-utils) are installed by `.ci/run`; elsewhere the PDF checks
//! are skipped with a note unless `GEARSCOPE_REQUIRE_PDF_TOOLS=1`.

use gearscope::figures::{render_figure, Figure, FigureData, ImageFormat, PrintSize};
use gearscope_render::scene::{scene_text_boxes, SceneRenderer};
use gearscope_render::GpuContext;
use std::path::Path;
use std::process::Command;

/// Non-space characters of `texts`, sorted: the same multiset means the same text.
fn glyphs<'a>(texts: impl Iterator<Item = &'a str>) -> Vec<char> {
    let mut v: Vec<char> = texts
        .flat_map(|t| t.chars())
        .filter(|c| !c.is_whitespace())
        .collect();
    v.sort_unstable();
    v
}

fn tool(name: &str) -> bool {
    let found = Command::new(name).arg("-v").output().is_ok();
    if !found && std::env::var_os("GEARSCOPE_REQUIRE_PDF_TOOLS").is_some() {
        panic!("{name} is required (GEARSCOPE_REQUIRE_PDF_TOOLS) but not installed");
    }
    found
}

pub fn check_figure_formats(
    r: &mut SceneRenderer,
    gpu: &GpuContext,
    fig: &Figure,
    data: &FigureData<'_>,
    dir: &Path,
) {
    let name = fig.kind.name();
    let print = PrintSize::parse("85x60mm", 150.0, false).expect("size");
    let files = render_figure(
        Some((gpu, r)),
        fig,
        data,
        [0, 0],
        Some(print),
        &ImageFormat::ALL,
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"));
    let image = |f: ImageFormat| {
        &files
            .images
            .iter()
            .find(|(g, _)| *g == f)
            .unwrap_or_else(|| panic!("{name}: no {f:?}"))
            .1
    };
    let png = image::load_from_memory(image(ImageFormat::Png)).expect("png");
    assert_eq!([png.width(), png.height()], print.size_px(), "{name}");

    // SVG: XML, physical size, text as text.
    let svg = std::str::from_utf8(image(ImageFormat::Svg)).expect("utf-8 svg");
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("{name}.svg: {e}"));
    let root = doc.root_element();
    assert_eq!(root.attribute("width"), Some("85mm"), "{name}");
    assert_eq!(root.attribute("height"), Some("60mm"), "{name}");
    assert!(root.attribute("viewBox").is_some(), "{name}");
    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            assert!(
                n.attribute("font-size").is_some(),
                "{name}: text without font-size"
            );
            n.text().unwrap_or("").to_string()
        })
        .collect();
    // The same text as the PNG's overlay paints (both come from one egui frame).
    let boxes = scene_text_boxes(&fig.scene, print.size_px(), &print.typography());
    assert_eq!(
        glyphs(texts.iter().map(|t| t.as_str())),
        glyphs(boxes.iter().map(|b| b.text.as_str())),
        "{name}: the SVG's text differs from the PNG's"
    );

    // PDF: a real reader opens it, finds its words where the scene put them.
    let pdf_path = dir.join(format!("{name}-check.pdf"));
    std::fs::write(&pdf_path, image(ImageFormat::Pdf)).expect("write pdf");
    if !(tool("qpdf") && tool("pdftotext")) {
        eprintln!("note: qpdf or pdftotext missing: PDF checks of {name} skipped");
        return;
    }
    let check = Command::new("qpdf")
        .arg("--check")
        .arg(&pdf_path)
        .output()
        .expect("qpdf");
    assert!(
        check.status.success(),
        "{name}.pdf: {}",
        String::from_utf8_lossy(&check.stdout)
    );
    let bbox = Command::new("pdftotext")
        .args(["-bbox"])
        .arg(&pdf_path)
        .arg("-")
        .output()
        .expect("pdftotext");
    assert!(bbox.status.success(), "{name}: pdftotext failed");
    let html = String::from_utf8_lossy(&bbox.stdout);
    // The page: 85 × 60 mm in points.
    let page = html
        .lines()
        .find(|l| l.contains("<page "))
        .unwrap_or_else(|| panic!("{name}: no page in {html}"));
    let attr = |line: &str, key: &str| -> f64 {
        let start = line.find(&format!("{key}=\"")).expect("attribute") + key.len() + 2;
        line[start..]
            .split('"')
            .next()
            .unwrap_or("")
            .parse()
            .expect("number")
    };
    assert!(
        (attr(page, "width") - 85.0 / 25.4 * 72.0).abs() < 0.5,
        "{name}: {page}"
    );
    assert!(
        (attr(page, "height") - 60.0 / 25.4 * 72.0).abs() < 0.5,
        "{name}: {page}"
    );
    let words: Vec<(String, [f64; 4])> = html
        .lines()
        .filter(|l| l.contains("<word "))
        .map(|l| {
            let text = l
                .split('>')
                .nth(1)
                .unwrap_or("")
                .split('<')
                .next()
                .unwrap_or("");
            let text = text
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&apos;", "'")
                .replace("&quot;", "\"")
                .replace("&amp;", "&");
            (text, ["xMin", "yMin", "xMax", "yMax"].map(|k| attr(l, k)))
        })
        .collect();
    let pdf_text: String = words
        .iter()
        .map(|(w, _)| w.as_str())
        .collect::<Vec<_>>()
        .join(" ");
    // Every text the PNG paints (title, panel titles, axis names with their SI prefixes,
    // ticks, keys), word by word.
    let wanted: Vec<&str> = boxes.iter().map(|b| b.text.as_str()).collect();
    // pdftotext splits a rotated word now and then (its own heuristics): compare without
    // spaces.
    let joined: String = pdf_text.chars().filter(|c| !c.is_whitespace()).collect();
    for text in wanted {
        for word in text.split_whitespace() {
            assert!(
                joined.contains(word),
                "{name}.pdf: `{word}` of `{text}` not found as text in: {pdf_text}"
            );
        }
    }
    // The title's first word lies where the scene laid it out (within 1.5 pt).
    let first = fig.scene.title.split_whitespace().next().unwrap_or("");
    let title_box = boxes
        .iter()
        .find(|b| b.text.starts_with(first))
        .unwrap_or_else(|| panic!("{name}: no title box"));
    let (_, [x0, y0, _, _]) = words
        .iter()
        .find(|(w, _)| w == first)
        .unwrap_or_else(|| panic!("{name}: `{first}` not in the PDF"));
    assert!(
        (x0 - f64::from(title_box.rect_pt[0])).abs() < 1.5
            && (y0 - f64::from(title_box.rect_pt[1])).abs() < 2.0,
        "{name}: the PDF's title at x {x0:.1}, top {y0:.1} pt, the scene's at {:?}",
        title_box.rect_pt
    );
}
