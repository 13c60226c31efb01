//! A figure's files: its image in any of three formats from one scene (PNG through the GPU,
//! SVG and PDF as vector drawings of the same layout), the CSV of the plotted data and the
//! JSON sidecar of the settings.

use std::path::{Path, PathBuf};

use gearscope_core::analysis::IMPACT_DEFINITION_NOTE;
use gearscope_core::files::{
    check_writable, commit_all, AtomicFile, FileError, OutputSet, WritePolicy,
};
use gearscope_render::{vector, GpuContext};

use super::{scene, Figure, FigureData, FigureError};

/// Commit of the binary (set by build.rs), or "unknown".
pub const COMMIT: &str = match option_env!("GEARSCOPE_COMMIT") {
    Some(c) => c,
    None => "unknown",
};

/// An image format of a figure.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum ImageFormat {
    /// Raster, through the GPU (lavapipe without one), at --dpi.
    Png,
    /// Vector: lines, markers and text as text, physical size in mm.
    Svg,
    /// Vector, converted from the SVG; text embedded as text.
    Pdf,
}

impl ImageFormat {
    pub const ALL: [ImageFormat; 3] = [ImageFormat::Png, ImageFormat::Svg, ImageFormat::Pdf];

    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png => "png",
            ImageFormat::Svg => "svg",
            ImageFormat::Pdf => "pdf",
        }
    }

    /// The format a file name asks for by its extension.
    pub fn of_path(path: &Path) -> Option<ImageFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::ALL.into_iter().find(|f| f.extension() == ext)
    }

    pub fn is_vector(self) -> bool {
        self != ImageFormat::Png
    }
}

/// A figure's files: its images, the CSV of the plotted data and the JSON sidecar.
pub struct FigureFiles {
    pub images: Vec<(ImageFormat, Vec<u8>)>,
    pub csv: String,
    pub json: String,
    /// Time to render all the images [s].
    pub render_s: f64,
}

impl FigureFiles {
    /// `STEM.<format>` for each format, then `STEM.csv` and `STEM.json`.
    pub fn paths(stem: &Path, formats: &[ImageFormat]) -> Vec<PathBuf> {
        let with = |ext: &str| {
            let mut name = stem.as_os_str().to_owned();
            name.push(".");
            name.push(ext);
            PathBuf::from(name)
        };
        formats
            .iter()
            .map(|f| with(f.extension()))
            .chain([with("csv"), with("json")])
            .collect()
    }

    fn contents(&self) -> Vec<&[u8]> {
        self.images
            .iter()
            .map(|(_, b)| &b[..])
            .chain([self.csv.as_bytes(), self.json.as_bytes()])
            .collect()
    }

    fn formats(&self) -> Vec<ImageFormat> {
        self.images.iter().map(|(f, _)| *f).collect()
    }

    /// Writes the files beside each other as `STEM.*` under `policy`, after checking all of
    /// them (nothing is written when one of them may not be).
    pub fn write(&self, stem: &Path, policy: WritePolicy) -> Result<(), FigureError> {
        let paths = Self::paths(stem, &self.formats());
        for p in &paths {
            check_writable(p, policy)?;
        }
        // All complete under temporary names first, then moved into place together.
        let mut files = Vec::new();
        for (path, bytes) in paths.iter().zip(self.contents()) {
            let mut f = AtomicFile::create(path, policy)?;
            std::io::Write::write_all(&mut f, bytes).map_err(|e| FileError::Io {
                action: "writing",
                path: path.display().to_string(),
                reason: e.to_string(),
            })?;
            files.push(f);
        }
        commit_all(files)?;
        Ok(())
    }

    /// Writes the files as `STEM.*` of a set.
    pub fn write_into(&self, set: &mut OutputSet, stem: &str) -> Result<(), FigureError> {
        let paths = Self::paths(Path::new(stem), &self.formats());
        for (path, bytes) in paths.iter().zip(self.contents()) {
            set.write(&path.to_string_lossy(), |w| w.write_all(bytes))?;
        }
        Ok(())
    }
}

