// Anti-aliased thick 2-D polylines. One instance per segment, expanded to a screen-space quad
// of 4 vertices (triangle strip); the fragment shader evaluates the distance to the segment
// (a capsule, so joints and ends are round) and turns it into a 1-px smooth coverage edge.

struct Plot {
    // data -> NDC of the viewport: ndc = (p - origin) * scale. Subtracting first keeps
    // f32 precision when zoomed far from the data origin.
    scale: vec2<f32>,
    origin: vec2<f32>,
    viewport_px: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> plot: Plot;

struct SegmentIn {
    @builtin(vertex_index) corner: u32,
    @location(0) p0: vec2<f32>,      // data units
    @location(1) p1: vec2<f32>,      // data units
    @location(2) color: vec4<f32>,   // sRGB-encoded, straight alpha
    @location(3) width_px: f32,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    // position relative to p0 in pixels: x along the segment, y across it
    @location(0) local_px: vec2<f32>,
    // segment length and half width in pixels
    @location(1) @interpolate(flat) len_half_px: vec2<f32>,
    @location(2) @interpolate(flat) color: vec4<f32>,
};

fn to_px(p: vec2<f32>) -> vec2<f32> {
    let ndc = (p - plot.origin) * plot.scale;
    return (ndc * 0.5 + 0.5) * plot.viewport_px;
}

@vertex
fn vs_main(in: SegmentIn) -> VsOut {
    let a = to_px(in.p0);
    let b = to_px(in.p1);
    let d = b - a;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-4) {
        dir = d / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    // Lines thinner than 1 px are drawn 1 px wide with proportionally less alpha.
    let half_w = max(in.width_px, 1.0) * 0.5;
    let ext = half_w + 1.0; // room for the smooth edge
    let along_end = (in.corner & 1u) == 1u;
    let across_pos = (in.corner & 2u) == 2u;
    let along = select(-ext, len + ext, along_end);
    let across = select(-ext, ext, across_pos);
    let px = a + dir * along + nrm * across;

    var out: VsOut;
    out.position = vec4<f32>(px / plot.viewport_px * 2.0 - 1.0, 0.0, 1.0);
    out.local_px = vec2<f32>(along, across);
    out.len_half_px = vec2<f32>(len, half_w);
    var c = in.color;
    c.a = c.a * clamp(in.width_px, 0.0, 1.0);
    out.color = c;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let t = clamp(in.local_px.x, 0.0, in.len_half_px.x);
    let dist = length(vec2<f32>(in.local_px.x - t, in.local_px.y));
    let coverage = clamp(in.len_half_px.y + 0.5 - dist, 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    let a = in.color.a * coverage;
    return vec4<f32>(in.color.rgb * a, a); // premultiplied
}
