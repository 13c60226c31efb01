// Anti-aliased 2-D marks (discs, squares, triangles, diamonds): one instance per point, a
// 4-vertex quad (triangle strip) around it; coverage falls from 1 to 0 over 1 px at the
// mark's edge, from a signed distance to its outline (`mark_distance`). Every shape has the
// area of the disc of the point's diameter; the sizes match `vector::marker_polygon`.
// Loaded after `plot2d.wgsl`.

const SHAPE_CIRCLE: u32 = 0u;
const SHAPE_SQUARE: u32 = 1u;
const SHAPE_TRIANGLE_UP: u32 = 2u;
const SHAPE_TRIANGLE_DOWN: u32 = 3u;
const SHAPE_DIAMOND: u32 = 4u;

// Sizes relative to the disc radius r, for the disc's area: the square's half side
// (sqrt(pi) / 2), the diamond's half diagonal (sqrt(pi / 2)), the triangle's inradius
// (sqrt(pi / (3 sqrt 3))); the triangle's apex is twice the inradius from its centre.
const SQUARE_HALF: f32 = 0.88622693;
const DIAMOND_HALF: f32 = 1.25331414;
const TRIANGLE_INRADIUS: f32 = 0.77756015;
// How far any shape reaches from its centre, relative to r (the triangle's apex).
const MARK_REACH: f32 = 1.5551203;

struct PointIn {
    @builtin(vertex_index) corner: u32,
    @location(0) pos: vec2<f32>,      // data units
    @location(1) color: vec4<f32>,    // sRGB-encoded, straight alpha
    @location(2) diameter_px: f32,
    @location(3) shape: u32,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local_px: vec2<f32>,   // from the centre, y up
    @location(1) @interpolate(flat) radius_px: f32,
    @location(2) @interpolate(flat) color: vec4<f32>,
    @location(3) @interpolate(flat) shape: u32,
};

// Signed distance [px] from `p` (relative to the centre, y up) to the outline of a mark of
// disc radius `r`: negative inside. The polygons are intersections of half-planes, exact
// along their edges (all the anti-aliasing needs).
fn mark_distance(p: vec2<f32>, r: f32, shape: u32) -> f32 {
    let a = abs(p);
    switch shape {
        case SHAPE_SQUARE: {
            return max(a.x, a.y) - SQUARE_HALF * r;
        }
        case SHAPE_TRIANGLE_UP, SHAPE_TRIANGLE_DOWN: {
            // Up: the base below, its normal (0, -1); the sides' normals (±cos 30°, sin 30°).
            var q = p;
            if (shape == SHAPE_TRIANGLE_DOWN) {
                q.y = -q.y;
            }
            let side = 0.8660254 * abs(q.x) + 0.5 * q.y;
            return max(side, -q.y) - TRIANGLE_INRADIUS * r;
        }
        case SHAPE_DIAMOND: {
            return (a.x + a.y - DIAMOND_HALF * r) * 0.70710678;
        }
        default: { // SHAPE_CIRCLE and anything unknown
            return length(p) - r;
        }
    }
}

@vertex
fn vs_main(in: PointIn) -> VsOut {
    let centre_ndc = (in.pos - plot.origin) * plot.scale;
    // Points smaller than 1 px are drawn 1 px wide with proportionally less alpha.
    let r = max(in.diameter_px, 1.0) * 0.5;
    var reach = r;
    if (in.shape != SHAPE_CIRCLE) {
        reach = MARK_REACH * r;
    }
    // Room for the smooth edge: beyond a triangle's apex the edge fades over 2 px.
    let ext = reach + 1.0;
    let corner = vec2<f32>(
        select(-ext, ext, (in.corner & 1u) == 1u),
        select(-ext, ext, (in.corner & 2u) == 2u),
    );
    var out: VsOut;
    out.position = vec4<f32>(centre_ndc + corner * 2.0 / plot.viewport_px, 0.0, 1.0);
    out.local_px = corner;
    out.radius_px = r;
    out.shape = in.shape;
    var c = in.color;
    c.a = c.a * clamp(in.diameter_px * in.diameter_px, 0.0, 1.0);
    out.color = c;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let coverage = clamp(0.5 - mark_distance(in.local_px, in.radius_px, in.shape), 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    let a = in.color.a * coverage;
    return vec4<f32>(in.color.rgb * a, a); // premultiplied
}
