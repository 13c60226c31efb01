// The 2-D marker shapes (discs, squares, triangles, diamonds) shared by `points2d.wgsl` and
// `points_density.wgsl` (prepended to them at load; WGSL has no #include). Every shape has the
// area of the disc of the point's diameter; the sizes match `vector::marker_polygon`.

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