/// A printed figure's size and resolution (`figure --size`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PrintSize {
    pub width_mm: f64,
    pub height_mm: f64,
    pub dpi: f64,
    /// The run settings under the plot as well as in the sidecar.
    pub footer: bool,
    /// The figure title at the top (false: none and no room for it, `figure --no-title`;
    /// the sidecar keeps its text).
    pub title: bool,
    /// The height follows the figure's rows (`one-column`: the column's width is fixed, the
    /// height is the figure's to choose), see [`PrintSize::fitted_to`].
    pub height_from_figure: bool,
}

impl PrintSize {
    pub const ONE_COLUMN_MM: [f64; 2] = [85.0, 60.0];
    pub const TWO_COLUMN_MM: [f64; 2] = [170.0, 105.0];

    /// `WIDTHxHEIGHTmm`, `one-column` or `two-column`, at `dpi`.
    pub fn parse(text: &str, dpi: f64, footer: bool) -> Result<PrintSize, FigureError> {
        let bad = |why: &str| {
            FigureError::Invalid(format!(
                "--size {text}: {why}; allowed WIDTHxHEIGHTmm with each side 20 to 500 mm \
                 (e.g. 170x110mm), one-column or two-column"
            ))
        };
        let [width_mm, height_mm] = match text {
            "one-column" => Self::ONE_COLUMN_MM,
            "two-column" => Self::TWO_COLUMN_MM,
            _ => {
                let body = text
                    .strip_suffix("mm")
                    .ok_or_else(|| bad("no `mm` at the end"))?;
                let (w, h) = body
                    .split_once('x')
                    .ok_or_else(|| bad("no `x` between the sides"))?;
                let side = |v: &str| {
                    v.trim()
                        .parse::<f64>()
                        .map_err(|_| bad("a side is not a number"))
                };
                [side(w)?, side(h)?]
            }
        };
        if ![width_mm, height_mm]
            .iter()
            .all(|v| v.is_finite() && (20.0..=500.0).contains(v))
        {
            return Err(bad("a side is out of range"));
        }
        if !(dpi.is_finite() && (72.0..=1200.0).contains(&dpi)) {
            return Err(FigureError::Invalid(format!(
                "--dpi = {} is out of range: allowed 72 to 1200 pixels per inch",
                gearscope_core::params::echo_f64(dpi)
            )));
        }
        let p = PrintSize {
            width_mm,
            height_mm,
            dpi,
            footer,
            title: true,
            height_from_figure: text == "one-column",
        };
        let [w, h] = p.size_px();
        if w > 8192 || h > 8192 {
            return Err(FigureError::Invalid(format!(
                "--size {text} at --dpi {dpi} is {w} × {h} pixels: allowed at most 8192 a side (lower --dpi)"
            )));
        }
        Ok(p)
    }

    /// Printed height [mm] of the tallest row of panels at one column: a plot keeps about
    /// 30 mm of data height under its title and tick labels.
    pub const ONE_COLUMN_ROW_MM: f64 = 42.0;
    /// Room for the figure title and key above the rows [mm].
    pub const ONE_COLUMN_HEADER_MM: f64 = 16.0;
    /// The tallest figure a journal page holds [mm].
    pub const MAX_FIGURE_HEIGHT_MM: f64 = 230.0;

    /// This size for `scene`: with `height_from_figure`, as tall as its rows of panels need
    /// (each row [`Self::ONE_COLUMN_ROW_MM`] for the tallest, the others in proportion),
    /// never below the preset height nor above a page; otherwise unchanged.
    pub fn fitted_to(&self, scene: &scene::Scene) -> PrintSize {
        if !self.height_from_figure {
            return *self;
        }
        // Rows: the distinct vertical extents of the panels.
        let mut rows: Vec<[f32; 2]> = Vec::new();
        for p in &scene.panels {
            let [_, y0, _, y1] = p.area;
            if !rows
                .iter()
                .any(|r| (r[0] - y0).abs() < 1e-4 && (r[1] - y1).abs() < 1e-4)
            {
                rows.push([y0, y1]);
            }
        }
        let tallest = rows.iter().map(|r| r[1] - r[0]).fold(0.0f32, f32::max);
        if tallest <= 0.0 {
            return *self;
        }
        let rows_mm: f64 = rows
            .iter()
            .map(|r| Self::ONE_COLUMN_ROW_MM * f64::from((r[1] - r[0]) / tallest))
            .sum();
        let header = if self.title {
            Self::ONE_COLUMN_HEADER_MM
        } else {
            0.5 * Self::ONE_COLUMN_HEADER_MM
        };
        // The PNG stays within the 8192 px a side that `parse` allows.
        let max_mm = Self::MAX_FIGURE_HEIGHT_MM.min(8192.0 / self.dpi * 25.4);
        PrintSize {
            height_mm: (rows_mm + header).min(max_mm).max(self.height_mm),
            ..*self
        }
    }

