// Thick anti-aliased segments shared by the 2-D and 3-D line shaders (prepended to them at
// load; WGSL has no #include): each segment, once in screen space, is a quad of 4 vertices
// (triangle strip) whose fragments evaluate the distance to the segment (a capsule, so joints
// and ends are round) and turn it into a 1-px smooth coverage edge.

struct VsOut {
    @builtin(position) position: vec4<f32>,
    // position relative to the segment's start in pixels: x along the segment, y across it
    @location(0) local_px: vec2<f32>,
    // segment length and half width in pixels
    @location(1) @interpolate(flat) len_half_px: vec2<f32>,
    @location(2) @interpolate(flat) color: vec4<f32>,
};

// Vertex `corner` of the quad around the segment from `a` to `b` (pixels of a viewport of
// `viewport_px`); `depth` holds the NDC depth at a and at b (NDC depth is affine in screen
// space along the segment).
fn capsule_vertex(
    a: vec2<f32>,
    b: vec2<f32>,
    depth: vec2<f32>,
    corner: u32,
    width_px: f32,
    color: vec4<f32>,
    viewport_px: vec2<f32>
) -> VsOut {
    let d = b - a;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-4) {
        dir = d / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    // Lines thinner than 1 px are drawn 1 px wide with proportionally less alpha.
    let half_w = max(width_px, 1.0) * 0.5;
    let ext = half_w + 1.0; // room for the smooth edge
    let at_end = (corner & 1u) == 1u;
    let along = select(-ext, len + ext, at_end);
    let across = select(-ext, ext, (corner & 2u) == 2u);
    let px = a + dir * along + nrm * across;
    let z = select(depth.x, depth.y, at_end);

    var out: VsOut;
    out.position = vec4<f32>(px / viewport_px * 2.0 - 1.0, clamp(z, 0.0, 1.0), 1.0);
    out.local_px = vec2<f32>(along, across);
    out.len_half_px = vec2<f32>(len, half_w);
    var c = color;
    c.a = c.a * clamp(width_px, 0.0, 1.0);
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
