// Anti-aliased 2-D marks (discs, squares, triangles, diamonds): one instance per point, a
// 4-vertex quad (triangle strip) around it; coverage falls from 1 to 0 over 1 px at the
// mark's edge, from a signed distance to its outline (`mark_distance`).
// Loaded after `plot2d.wgsl` and `marker_shape.wgsl`.

struct PointIn {
    @builtin(vertex_index) corner: u32,
    @location(0) pos: vec2<f32>,      // data units
    @location(1) color: vec4<f32>,    // sRGB-encoded, straight alpha
    @location(2) diameter_px: f32,
    @location(3) shape: u32,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local_px: vec2<f32>,   // from the centre, y up
    @location(1) @interpolate(flat) radius_px: f32,
    @location(2) @interpolate(flat) color: vec4<f32>,
    @location(3) @interpolate(flat) shape: u32,
};

@vertex
fn vs_main(in: PointIn) -> VsOut {
    let centre_ndc = (in.pos - plot.origin) * plot.scale;
    // Points smaller than 1 px are drawn 1 px wide with proportionally less alpha.
    let r = max(in.diameter_px, 1.0) * 0.5;
    var reach = r;
    if (in.shape != SHAPE_CIRCLE) {
        reach = MARK_REACH * r;
    }
    // Room for the smooth edge: beyond a triangle's apex the edge fades over 2 px.
    let ext = reach + 1.0;
    let corner = vec2<f32>(
        select(-ext, ext, (in.corner & 1u) == 1u),
        select(-ext, ext, (in.corner & 2u) == 2u),
    );
    var out: VsOut;
    out.position = vec4<f32>(centre_ndc + corner * 2.0 / plot.viewport_px, 0.0, 1.0);
    out.local_px = corner;
    out.radius_px = r;
    out.shape = in.shape;
    var c = in.color;
    c.a = c.a * clamp(in.diameter_px * in.diameter_px, 0.0, 1.0);
    out.color = c;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let coverage = clamp(0.5 - mark_distance(in.local_px, in.radius_px, in.shape), 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    let a = in.color.a * coverage;
    return vec4<f32>(in.color.rgb * a, a); // premultiplied
}