    /// The PNG's size [px].
    pub fn size_px(&self) -> [u32; 2] {
        [self.width_mm, self.height_mm].map(|mm| (mm / 25.4 * self.dpi).round().max(1.0) as u32)
    }

    pub fn typography(&self) -> scene::Typography {
        scene::Typography {
            show_title: self.title,
            ..scene::Typography::print(self.dpi as f32, self.footer)
        }
    }
}

/// The GPU and its renderer, for PNG output (vector formats need neither).
pub type Raster<'a> = (&'a GpuContext, &'a mut scene::SceneRenderer);

/// Renders `fig` in `formats` at `size` [px] with screen typography, or at a printed size:
/// the images, the CSV and the JSON sidecar (parameters, settings, commit, adapter) as bytes,
/// for the caller to write. PNG needs `raster`.
pub fn render_figure(
    mut raster: Option<Raster<'_>>,
    fig: &Figure,
    d: &FigureData<'_>,
    size: [u32; 2],
    print: Option<PrintSize>,
    formats: &[ImageFormat],
) -> Result<FigureFiles, FigureError> {
    let t0 = std::time::Instant::now();
    let print = print.map(|p| p.fitted_to(&fig.scene));
    let (size, typo) = match &print {
        Some(p) => (p.size_px(), p.typography()),
        None => (size, scene::Typography::screen(size)),
    };
    // One SI prefix per quantity across the figure's panels, in every format.
    let typo = typo.for_scene(&fig.scene);
    let mut images = Vec::with_capacity(formats.len());
    let mut adapter = None;
    let mut drawing: Option<vector::Drawing> = None;
    for &format in formats {
        let bytes = match format {
            ImageFormat::Png => {
                let Some((gpu, renderer)) = raster.as_mut() else {
                    return Err(FigureError::Invalid(
                        "PNG output needs the GPU renderer".into(),
                    ));
                };
                adapter = Some(gpu.adapter_info());
                let img = scene::render_scene_with(gpu, renderer, &fig.scene, size, &typo)?;
                gearscope_render::encode_png(&img)?
            }
            ImageFormat::Svg | ImageFormat::Pdf => {
                let drawing = drawing.get_or_insert_with(|| {
                    let mut d = scene::scene_drawing(&fig.scene, size, &typo);
                    if let Some(p) = &print {
                        // The page exactly as asked (the layout is the PNG's, whose whole
                        // pixels differ by less than a pixel).
                        let pt = |mm: f64| (mm / 25.4 * 72.0) as f32;
                        d.size_pt = [pt(p.width_mm), pt(p.height_mm)];
                    }
                    d
                });
                if format == ImageFormat::Svg {
                    vector::to_svg(drawing, true).into_bytes()
                } else {
                    // The converter has the layout's own font: no stretching needed.
                    vector::svg_to_pdf(&vector::to_svg(drawing, false))?
                }
            }
        };
        images.push((format, bytes));
    }
    let render_s = t0.elapsed().as_secs_f64();
    let meta = serde_json::json!({
        "figure": fig.kind.name(),
        "version": env!("CARGO_PKG_VERSION"),
        "commit": COMMIT,
        "adapter": adapter,
        "formats": formats,
        "size_px": size,
        "print": print,
        // The title's text, and whether the image shows it (not with `--no-title`: the
        // caption then carries it).
        "title": fig.scene.title,
        "title_drawn": print.as_ref().is_none_or(|p| p.title),
        "settings_note": fig.scene.note,
        "settings": d.settings,
        "params": d.params,
        "impact_definition": IMPACT_DEFINITION_NOTE,
        "poincare_section": d.settings.section.describe(),
        "section_points": d.settings.section_points(),
        "render_seconds": render_s,
        "facts": fig.facts,
    });
    let json =
        serde_json::to_string_pretty(&meta).map_err(|e| FigureError::Invalid(e.to_string()))?;
    Ok(FigureFiles {
        images,
        csv: fig.csv.clone(),
        json,
        render_s,
    })
}
