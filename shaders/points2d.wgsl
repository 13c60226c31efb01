// Round anti-aliased 2-D points: one instance per point, a 4-vertex quad (triangle strip)
// around it; coverage falls from 1 to 0 over 1 px at the disc's edge. Loaded after
// `plot2d.wgsl`.

struct PointIn {
    @builtin(vertex_index) corner: u32,
    @location(0) pos: vec2<f32>,      // data units
    @location(1) color: vec4<f32>,    // sRGB-encoded, straight alpha
    @location(2) diameter_px: f32,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local_px: vec2<f32>,
    @location(1) @interpolate(flat) radius_px: f32,
    @location(2) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn vs_main(in: PointIn) -> VsOut {
    let centre_ndc = (in.pos - plot.origin) * plot.scale;
    // Points smaller than 1 px are drawn 1 px wide with proportionally less alpha.
    let r = max(in.diameter_px, 1.0) * 0.5;
    let ext = r + 0.5;
    let corner = vec2<f32>(
        select(-ext, ext, (in.corner & 1u) == 1u),
        select(-ext, ext, (in.corner & 2u) == 2u),
    );
    var out: VsOut;
    out.position = vec4<f32>(centre_ndc + corner * 2.0 / plot.viewport_px, 0.0, 1.0);
    out.local_px = corner;
    out.radius_px = r;
    var c = in.color;
    c.a = c.a * clamp(in.diameter_px * in.diameter_px, 0.0, 1.0);
    out.color = c;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let coverage = clamp(in.radius_px + 0.5 - length(in.local_px), 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    let a = in.color.a * coverage;
    return vec4<f32>(in.color.rgb * a, a); // premultiplied
}
