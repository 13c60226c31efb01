// Waterfall surface: a height field in the unit box (x = frequency, y = amplitude 0..1,
// z = parameter), colour-mapped by height with viridis and lit by one directional light.
// Lighting happens in linear light; the output is sRGB-encoded for an Rgba8Unorm target.
// Shading is per vertex (the grid is about as fine as the pixels): software rasterisers
// run the fragment shader once per MSAA sample, so the fragment stage only passes colour.
// Loaded after `camera3d.wgsl`.

struct VertexIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

// Polynomial fit of matplotlib's viridis (sRGB-encoded output), t in 0..1.
fn viridis(t: f32) -> vec3<f32> {
    let c0 = vec3<f32>(0.2777273272234177, 0.005407344544966578, 0.3340998053353061);
    let c1 = vec3<f32>(0.1050930431085774, 1.404613529898575, 1.384590162594685);
    let c2 = vec3<f32>(-0.3308618287255563, 0.214847559468213, 0.09509516302823659);
    let c3 = vec3<f32>(-4.634230498983486, -5.799100973351585, -19.33244095627987);
    let c4 = vec3<f32>(6.228269936347081, 14.17993336680509, 56.69055260068105);
    let c5 = vec3<f32>(4.776384997670288, -13.74514537774601, -65.35303263337234);
    let c6 = vec3<f32>(-5.435455855934631, 4.645852612178535, 26.3124352495832);
    return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

fn shade(world: vec3<f32>, normal: vec3<f32>) -> vec3<f32> {
    let v = normalize(cam.eye.xyz - world);
    var n = normalize(normal);
    // Two-sided: light the side that faces the viewer.
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let l = normalize(cam.light_dir.xyz);
    let h = normalize(l + v);
    let diffuse = max(dot(n, l), 0.0);
    let specular = pow(max(dot(n, h), 0.0), 48.0) * 0.12;
    let base = srgb_to_linear(clamp(viridis(clamp(world.y, 0.0, 1.0)), vec3<f32>(0.0), vec3<f32>(1.0)));
    let lit = base * (0.45 + 0.7 * diffuse) + vec3<f32>(specular);
    return linear_to_srgb(clamp(lit, vec3<f32>(0.0), vec3<f32>(1.0)));
}

@vertex
fn vs_main(in: VertexIn) -> VsOut {
    var out: VsOut;
    out.position = cam.view_proj * vec4<f32>(in.pos, 1.0);
    out.color = vec4<f32>(shade(in.pos, in.normal), 1.0);
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return in.color;
}
