// The camera uniform of the 3-D shaders (surface, lines over it), prepended to them at load
// (WGSL has no #include).

struct Camera {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,        // world position of the camera
    light_dir: vec4<f32>,  // direction towards the light, world space
    viewport_px: vec2<f32>,
    depth_bias_ndc: f32,
    _pad: f32,
};

@group(0) @binding(0) var<uniform> cam: Camera;
