// The plot uniform of the 2-D layers (lines, points, gear bodies), prepended to their shaders
// at load (WGSL has no #include); it mirrors `PlotUniform` in the render crate.

struct Plot {
    // data -> NDC of the viewport: ndc = (p - origin) * scale, origin being the data point at
    // the viewport centre. Subtracting first keeps f32 precision when zoomed far from the data
    // origin.
    scale: vec2<f32>,
    origin: vec2<f32>,
    viewport_px: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> plot: Plot;
