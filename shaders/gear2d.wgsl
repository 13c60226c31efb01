// Filled gear bodies: a mesh in the gear's own frame (metres), placed by a per-gear instance
// (centre, rotation) and mapped data -> NDC like the other 2-D layers. Edges are smoothed by
// MSAA; the outline is drawn on top by the line renderer. Loaded after `plot2d.wgsl`.

struct VertexIn {
    @location(0) local_m: vec2<f32>,
    @location(1) centre_m: vec2<f32>,
    @location(2) cos_sin: vec2<f32>,
    @location(3) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn vs_main(in: VertexIn) -> VsOut {
    let c = in.cos_sin.x;
    let s = in.cos_sin.y;
    let world = in.centre_m + vec2<f32>(c * in.local_m.x - s * in.local_m.y, s * in.local_m.x + c * in.local_m.y);
    var out: VsOut;
    out.position = vec4<f32>((world - plot.origin) * plot.scale, 0.0, 1.0);
    out.color = in.color;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color.rgb * in.color.a, in.color.a);
}
