//! Anti-aliased thick 2-D polylines in plot data coordinates.

use super::instanced::PlotLayer;
use super::{pack_rgba, PassFormat, PlotView, RenderError, Rgba, Viewport};

/// One polyline: points in data coordinates (non-finite points break the line), its colour
/// and its width in pixels.
#[derive(Clone, Copy, Debug)]
pub struct Polyline<'a> {
    pub points: &'a [[f32; 2]],
    pub color: Rgba,
    pub width_px: f32,
}

/// Per-segment instance: both end points, so each segment is one independent quad.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct SegmentInstance {
    p0: [f32; 2],
    p1: [f32; 2],
    color: u32,
    width_px: f32,
}

const SEGMENT_ATTRS: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4, 3 => Float32];

/// A stored polyline: a range of `LineRenderer::points` and its style.
#[derive(Clone, Copy, Debug)]
struct LineStyle {
    start: usize,
    len: usize,
    color: u32,
    width_px: f32,
}

/// Draws many polylines (10^5–10^6 vertices) with one instanced draw call.
///
/// Segments are drawn as round-capped capsules; where a translucent line overlaps itself at
/// a joint the overlap is slightly darker (opaque lines look seamless). Before upload, runs
/// of consecutive vertices inside one pixel column are reduced to their first, lowest,
/// highest and last vertex ("M4" decimation), which draws the same pixels: a 10^6-vertex
/// time series then costs a few thousand segments, which matters on a software rasteriser
/// where each segment costs about a microsecond. The data are kept so that `set_view` can
/// decimate again for a new zoom.
pub struct LineRenderer {
    layer: PlotLayer<SegmentInstance>,
    n_segments: u32,
    viewport: Option<Viewport>,
    points: Vec<[f32; 2]>,
    lines: Vec<LineStyle>,
    scratch: Vec<SegmentInstance>,
}

impl LineRenderer {
    pub fn new(device: &wgpu::Device, format: PassFormat) -> Result<Self, RenderError> {
        super::gpu_scope(device, "creating the line pipeline", || Self {
            layer: PlotLayer::new(
                device,
                format,
                "lines2d",
                // WGSL has no #include: the shared pieces go first.
                concat!(
                    include_str!("../../../shaders/plot2d.wgsl"),
                    include_str!("../../../shaders/capsule.wgsl"),
                    include_str!("../../../shaders/lines2d.wgsl"),
                ),
                &SEGMENT_ATTRS,
                "lines2d segments",
                wgpu::BufferUsages::VERTEX,
            ),
            n_segments: 0,
            viewport: None,
            points: Vec::new(),
            lines: Vec::new(),
            scratch: Vec::new(),
        })
    }

    /// Stores the polylines and uploads them for `view`. Call again with new data; for
    /// pan/zoom only, use [`Self::set_view`].
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &PlotView,
        lines: &[Polyline<'_>],
    ) -> Result<(), RenderError> {
        self.points.clear();
        self.lines.clear();
        for line in lines {
            self.lines.push(LineStyle {
                start: self.points.len(),
                len: line.points.len(),
                color: pack_rgba(line.color),
                width_px: line.width_px.max(0.0),
            });
            self.points.extend_from_slice(line.points);
        }
        self.set_view(device, queue, view)
    }

    /// Changes the data → viewport mapping: decimates the stored lines for it and uploads.
    pub fn set_view(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &PlotView,
    ) -> Result<(), RenderError> {
        let uniform = self.layer.write_view(queue, view);
        self.viewport = Some(view.viewport);

        // Pixel column of a data x: the same map as the shader's, up to the viewport origin.
        let (sx, ox) = (uniform.scale[0], uniform.origin[0]);
        let half_w = 0.5 * uniform.viewport_px[0];
        let column = |x: f32| ((x - ox) * sx * half_w).floor();
        self.scratch.clear();
        for line in &self.lines {
            let pts = &self.points[line.start..line.start + line.len];
            decimate(pts, column, |p0, p1| {
                self.scratch.push(SegmentInstance {
                    p0,
                    p1,
                    color: line.color,
                    width_px: line.width_px,
                });
            });
        }
        self.n_segments = u32::try_from(self.scratch.len()).map_err(|_| {
            RenderError::InvalidInput(format!("{} line segments is too many", self.scratch.len()))
        })?;
        self.layer
            .instances
            .write(device, queue, bytemuck::cast_slice(&self.scratch))?;
        Ok(())
    }

    /// Number of segments drawn after decimation (for diagnostics).
    pub fn segment_count(&self) -> u32 {
        self.n_segments
    }

    /// Records the draw; sets the pass's viewport and scissor to the plot viewport.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let Some(viewport) = self.viewport else {
            return;
        };
        if self.n_segments == 0 || !viewport.apply(pass) {
            return;
        }
        self.layer.paint(pass, self.n_segments);
    }
}

/// Consecutive vertices of one pixel column, reduced to four (by index, so the path keeps
/// its order).
struct Bucket {
    column: f32,
    first: (usize, [f32; 2]),
    low: (usize, [f32; 2]),
    high: (usize, [f32; 2]),
    last: (usize, [f32; 2]),
}

impl Bucket {
    fn new(column: f32, i: usize, p: [f32; 2]) -> Self {
        Self {
            column,
            first: (i, p),
            low: (i, p),
            high: (i, p),
            last: (i, p),
        }
    }

    fn add(&mut self, i: usize, p: [f32; 2]) {
        if p[1] < self.low.1[1] {
            self.low = (i, p);
        }
        if p[1] > self.high.1[1] {
            self.high = (i, p);
        }
        self.last = (i, p);
    }

    /// The kept vertices in path order, without repeats.
    fn vertices(&self) -> impl Iterator<Item = [f32; 2]> {
        let mut v = [self.first, self.low, self.high, self.last];
        v.sort_by_key(|(i, _)| *i);
        let mut prev = usize::MAX;
        v.into_iter().filter_map(move |(i, p)| {
            let keep = i != prev;
            prev = i;
            keep.then_some(p)
        })
    }
}

/// Emits the segments of `pts` after per-column M4 decimation; non-finite points break the
/// line. `column` maps a data x to its pixel column.
pub(crate) fn decimate(
    pts: &[[f32; 2]],
    column: impl Fn(f32) -> f32,
    mut emit: impl FnMut([f32; 2], [f32; 2]),
) {
    let mut prev: Option<[f32; 2]> = None;
    let mut bucket: Option<Bucket> = None;
    let mut flush = |bucket: &mut Option<Bucket>, prev: &mut Option<[f32; 2]>| {
        if let Some(b) = bucket.take() {
            for p in b.vertices() {
                if let Some(q) = *prev {
                    emit(q, p);
                }
                *prev = Some(p);
            }
        }
    };
    for (i, &p) in pts.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            flush(&mut bucket, &mut prev);
            prev = None;
            continue;
        }
        let col = column(p[0]);
        match bucket.as_mut() {
            Some(b) if b.column == col => b.add(i, p),
            _ => {
                flush(&mut bucket, &mut prev);
                bucket = Some(Bucket::new(col, i, p));
            }
        }
    }
    flush(&mut bucket, &mut prev);
}
