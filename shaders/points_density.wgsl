// Dense point clouds on any adapter, in two compute passes and one cheap draw:
// 1. `splat`: every point adds its optical depth tau = -ln(1 - alpha) to the pixel it falls
//    in, with fixed-point atomics (order independent). With up to 4 uniformly coloured
//    clouds, each cloud has its own channel (one atomic per point); with per-point colours
//    the channels are tau * r, tau * g, tau * b and tau (four atomics);
// 2. `resolve`: a kernel of the point diameter spreads the sums (each cloud's channel in the
//    shape of its marks, the sizes of `marker_shape.wgsl`; per-point colours as discs), then
//    alpha = 1 - exp(-sum tau) reproduces "over" compositing of overlapping points and the
//    colour is the tau-weighted mean; written to an rgba8 texture the size of the viewport;
// 3. points_composite.wgsl copies that texture into the scene.
// One atomic per point instead of two triangles per point is what makes 10^6 points
// interactive on a software rasteriser. Loaded after `marker_shape.wgsl` (the shapes,
// `mark_distance`).

struct Density {
    scale: vec2<f32>,     // data -> NDC: (p - origin) * scale
    origin: vec2<f32>,
    size_px: vec2<u32>,   // viewport size
    n_points: u32,
    radius_px: f32,       // disc radius of the kernel
    n_channels: u32,
    per_point: u32,       // 1: colours per point (4 channels); 0: one channel per cloud
    _pad: vec2<u32>,
    colors: array<vec4<f32>, 4>, // cloud colours (sRGB, straight alpha) when per_point = 0
    shapes: vec4<u32>,    // each cloud's mark shape (SHAPE_*) when per_point = 0
};

struct Point {
    pos: vec2<f32>,
    color: u32,           // per_point: rgba8 (sRGB, straight alpha); else the cloud index
    diameter_px: f32,
    shape: u32,           // SHAPE_* (the resolve takes each cloud's from `shapes`)
    _pad: u32,
};

@group(0) @binding(0) var<uniform> u: Density;
@group(0) @binding(1) var<storage, read> points: array<Point>;
@group(0) @binding(2) var<storage, read_write> accum: array<atomic<u32>>;
@group(0) @binding(3) var out_tex: texture_storage_2d<rgba8unorm, write>;
@group(0) @binding(4) var<storage, read> sums: array<u32>;

const FIXED: f32 = 256.0;     // fixed-point scale of the sums
const MAX_TAU: f32 = 5.5;     // alpha 0.996
const WORKGROUP: u32 = 256u;

fn optical_depth(alpha: f32, diameter_px: f32) -> f32 {
    // Sub-pixel points keep their area: alpha scales with diameter².
    let a = min(alpha * clamp(diameter_px * diameter_px, 0.0, 1.0), 0.996);
    return min(-log(1.0 - a), MAX_TAU);
}

@compute @workgroup_size(256)
fn splat(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = gid.x + gid.y * groups.x * WORKGROUP;
    if (i >= u.n_points) {
        return;
    }
    let p = points[i];
    let ndc = (p.pos - u.origin) * u.scale;
    let px = (ndc.x * 0.5 + 0.5) * f32(u.size_px.x);
    let py = (0.5 - ndc.y * 0.5) * f32(u.size_px.y);
    if (!(px >= 0.0 && py >= 0.0 && px < f32(u.size_px.x) && py < f32(u.size_px.y))) {
        return; // outside the viewport (also rejects NaN)
    }
    let base = (u32(py) * u.size_px.x + u32(px)) * u.n_channels;
    if (u.per_point == 1u) {
        let c = unpack4x8unorm(p.color);
        let tau = optical_depth(c.a, p.diameter_px) * FIXED;
        atomicAdd(&accum[base + 0u], u32(tau * c.r + 0.5));
        atomicAdd(&accum[base + 1u], u32(tau * c.g + 0.5));
        atomicAdd(&accum[base + 2u], u32(tau * c.b + 0.5));
        atomicAdd(&accum[base + 3u], u32(tau + 0.5));
    } else {
        let k = min(p.color, u.n_channels - 1u);
        let tau = optical_depth(u.colors[k].a, p.diameter_px) * FIXED;
        atomicAdd(&accum[base + k], u32(tau + 0.5));
    }
}

@compute @workgroup_size(16, 16)
fn resolve(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= u.size_px.x || gid.y >= u.size_px.y) {
        return;
    }
    let r = u.radius_px;
    // Pixels whose weight can be > 0: a disc's radius, or the farthest corner of a polygon.
    var extent = r;
    if (u.per_point == 0u) {
        for (var ch = 0u; ch < u.n_channels; ch = ch + 1u) {
            if (u.shapes[ch] != SHAPE_CIRCLE) {
                extent = MARK_REACH * r;
            }
        }
    }
    let reach = i32(ceil(extent + 1.0));
    var sum = vec4<f32>(0.0);
    for (var dy = -reach; dy <= reach; dy = dy + 1) {
        for (var dx = -reach; dx <= reach; dx = dx + 1) {
            let x = i32(gid.x) + dx;
            let y = i32(gid.y) + dy;
            if (x < 0 || y < 0 || x >= i32(u.size_px.x) || y >= i32(u.size_px.y)) {
                continue;
            }
            // This pixel lies at (-dx, -dy) from a mark at (x, y) in rows that count down:
            // (-dx, dy) with y up, as the shapes are written.
            let offset = vec2<f32>(f32(-dx), f32(dy));
            let base = (u32(y) * u.size_px.x + u32(x)) * u.n_channels;
            for (var ch = 0u; ch < u.n_channels; ch = ch + 1u) {
                var shape = SHAPE_CIRCLE;
                if (u.per_point == 0u) {
                    shape = u.shapes[ch];
                }
                let w = clamp(0.5 - mark_distance(offset, r, shape), 0.0, 1.0);
                sum[ch] = sum[ch] + w * f32(sums[base + ch]);
            }
        }
    }
    var out = vec4<f32>(0.0);
    if (u.per_point == 1u) {
        if (sum.a > 0.0) {
            out = vec4<f32>(sum.rgb / sum.a, 1.0 - exp(-sum.a / FIXED));
        }
    } else {
        var tau = 0.0;
        var rgb = vec3<f32>(0.0);
        for (var ch = 0u; ch < u.n_channels; ch = ch + 1u) {
            tau = tau + sum[ch];
            rgb = rgb + sum[ch] * u.colors[ch].rgb;
        }
        if (tau > 0.0) {
            out = vec4<f32>(rgb / tau, 1.0 - exp(-tau / FIXED));
        }
    }
    textureStore(out_tex, vec2<i32>(i32(gid.x), i32(gid.y)), out);
}
