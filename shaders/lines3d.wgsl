// Anti-aliased thick 3-D polylines drawn over the waterfall surface: each segment is
// projected and drawn as a capsule (`capsule.wgsl`, round caps as the 2-D lines), depth-tested
// with a small bias towards the camera so lines lying on the surface stay visible. Loaded
// after `camera3d.wgsl` and `capsule.wgsl`.

struct SegmentIn {
    @builtin(vertex_index) corner: u32,
    @location(0) p0: vec3<f32>,
    @location(1) p1: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) width_px: f32,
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
    let depth = vec2<f32>(n0.z - cam.depth_bias_ndc, n1.z - cam.depth_bias_ndc);
    return capsule_vertex(a, b, depth, in.corner, in.width_px, in.color, cam.viewport_px);
}
