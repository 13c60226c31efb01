//! SVG 1.1 text of a [`Drawing`], written directly: the format is plain XML and every item
//! maps onto one element, so a writer crate would add a dependency and no safety.

use std::fmt::Write;

use super::{Drawing, Item, Stroke, TextRun};
use crate::scene::MarkerShape;
use crate::Rgba;

/// The font the layout was measured with (DejaVu Sans, [`crate::scene::fonts`]; the PDF
/// embeds it), then its look-alikes (DejaVu descends from Bitstream Vera; Verdana is as
/// wide): `textLength` keeps each run's measured width in any of them.
pub const FONT_FAMILY: &str = "'DejaVu Sans', 'Bitstream Vera Sans', Verdana, sans-serif";
/// The regular weight; a bold run (a panel letter) says `font-weight="bold"` (700).
pub const FONT_WEIGHT: u16 = 400;

const MM_PER_PT: f32 = 25.4 / 72.0;

/// The drawing as an SVG document: `width`/`height` in mm, a `viewBox` in points, text as
/// `<text>` with its `font-size` in points and, with `text_length`, the width it was laid out
/// at (for viewers that substitute another font; a converter holding the layout's own font
/// does better without, as PDF readers then see words, not spaced glyphs).
pub fn to_svg(d: &Drawing, text_length: bool) -> String {
    let [w, h] = d.size_pt;
    let mut s = String::with_capacity(64 * d.items.len() + 1024);
    let _ = write!(
        s,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" \
         version=\"1.1\" width=\"{}mm\" height=\"{}mm\" viewBox=\"0 0 {} {}\">\n<title>",
        num(w * MM_PER_PT),
        num(h * MM_PER_PT),
        num(w),
        num(h)
    );
    escape_into(&mut s, &d.title);
    let _ = write!(
        s,
        "</title>\n<rect width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>\n<g font-family=\"{}\" \
         font-weight=\"{FONT_WEIGHT}\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n",
        num(w),
        num(h),
        FONT_FAMILY.replace('\'', "&apos;")
    );
    let mut clip_id = 0;
    // Open clip groups: an unmatched end is ignored, an unclosed start closed at the end,
    // so the document stays well-formed whatever the items.
    let mut open_clips = 0usize;
    for item in &d.items {
        match item {
            Item::Path {
                points,
                closed,
                fill,
                stroke,
            } => {
                if points.len() < 2 || (fill.is_none() && stroke.is_none()) {
                    continue;
                }
                s.push_str("<path d=\"");
                path_data(&mut s, points, *closed);
                s.push('"');
                match fill {
                    Some(c) if *closed => paint(&mut s, "fill", *c),
                    _ => s.push_str(" fill=\"none\""),
                }
                if let Some(st) = stroke {
                    stroke_attrs(&mut s, st);
                }
                s.push_str("/>\n");
            }
            Item::Region { rings, fill } => {
                s.push_str("<path d=\"");
                for r in rings {
                    path_data(&mut s, r, true);
                }
                s.push_str("\" fill-rule=\"evenodd\"");
                paint(&mut s, "fill", *fill);
                s.push_str("/>\n");
            }
            Item::Rect { rect_pt, fill } => {
                let [l, t, r, b] = *rect_pt;
                let _ = write!(
                    s,
                    "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"",
                    num(l),
                    num(t),
                    num((r - l).max(0.0)),
                    num((b - t).max(0.0))
                );
                paint(&mut s, "fill", *fill);
                s.push_str("/>\n");
            }
            Item::Dots {
                centres,
                diameter_pt,
                color,
                shape,
            } => {
                s.push_str("<g");
                paint(&mut s, "fill", *color);
                s.push_str(">\n");
                for c in centres {
                    mark(&mut s, *shape, *c, *diameter_pt);
                }
                s.push_str("</g>\n");
            }
            Item::Text(t) => text(&mut s, t, text_length),
            Item::BeginClip { rect_pt } => {
                clip_id += 1;
                open_clips += 1;
                let [l, t, r, b] = *rect_pt;
                let _ = write!(
                    s,
                    "<clipPath id=\"clip{clip_id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" \
                     height=\"{}\"/></clipPath>\n<g clip-path=\"url(#clip{clip_id})\">\n",
                    num(l),
                    num(t),
                    num((r - l).max(0.0)),
                    num((b - t).max(0.0))
                );
            }
            Item::EndClip if open_clips > 0 => {
                open_clips -= 1;
                s.push_str("</g>\n");
            }
            Item::EndClip => {}
        }
    }
    for _ in 0..open_clips {
        s.push_str("</g>\n");
    }
    s.push_str("</g>\n</svg>\n");
    s
}

