// Anti-aliased thick 3-D polylines drawn over the waterfall surface: each segment is
// projected, expanded to a screen-space quad (round caps, as the 2-D lines) and depth-tested
// with a small bias towards the camera so lines lying on the surface stay visible.

struct Camera {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light_dir: vec4<f32>,
    viewport_px: vec2<f32>,
    depth_bias_ndc: f32,
    _pad: f32,
};

@group(0) @binding(0) var<uniform> cam: Camera;

struct SegmentIn {
    @builtin(vertex_index) corner: u32,
    @location(0) p0: vec3<f32>,
    @location(1) p1: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) width_px: f32,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local_px: vec2<f32>,
    @location(1) @interpolate(flat) len_half_px: vec2<f32>,
    @location(2) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn vs_main(in: SegmentIn) -> VsOut {
    let c0 = cam.view_proj * vec4<f32>(in.p0, 1.0);
    let c1 = cam.view_proj * vec4<f32>(in.p1, 1.0);
    // The orbit camera stays outside the unit box; clamp w anyway to stay finite.
    let n0 = c0.xyz / max(c0.w, 1e-5);
    let n1 = c1.xyz / max(c1.w, 1e-5);
    let a = (n0.xy * 0.5 + 0.5) * cam.viewport_px;
    let b = (n1.xy * 0.5 + 0.5) * cam.viewport_px;
    let d = b - a;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-4) {
        dir = d / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    let half_w = max(in.width_px, 1.0) * 0.5;
    let ext = half_w + 1.0;
    let at_end = (in.corner & 1u) == 1u;
    let along = select(-ext, len + ext, at_end);
    let across = select(-ext, ext, (in.corner & 2u) == 2u);
    let px = a + dir * along + nrm * across;
    // NDC depth is affine in screen space along the segment.
    let z = select(n0.z, n1.z, at_end) - cam.depth_bias_ndc;

    var out: VsOut;
    out.position = vec4<f32>(px / cam.viewport_px * 2.0 - 1.0, clamp(z, 0.0, 1.0), 1.0);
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
    return vec4<f32>(in.color.rgb * a, a);
}
