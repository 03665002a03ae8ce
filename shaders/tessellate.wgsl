// Uniform tessellation of a batch of matrix-spline curves, in two passes.
//
// `extend` (one invocation per control point) writes every curve's extended knot sequence: its
// knots, plus the phantom knots of pinned ends and the wrapped-around knots of closed ones, exactly
// as src/curve.rs builds them on the CPU. `main` (one invocation per segment) then reads each
// segment's window straight from that sequence: segment i of a curve is
// S_i(t) = [t³ t² t 1] · M · [P_(i·step) … P_(i·step+3)]ᵀ. It forms the four coefficient vectors
// once and evaluates position and derivative by Horner's rule at its samples. Vertex numbering is
// DESIGN.md's: vertex k of a curve lies on segment min(k / S, n − 1) at t = (k − i·S) / S, and the
// last segment also writes t = 1.
//
// Measured on lavapipe (BENCHMARKS.md): resolving the ends inside `main` cost it 8%, and loading
// the basis with a per-invocation index where one constant index would do cost 18%.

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
    first_point: u32,   // index of the curve's first control point in the extended sequence
    point_count: u32,   // its control points: (n − 1)·step + 4
    _pad0: u32,
    _pad1: u32,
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
@group(0) @binding(5) var<storage, read_write> points_out: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> points: array<vec4<f32>>;

// The samples per segment of every curve, set when the pipeline is made (0: read each curve's).
override SAMPLES: u32 = 0u;
const ENDS_PINNED: u32 = 1u;
const ENDS_CLOSED: u32 = 2u;

// The curve that owns batch segment `key` (`by_point` false) or control point `key` (true): the
// last record whose first_segment (first_point) is at most `key`.
fn find_curve(key: u32, by_point: bool) -> u32 {
    var lo = 0u;
    var hi = arrayLength(&curves);
    while (hi - lo > 1u) {
        let mid = (lo + hi) / 2u;
        let start = select(curves[mid].first_segment, curves[mid].first_point, by_point);
        if (start <= key) {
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

// Pass 1: the extended knot sequences. `params.segment_count` is the number of control points here.
@compute @workgroup_size(64)
fn extend(@builtin(global_invocation_id) id: vec3<u32>) {
    let x = id.x + id.y * params.row_pitch;
    if (x >= params.segment_count) {
        return;
    }
    var c: CurveRecord;
    if (arrayLength(&curves) == 1u) {
        c = curves[0];
    } else {
        c = curves[find_curve(x, true)];
    }
    let e = x - c.first_point;
    // Open curves and closed ones are copies; only pinned ends need the basis's phantom rule.
    if (c.ends == ENDS_CLOSED) {
        points_out[x] = knots[c.first_knot + e % c.knot_count];
    } else if (c.ends == ENDS_PINNED) {
        points_out[x] = extended_knot(c, bases[c.basis], e);
    } else {
        points_out[x] = knots[c.first_knot + e];
    }
}

// Pass 2: the vertices, one segment per invocation.
@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let local = id.x + id.y * params.row_pitch;
    if (local >= params.segment_count) {
        return;
    }
    let g = params.first_segment + local;
    // A constant index lets the compiler load a record shared by all invocations once instead of
    // once per invocation: batches of one curve, or of one basis (a groom, a plot), take that path.
    var c: CurveRecord;
    if (arrayLength(&curves) == 1u) {
        c = curves[0];
    } else {
        c = curves[find_curve(g, false)];
    }
    var rows: mat4x4<f32>;
    var step: u32;
    if (arrayLength(&bases) == 1u) {
        rows = bases[0].rows;
        step = bases[0].step;
    } else {
        rows = bases[c.basis].rows;
        step = bases[c.basis].step;
    }
    let i = g - c.first_segment;

    // The window as the columns of a matrix, so that P · (row j of M) is coefficient j.
    let e = c.first_point + i * step;
    let k = mat4x4<f32>(points[e], points[e + 1u], points[e + 2u], points[e + 3u]);
    let a3 = k * rows[0];
    let a2 = k * rows[1];
    let a1 = k * rows[2];
    let a0 = k * rows[3];
    // Derivative coefficients and reciprocals once per segment; the loop only multiplies and adds.
    let b3 = 3.0 * a3;
    let b2 = 2.0 * a2;
    let s = select(c.samples, SAMPLES, SAMPLES != 0u);
    let inv_s = 1.0 / f32(s);
    let inv_n = 1.0 / f32(c.segments);
    let fi = f32(i);
    let first = c.first_vertex + i * s - params.window_vertex;
    for (var j = 0u; j < s; j++) {
        let t = f32(j) * inv_s;
        let p = ((a3 * t + a2) * t + a1) * t + a0;
        let d = (b3 * t + b2) * t + a1;
        out[first + j] = Vertex(p, vec4<f32>(d.xyz, (fi + t) * inv_n));
    }
    // The last segment also writes t = 1, the curve's final vertex, exactly.
    if (i + 1u == c.segments) {
        out[first + s] = Vertex(a3 + a2 + a1 + a0, vec4<f32>((b3 + b2 + a1).xyz, 1.0));
    }
}