fn text(s: &mut String, t: &TextRun, text_length: bool) {
    s.push_str("<text");
    if let Some((o, angle)) = t.rotation {
        let _ = write!(
            s,
            " transform=\"translate({} {}) rotate({})\"",
            num(o[0]),
            num(o[1]),
            num(angle.to_degrees())
        );
    }
    let _ = write!(
        s,
        " x=\"{}\" y=\"{}\" font-size=\"{}\"",
        num(t.x_pt),
        num(t.y_pt),
        num(t.size_pt)
    );
    if t.bold {
        s.push_str(" font-weight=\"bold\"");
    }
    paint(s, "fill", t.color);
    if text_length && t.width_pt > 0.0 {
        let _ = write!(
            s,
            " textLength=\"{}\" lengthAdjust=\"spacingAndGlyphs\"",
            num(t.width_pt)
        );
    }
    s.push_str(" xml:space=\"preserve\">");
    escape_into(s, &t.text);
    s.push_str("</text>\n");
}

/// One mark of a point cloud: a `<circle>`, a `<rect>` (square) or a `<polygon>` (triangles,
/// diamond) of the disc's area, as [`super::marker_polygon`] draws it.
fn mark(s: &mut String, shape: MarkerShape, c: [f32; 2], diameter_pt: f32) {
    match shape {
        MarkerShape::Circle => {
            let _ = writeln!(
                s,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"/>",
                coarse(c[0]),
                coarse(c[1]),
                num(0.5 * diameter_pt)
            );
        }
        MarkerShape::Square => {
            let corners = super::marker_polygon(shape, c, diameter_pt).unwrap_or_default();
            let (l, t) = corners.first().map_or((c[0], c[1]), |p| (p[0], p[1]));
            let side = 2.0 * (c[0] - l).abs();
            let _ = writeln!(
                s,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>",
                num(l),
                num(t),
                num(side),
                num(side)
            );
        }
        _ => {
            let corners = super::marker_polygon(shape, c, diameter_pt).unwrap_or_default();
            s.push_str("<polygon points=\"");
            for (i, p) in corners.iter().enumerate() {
                if i > 0 {
                    s.push(' ');
                }
                let _ = write!(s, "{},{}", num(p[0]), num(p[1]));
            }
            s.push_str("\"/>\n");
        }
    }
}

/// Path data to 0.1 pt (35 µm on paper, below what print resolves): paths are most of a
/// file's bytes.
fn path_data(s: &mut String, points: &[[f32; 2]], closed: bool) {
    for (i, p) in points.iter().enumerate() {
        let _ = write!(
            s,
            "{}{} {}",
            if i == 0 { 'M' } else { 'L' },
            coarse(p[0]),
            coarse(p[1])
        );
    }
    if closed {
        s.push('Z');
    }
}

fn stroke_attrs(s: &mut String, st: &Stroke) {
    paint(s, "stroke", st.color);
    let _ = write!(s, " stroke-width=\"{}\"", num(st.width_pt));
}

/// ` fill="#rrggbb"` (and its opacity when not opaque).
fn paint(s: &mut String, attr: &str, c: Rgba) {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let _ = write!(
        s,
        " {attr}=\"#{:02x}{:02x}{:02x}\"",
        q(c[0]),
        q(c[1]),
        q(c[2])
    );
    if c[3] < 0.998 {
        let _ = write!(s, " {attr}-opacity=\"{}\"", num(c[3].clamp(0.0, 1.0)));
    }
}

/// A coordinate to 0.01 pt (3.5 µm on paper), without trailing zeros.
fn num(v: f32) -> String {
    fixed(v, 2)
}

fn coarse(v: f32) -> String {
    fixed(v, 1)
}

fn fixed(v: f32, decimals: usize) -> String {
    if !v.is_finite() {
        return "0".into();
    }
    let mut t = format!("{:.*}", decimals, v);
    if t.contains('.') {
        while t.ends_with('0') {
            t.pop();
        }
        if t.ends_with('.') {
            t.pop();
        }
    }
    if t == "-0" {
        t = "0".into();
    }
    t
}

fn escape_into(s: &mut String, text: &str) {
    for ch in text.chars() {
        match ch {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            // Characters XML 1.0 does not allow.
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => {}
            '\u{FFFE}' | '\u{FFFF}' => {}
            c => s.push(c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_exact_to_a_hundredth() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.256), "1.26");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(120.5), "120.5");
        assert_eq!(num(f32::NAN), "0");
        assert_eq!(coarse(2.04), "2");
        assert_eq!(coarse(-0.04), "0");
    }

    #[test]
    fn text_is_escaped() {
        let mut s = String::new();
        escape_into(&mut s, "a<b & \"c\"\u{1}\u{FFFF}");
        assert_eq!(s, "a&lt;b &amp; &quot;c&quot;");
    }
}
