//! PDF through `svg2pdf` (the typst project's maintained SVG → PDF converter, on `usvg`):
//! the PDF is the SVG, so both formats always agree. Text stays text: the fonts the layout
//! was measured with (DejaVu Sans and its bold, [`crate::scene::fonts`], with egui's
//! defaults as fallbacks) are embedded, subset, with their Unicode map, so a reader can
//! search and copy the labels.

use std::sync::{Arc, OnceLock};

use svg2pdf::usvg;

use crate::scene::FONT_FAMILY_NAME;
use crate::RenderError;

/// The fonts the scene's text was laid out with, loaded once.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            for data in crate::scene::fonts().font_data.values() {
                db.load_font_data(data.bytes().to_vec());
            }
            db.set_sans_serif_family(FONT_FAMILY_NAME);
            Arc::new(db)
        })
        .clone()
}

/// A PDF of one page holding the SVG document `svg` at its own physical size.
pub fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, RenderError> {
    let options = usvg::Options {
        font_family: FONT_FAMILY_NAME.into(),
        fontdb: fonts(),
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(svg, &options)
        .map_err(|e| RenderError::Vector(format!("reading the SVG: {e}")))?;
    // usvg measures physical units at 96 user units an inch: keep the page in millimetres.
    let page = svg2pdf::PageOptions { dpi: 96.0 };
    svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page)
        .map_err(|e| RenderError::Vector(format!("converting the SVG to PDF: {e}")))
}
