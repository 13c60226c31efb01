// Anti-aliased thick 2-D polylines in plot data coordinates: one instance per segment, drawn
// as a capsule (`capsule.wgsl`). Loaded after `plot2d.wgsl` and `capsule.wgsl`.

struct SegmentIn {
    @builtin(vertex_index) corner: u32,
    @location(0) p0: vec2<f32>,      // data units
    @location(1) p1: vec2<f32>,      // data units
    @location(2) color: vec4<f32>,   // sRGB-encoded, straight alpha
    @location(3) width_px: f32,
};

fn to_px(p: vec2<f32>) -> vec2<f32> {
    let ndc = (p - plot.origin) * plot.scale;
    return (ndc * 0.5 + 0.5) * plot.viewport_px;
}

@vertex
fn vs_main(in: SegmentIn) -> VsOut {
    return capsule_vertex(
        to_px(in.p0),
        to_px(in.p1),
        vec2<f32>(0.0, 0.0),
        in.corner,
        in.width_px,
        in.color,
        plot.viewport_px,
    );
}
