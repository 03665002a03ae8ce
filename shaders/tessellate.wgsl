// Uniform tessellation of a batch of matrix-spline curves: one invocation per segment.
//
// Segment i of a curve is S_i(t) = [t³ t² t 1] · M · [K_(i·step) … K_(i·step+3)]ᵀ over the curve's
// extended knot sequence (phantom knots for pinned ends, wrap-around for closed ones: src/curve.rs).
// Each invocation forms the four coefficient vectors of its segment once and evaluates position and
// derivative by Horner's rule at its samples. Vertex numbering is DESIGN.md's: vertex k of a curve
// lies on segment min(k / S, n − 1) at t = (k − i·S) / S; the last segment also writes t = 1.

// Twin of `Vertex` in src/vertex.rs.
struct Vertex {
    position: vec4<f32>,  // S(t): x, y, z, width
    tangent: vec4<f32>,   // S'(t) in x, y, z; w = (i + t) / n
}

// Twin of `CurveRecord` in src/batch.rs.
struct CurveRecord {
    first_knot: u32,
    knot_count: u32,
    basis: u32,
    ends: u32,          // 0 open, 1 pinned, 2 closed
    first_vertex: u32,  // index of the curve's vertex 0 in the whole output
    samples: u32,       // S
    segments: u32,      // n
    first_segment: u32, // index of the curve's segment 0 in the batch
}

// Twin of `BasisRecord` in src/batch.rs.
struct BasisRecord {
    rows: mat4x4<f32>,     // column j is row j of the memo's M (the weights of t^(3−j))
    pin_start: vec4<f32>,  // phantom before K_0 = x·K_0 + y·K_1 + z·K_2; w = 1 where it exists
    pin_end: vec4<f32>,    // phantom after K_(m−1) = x·K_(m−1) + y·K_(m−2) + z·K_(m−3); w = 1 where it exists
    step: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// Twin of `DispatchParams` in src/batch.rs: one dispatch covers a run of segments whose vertices lie
// in the window of the output that is bound.
struct DispatchParams {
    first_segment: u32,  // batch segment of invocation 0
    segment_count: u32,
    window_vertex: u32,  // output vertex index of the bound window's element 0
    row_pitch: u32,      // invocations per row of a 2D dispatch
}

@group(0) @binding(0) var<storage, read> knots: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read> curves: array<CurveRecord>;
@group(0) @binding(2) var<storage, read> bases: array<BasisRecord>;
@group(0) @binding(3) var<uniform> params: DispatchParams;
@group(0) @binding(4) var<storage, read_write> out: array<Vertex>;

const ENDS_PINNED: u32 = 1u;
const ENDS_CLOSED: u32 = 2u;

// The curve that owns batch segment `g`: the last record whose first_segment ≤ g.
fn find_curve(g: u32) -> u32 {
    var lo = 0u;
    var hi = arrayLength(&curves);
    while (hi - lo > 1u) {
        let mid = (lo + hi) / 2u;
        if (curves[mid].first_segment <= g) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

// Knot e of the curve's extended (open-equivalent) sequence.
fn extended_knot(c: CurveRecord, b: BasisRecord, e: u32) -> vec4<f32> {
    let m = c.knot_count;
    let k0 = c.first_knot;
    if (c.ends == ENDS_CLOSED) {
        return knots[k0 + e % m];
    }
    if (c.ends == ENDS_PINNED) {
        let before = u32(b.pin_start.w != 0.0);
        if (before == 1u && e == 0u) {
            let w = b.pin_start;
            return w.x * knots[k0] + w.y * knots[k0 + 1u] + w.z * knots[k0 + min(2u, m - 1u)];
        }
        let r = e - before;
        if (r == m) {
            let w = b.pin_end;
            let last = k0 + m - 1u;
            return w.x * knots[last] + w.y * knots[last - 1u] + w.z * knots[last - min(2u, m - 1u)];
        }
        return knots[k0 + r];
    }
    return knots[k0 + e];
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let local = id.x + id.y * params.row_pitch;
    if (local >= params.segment_count) {
        return;
    }
    let g = params.first_segment + local;
    let c = curves[find_curve(g)];
    let b = bases[c.basis];
    let i = g - c.first_segment;

    // The window's knots as the columns of a matrix, so that K · (row j of M) is coefficient j.
    let e = i * b.step;
    let k = mat4x4<f32>(
        extended_knot(c, b, e),
        extended_knot(c, b, e + 1u),
        extended_knot(c, b, e + 2u),
        extended_knot(c, b, e + 3u),
    );
    let a3 = k * b.rows[0];
    let a2 = k * b.rows[1];
    let a1 = k * b.rows[2];
    let a0 = k * b.rows[3];

    let s = c.samples;
    // Divisions, not reciprocals, so that t and u are exactly 1 at the curve's end.
    let fs = f32(s);
    let total = f32(c.segments * s);
    let first = c.first_vertex + i * s - params.window_vertex;
    // The last segment also writes t = 1, the curve's final vertex.
    let count = s + u32(i + 1u == c.segments);
    for (var j = 0u; j < count; j++) {
        let t = f32(j) / fs;
        let p = ((a3 * t + a2) * t + a1) * t + a0;
        let d = (3.0 * a3 * t + 2.0 * a2) * t + a1;
        let u = f32(i * s + j) / total;
        out[first + j] = Vertex(p, vec4<f32>(d.xyz, u));
    }
}
