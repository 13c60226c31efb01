// Copies the resolved density texture (straight alpha) into the scene, premultiplied.

struct Composite {
    origin_px: vec2<f32>,   // viewport origin in the target
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> u: Composite;
@group(0) @binding(1) var density: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the viewport.
    let x = f32((vi << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vi & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(density));
    let p = clamp(vec2<i32>(floor(frag.xy - u.origin_px)), vec2<i32>(0), size - 1);
    let c = textureLoad(density, p, 0);
    if (c.a <= 0.0) {
        discard;
    }
    return vec4<f32>(c.rgb * c.a, c.a);
}
