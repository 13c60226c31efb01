//! A scene as plain data: the figure, its panels, and what a panel holds (lines, point clouds,
//! bands, markers, cells, colour bars, a waterfall, gears). No GPU, no layout.

use crate::{GearPair, GearPose, GearStyle, OrbitCamera, Rgba};

pub const WHITE: Rgba = [1.0, 1.0, 1.0, 1.0];

/// A line in data coordinates.
#[derive(Debug, Clone)]
pub struct Line {
    pub points: Vec<[f32; 2]>,
    pub color: Rgba,
    pub width_px: f32,
}

/// A point cloud in data coordinates.
#[derive(Debug, Clone)]
pub struct Cloud {
    pub points: Vec<[f32; 2]>,
    pub color: Rgba,
    pub diameter_px: f32,
    /// The mark's shape: a second cue beside its colour (print is often grey).
    pub shape: MarkerShape,
}

/// The shape of a cloud's marks. [`MarkerShape::glyph`] is the character a key shows for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MarkerShape {
    #[default]
    Circle,
    Square,
    TriangleUp,
    TriangleDown,
    Diamond,
}

impl MarkerShape {
    /// The character that stands for the shape in a key (DejaVu Sans has them all).
    pub fn glyph(self) -> char {
        match self {
            MarkerShape::Circle => '●',
            MarkerShape::Square => '■',
            MarkerShape::TriangleUp => '▲',
            MarkerShape::TriangleDown => '▼',
            MarkerShape::Diamond => '◆',
        }
    }
}

/// A horizontal band y0..y1 across the plot (e.g. the backlash gap ±b).
#[derive(Debug, Clone)]
pub struct Band {
    pub y0: f64,
    pub y1: f64,
    pub color: Rgba,
}

/// A vertical marker line with a label at the top (e.g. f_m).
#[derive(Debug, Clone)]
pub struct Marker {
    pub x: f64,
    pub label: String,
    pub color: Rgba,
}

/// A grid of filled cells in data coordinates (a regime map): cell (i, j) spans
/// x_edges[i]..x_edges[i+1] by y_edges[j]..y_edges[j+1]; `colors` is row-major (j, then i);
/// a colour with alpha 0 leaves its cell empty.
#[derive(Debug, Clone)]
pub struct CellGrid {
    pub x_edges: Vec<f64>,
    pub y_edges: Vec<f64>,
    pub colors: Vec<Rgba>,
}

/// A colour bar: the colours of values `range[0]..range[1]` (log10 of them when `log`), as
/// evenly spaced stops from the low end, named by `label` (its unit gets an SI prefix as an
/// axis's does).
#[derive(Debug, Clone)]
pub struct ColourBar {
    pub label: String,
    pub range: [f64; 2],
    pub log: bool,
    pub stops: Vec<Rgba>,
}

impl ColourBar {
    /// The surface's colour map (viridis) over `range`.
    pub fn viridis(label: String, range: [f64; 2], log: bool) -> ColourBar {
        ColourBar {
            label,
            range,
            log,
            stops: (0..64).map(|i| crate::viridis(i as f32 / 63.0)).collect(),
        }
    }

    pub(super) fn colour_at(&self, t: f32) -> Rgba {
        let n = self.stops.len();
        if n == 0 {
            return [0.0, 0.0, 0.0, 0.0];
        }
        self.stops[((t.clamp(0.0, 1.0) * (n - 1) as f32).round() as usize).min(n - 1)]
    }
}

/// A 2-D plot: its names, ranges and layers. [`Plot2d::new`] (or [`Default`]) gives an empty
/// one over 0..1 × 0..1 with linear axes; set the rest with the struct-update syntax.
#[derive(Debug, Clone)]
pub struct Plot2d {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: [f64; 2],
    pub y_range: [f64; 2],
    pub y_log: bool,
    pub bands: Vec<Band>,
    pub lines: Vec<Line>,
    pub clouds: Vec<Cloud>,
    pub markers: Vec<Marker>,
    pub legend: Vec<(String, Rgba)>,
    /// Filled cells under everything else (regime maps).
    pub cells: Option<CellGrid>,
    /// A colour bar at the right of the plot.
    pub colour_bar: Option<ColourBar>,
    /// Names written on the plot at data points (a line's end: direct labels instead of a
    /// legend), each on a veil and moved clear of the others.
    pub end_labels: Vec<([f64; 2], String, Rgba)>,
}

impl Default for Plot2d {
    /// No names, 0..1 on both axes, linear, nothing drawn.
    fn default() -> Self {
        Plot2d {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_range: [0.0, 1.0],
            y_range: [0.0, 1.0],
            y_log: false,
            bands: Vec::new(),
            lines: Vec::new(),
            clouds: Vec::new(),
            markers: Vec::new(),
            legend: Vec::new(),
            cells: None,
            colour_bar: None,
            end_labels: Vec::new(),
        }
    }
}

impl Plot2d {
    /// An empty plot (see [`Default`]) with a title and axis names.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Plot2d {
        Plot2d {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Plot2d::default()
        }
    }
}

#[derive(Debug, Clone)]
pub struct Waterfall3d {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub z_label: String,
    pub x_range: [f64; 2],
    /// Amplitude range; log10 of it when `y_log`.
    pub y_range: [f64; 2],
    pub y_log: bool,
    pub z_range: [f64; 2],
    /// Heights in 0..1, row-major (n_params rows of n_freqs).
    pub heights: Vec<f32>,
    pub n_params: usize,
    pub n_freqs: usize,
    /// Extra 3-D lines in the unit box (order lines), each named at its last point; a
    /// non-finite point breaks a line (so that a leader to the name can stand apart from it).
    pub order_lines: Vec<(Vec<[f32; 3]>, String, Rgba)>,
    pub camera: OrbitCamera,
    /// Fit the camera to the panel (figures): from the given view direction, the distance,
    /// target and the box's stretch (`OrbitCamera::box_scale`) at which the box, its axes'
    /// text and the order lines' names fill the panel below its title; false keeps the
    /// camera as given (the window's orbit).
    pub fit_camera: bool,
    /// A colour bar of the heights, at the right of the box.
    pub colour_bar: Option<ColourBar>,
}

#[derive(Debug, Clone)]
pub struct GearsView {
    pub title: String,
    pub pair: GearPair,
    pub pose: GearPose,
    pub style: GearStyle,
    pub centre_m: [f64; 2],
    pub width_m: f64,
    pub notes: Vec<String>,
}

#[derive(Debug, Clone)]
pub enum PanelKind {
    Plot(Plot2d),
    Waterfall(Waterfall3d),
    Gears(GearsView),
}

/// A panel occupies a fraction of the figure: [x0, y0, x1, y1] in 0..1 (y down).
#[derive(Debug, Clone)]
pub struct Panel {
    pub area: [f32; 4],
    pub kind: PanelKind,
}

#[derive(Debug, Clone)]
pub struct Scene {
    pub title: String,
    /// Small print at the bottom: definitions, settings.
    pub note: String,
    pub panels: Vec<Panel>,
    /// A key for the whole figure, under its title (marks that every panel shares), so
    /// that no panel carries one over its data.
    pub legend: Vec<(String, Rgba)>,
}
