// Uniform tessellation of a batch of matrix-spline curves, in two passes.
//
// `extend` (one invocation per control point) writes every curve's extended knot sequence: its
// knots, plus the phantom knots of pinned ends and the wrapped-around knots of closed ones, exactly
// as src/spline/curve.rs builds them on the CPU. `main` (one invocation per segment) then reads each
// segment's window straight from that sequence: segment i of a curve is
// S_i(t) = [t³ t² t 1] · M · [P_(i·step) … P_(i·step+3)]ᵀ. It forms the four coefficient vectors
// once and evaluates position and derivative by Horner's rule at its samples. Vertex numbering is
// the crate's (docs/conventions.md): vertex k of a curve lies on segment min(k / S, n − 1) at t = (k − i·S) / S, and the
// last segment also writes t = 1.
//
// Measured on lavapipe (BENCHMARKS.md): resolving the ends inside `main` cost it 8%, and loading
// the basis with a per-invocation index where one constant index would do cost 18%.

// Twin of `CurveRecord` in src/gpu/records.rs.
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
    limit: f32,         // adaptive sampling's 64·tol² for this curve (0 for uniform batches)
    conditions: u32,    // per-knot curves: where the extended conditions begin in `points`; else NO_CONDITIONS
}

// Twin of `BasisRecord` in src/gpu/records.rs.
struct BasisRecord {
    rows: mat4x4<f32>,     // column j is row j of the memo's M (the weights of t^(3−j))
    pin_start: vec4<f32>,  // phantom before K_0 = x·K_0 + y·K_1 + z·K_2; w = 1 where it exists
    pin_end: vec4<f32>,    // phantom after K_(m−1) = x·K_(m−1) + y·K_(m−2) + z·K_(m−3); w = 1 where it exists
    step: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<storage, read> knots: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read> curves: array<CurveRecord>;
@group(0) @binding(2) var<storage, read> bases: array<BasisRecord>;
@group(0) @binding(3) var<uniform> params: DispatchParams;
@group(0) @binding(4) var<storage, read_write> out: array<Vertex>;
@group(0) @binding(5) var<storage, read_write> points_out: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> points: array<vec4<f32>>;
// Twin of `Batch::search_blocks` in src/gpu/batch.rs: where a curve search may start and stop. Entry 0
// is where the points' table begins; segment block b (segments b·256 …) is at 1 + b, point block b
// at entry[0] + b, and each holds the curve of its block's first segment (point), with one entry
// past the last block.
@group(0) @binding(10) var<storage, read> blocks: array<u32>;
// Each knot's conditions, two elements a knot, parallel to `knots` (src/spline/per_knot.rs,
// `record_f32`): [i, s, a, b] with the leaving weights a, b; [c, e, 0, 0] with the arriving c, e.
// Only `extend` reads them: it lays them out beside the control points, in `points` from each
// per-knot curve's `conditions` on, so that the segment passes find them with the points and
// need no binding more (write_adaptive has all eight).
@group(0) @binding(19) var<storage, read> knot_conditions: array<vec4<f32>>;


// The samples per segment of every curve, set when the pipeline is made (0: read each curve's).
override SAMPLES: u32 = 0u;
const ENDS_PINNED: u32 = 1u;
const ENDS_CLOSED: u32 = 2u;
// Twin of `NO_CONDITIONS` in src/gpu/records.rs.
const NO_CONDITIONS: u32 = 0xffffffffu;

// The curve that owns batch segment `key` (`by_point` false) or control point `key` (true): the
// last record whose first_segment (first_point) is at most `key`. The search is confined to the
// curves of the key's block of 256, so that a groom of 100 000 short strands costs a few steps,
// not seventeen.
fn find_curve(key: u32, by_point: bool) -> u32 {
    let base = select(1u, blocks[0], by_point) + key / SEARCH_BLOCK;
    var lo = blocks[base];
    var hi = min(blocks[base + 1u] + 1u, arrayLength(&curves));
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
    // A per-knot curve's control point carries its knot's conditions (a phantom its end knot's,
    // a wrapped point its knot's), as `Curve::knot_of_point` assigns them on the CPU.
    if (c.conditions != NO_CONDITIONS) {
        let m = c.knot_count;
        var k = e;
        if (c.ends == ENDS_CLOSED) {
            k = e % m;
        } else if (c.ends == ENDS_PINNED) {
            let before = u32(bases[c.basis].pin_start.w != 0.0);
            k = min(max(e, before) - before, m - 1u);
        }
        let source = 2u * (c.first_knot + k);
        points_out[c.conditions + 2u * x] = knot_conditions[source];
        points_out[c.conditions + 2u * x + 1u] = knot_conditions[source + 1u];
    }
}

// The rows of a per-knot curve's segment whose window starts at control point `e`: Hermite's
// matrix times the weights of S(0), S(1), S'(0), S'(1) from the conditions of its inner knots
// (points e + 1 and e + 2). Twin of `rows_f32` in src/spline/per_knot.rs, operation for
// operation: each product has one rounding and every sum is written as additions, so that no
// compiler can fuse a multiply into an add here and not there (adaptive counts must agree).
fn per_knot_rows(c: CurveRecord, e: u32) -> mat4x4<f32> {
    let start = points[c.conditions + 2u * (e + 1u)];       // i, s, a, b of K1
    let end = points[c.conditions + 2u * (e + 2u)];         // i, s of K2
    let arriving = points[c.conditions + 2u * (e + 2u) + 1u]; // c, e of K2
    let p0 = vec4<f32>(start.x * (1.0 - start.y), 1.0 - start.x, start.x * start.y, 0.0);
    let p1 = vec4<f32>(0.0, end.x * (1.0 - end.y), 1.0 - end.x, end.x * end.y);
    let v0 = vec4<f32>(-start.z, start.z - start.w, start.w, 0.0);
    let v1 = vec4<f32>(0.0, -arriving.x, arriving.x - arriving.y, arriving.y);
    let down = p0 - p1;
    let up = p1 - p0;
    // t³: 2(P0 − P1) + V0 + V1; t²: 3(P1 − P0) − 2V0 − V1; t: V0; 1: P0.
    return mat4x4<f32>(((down + down) + v0) + v1, (((up + up) + up) - (v0 + v0)) - v1, v0, p0);
}

// The curve record and basis of batch segment `g`, with a constant index where the batch has
// one curve or one basis, so that the compiler loads a record shared by all invocations once
// instead of once per invocation (a groom, a plot and a benchmark are one basis).
struct Segment {
    c: CurveRecord,
    index: u32,  // the curve's index in the batch
    rows: mat4x4<f32>,
    step: u32,
}

fn segment_of(g: u32) -> Segment {
    var out: Segment;
    if (arrayLength(&curves) == 1u) {
        out.index = 0u;
    } else {
        out.index = find_curve(g, false);
    }
    out.c = curves[out.index];
    if (arrayLength(&bases) == 1u) {
        out.rows = bases[0].rows;
        out.step = bases[0].step;
    } else {
        out.rows = bases[out.c.basis].rows;
        out.step = bases[out.c.basis].step;
    }
    // Knots with their own conditions: this segment's own matrix, from its two inner knots'.
    if (out.c.conditions != NO_CONDITIONS) {
        out.rows = per_knot_rows(out.c, out.c.first_point + g - out.c.first_segment);
        out.step = 1u;
    }
    return out;
}

// Writes segment `i` of curve `c` sampled `s` times at output index `first` (and its t = 1 if it
// is the curve's last segment).
fn write_segment(c: CurveRecord, rows: mat4x4<f32>, step: u32, i: u32, s: u32, first: u32) {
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
    let inv_s = 1.0 / f32(s);
    let inv_n = 1.0 / f32(c.segments);
    let fi = f32(i);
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

// Pass 2 of uniform sampling: the vertices, one segment per invocation.
@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let local = id.x + id.y * params.row_pitch;
    if (local >= params.segment_count) {
        return;
    }
    let g = params.first_segment + local;
    let seg = segment_of(g);
    let i = g - seg.c.first_segment;
    let s = select(seg.c.samples, SAMPLES, SAMPLES != 0u);
    write_segment(seg.c, seg.rows, seg.step, i, s, seg.c.first_vertex + i * s - params.window_vertex);
}

// Adaptive sampling (src/spline/flatten.rs, whose `segment_count` is the CPU twin of `count_for`
// and of the arithmetic in `count`): a count per segment, their exclusive prefix sum
// (shaders/scan.wgsl), the vertices at those offsets, and then what an app needs to draw them
// without reading anything back: indirect draw arguments, strip indices and a status record.
//
// Every target buffer has a fixed capacity. A curve whose vertices would end past it is not
// written at all (nor drawn): the curves that fit are a prefix of the batch, since the offsets
// grow, and the status says how many vertices the whole batch needed, so that an app can grow the
// buffers and run again. Nothing is ever truncated silently.

// Twin of `AdaptiveParams` in src/gpu/records.rs.
struct AdaptiveParams {
    max_samples: u32,    // the limit on a segment's count (each curve's tolerance is in its record)
    capacity: u32,       // vertices every target buffer holds
    window_stride: u32,  // a segment is written by the window whose start is the last multiple of this at or before it
    flags: u32,          // bit 0: write the strip indices
}

@group(0) @binding(7) var<storage, read_write> seg_counts: array<u32>;
@group(0) @binding(8) var<storage, read_write> spans: array<u32>;  // vertex spans, then their offsets
@group(0) @binding(9) var<uniform> adaptive: AdaptiveParams;
@group(0) @binding(11) var<storage, read_write> strip_indices: array<u32>;
@group(0) @binding(12) var<storage, read_write> curve_draws: array<DrawArgs>;
@group(0) @binding(13) var<storage, read_write> batch_draw: DrawArgs;
@group(0) @binding(14) var<storage, read_write> batch_strips: DrawIndexedArgs;
@group(0) @binding(15) var<storage, read_write> status: AdaptiveStatus;

// Twin of `WindowPlanParams` in src/gpu/records.rs.
struct WindowPlanParams {
    segments: u32,  // the batch's segments
    windows: u32,   // write windows
    stride: u32,    // vertices between the windows' starts (AdaptiveParams::window_stride)
    per_row: u32,   // the most workgroups a dispatch has in one dimension
}

// Per write window, the run of segments whose offsets start in it and its workgroup grid, written
// by `plan_adaptive_windows` on the GPU from the scanned offsets (so that no window's dispatch
// runs over the whole batch, and nothing is read back). At 20 and 21: shared.wgsl holds 16 and 17.
@group(0) @binding(20) var<storage, read_write> windows: array<DispatchParams>;
@group(0) @binding(21) var<storage, read_write> window_groups: array<u32>;  // x, y, z per window
@group(0) @binding(18) var<uniform> plan: WindowPlanParams;

fn fits(q: f32, limit: f32, n: u32) -> bool {
    let m = f32(n);
    return q <= limit * (m * m) * (m * m);
}

// The smallest n in 1..=max_samples with q ≤ limit·n⁴ (max_samples where there is none).
fn count_for(q: f32, limit: f32) -> u32 {
    let top = adaptive.max_samples;
    // q != q is NaN; WGSL has no isNan.
    if (q != q || q > 3.4028235e38 || !(limit > 0.0) || !fits(q, limit, top)) {
        return top;
    }
    // An estimate from roots, then exact steps: the roots may round either way.
    var n = clamp(u32(ceil(sqrt(sqrt(q / limit)))), 1u, top);
    while (n < top && !fits(q, limit, n)) {
        n += 1u;
    }
    while (n > 1u && fits(q, limit, n - 1u)) {
        n -= 1u;
    }
    return n;
}

fn length_squared(v: vec4<f32>) -> f32 {
    return (v.x * v.x + v.y * v.y) + v.z * v.z;
}

// Adaptive pass 1: each segment's sample count, and its vertex span (+1 for a curve's last).
@compute @workgroup_size(256)
fn count(@builtin(global_invocation_id) id: vec3<u32>) {
    let local = id.x + id.y * params.row_pitch;
    if (local >= params.segment_count) {
        return;
    }
    let g = params.first_segment + local;
    let seg = segment_of(g);
    let i = g - seg.c.first_segment;
    let e = seg.c.first_point + i * seg.step;
    let p0 = points[e];
    let p1 = points[e + 1u];
    let p2 = points[e + 2u];
    let p3 = points[e + 3u];
    // Written out in the order src/spline/flatten.rs uses, so that both round alike.
    let r3 = seg.rows[0];
    let r2 = seg.rows[1];
    let a3 = ((p0 * r3.x + p1 * r3.y) + p2 * r3.z) + p3 * r3.w;
    let a2 = ((p0 * r2.x + p1 * r2.y) + p2 * r2.z) + p3 * r2.w;
    let d0 = a2 * 2.0;  // S''(0)
    let d1 = a3 * 6.0 + d0;  // S''(1)
    let n = count_for(max(length_squared(d0), length_squared(d1)), seg.c.limit);
    seg_counts[g] = n;
    spans[g] = n + u32(i + 1u == seg.c.segments);
}

// The offset after the last vertex of curve `c`: where the next curve's vertices begin.
fn curve_end(c: CurveRecord) -> u32 {
    return spans[c.first_segment + c.segments];
}

// The first of segments 0 … plan.segments whose offset is at least `v` (offsets never decrease):
// plan.segments where none is.
fn first_at(v: u32) -> u32 {
    var lo = 0u;
    var hi = plan.segments;
    while (lo < hi) {
        let mid = lo + (hi - lo) / 2u;
        if (spans[mid] < v) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return lo;
}

// Adaptive pass 3a, one invocation per write window: the segments that start in it (window k
// starts at vertex k·stride), found by binary search over the offsets, as its dispatch record and
// indirect workgroup grid. Segments past the last window are past the buffers: in no window.
@compute @workgroup_size(64)
fn plan_adaptive_windows(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if (k >= plan.windows) {
        return;
    }
    let start = k * plan.stride;  // at most the capacity: windows = ⌈capacity / stride⌉
    let next = select(start + plan.stride, 0xffffffffu, start > 0xffffffffu - plan.stride);
    let first = first_at(start);
    let count = first_at(next) - first;
    let groups = (count + 255u) / 256u;  // write_adaptive's @workgroup_size
    let x = min(groups, plan.per_row);
    let y = select(1u, (groups + x - 1u) / x, x > 0u);
    windows[k] = DispatchParams(first, count, start, x * 256u);
    window_groups[3u * k] = x;
    window_groups[3u * k + 1u] = y;
    window_groups[3u * k + 2u] = 1u;
}

// Adaptive pass 3b: the vertices, at the scanned offsets. One indirect dispatch per write window
// (params.window_vertex is its start), over the segments that start in it (windows[k], planned
// on the GPU); the window binds at least the longest segment past the stride, so a segment that
// starts in it ends in it.
@compute @workgroup_size(256)
fn write_adaptive(@builtin(global_invocation_id) id: vec3<u32>) {
    let w = windows[params.window_vertex / adaptive.window_stride];
    let local = id.x + id.y * w.row_pitch;
    if (local >= w.segment_count) {
        return;
    }
    let g = w.first_segment + local;
    let offset = spans[g];
    if (offset < params.window_vertex || offset - params.window_vertex >= adaptive.window_stride) {
        return;
    }
    let seg = segment_of(g);
    // A curve that would end past the buffers is not written at all (the status reports it).
    let end = curve_end(seg.c);
    if (end > adaptive.capacity) {
        return;
    }
    let i = g - seg.c.first_segment;
    let last = i + 1u == seg.c.segments;
    // The count from the offsets (spans were count + 1 for a curve's last segment): the pass
    // then needs no binding of the counts, and stays within eight storage buffers.
    let count = spans[g + 1u] - offset - u32(last);
    write_segment(seg.c, seg.rows, seg.step, i, count, offset - params.window_vertex);
    if ((adaptive.flags & 1u) != 0u) {
        // Curve c's vertex v is index v + c: the c restarts of the curves before it come first.
        let span = count + u32(last);
        for (var j = 0u; j < span; j++) {
            strip_indices[offset + j + seg.index] = offset + j;
        }
        if (last) {
            strip_indices[end + seg.index] = RESTART;
        }
    }
}

// Adaptive pass 4, one invocation per curve: its indirect draw, and for the last curve that fits
// (or curve 0 where none does) the whole batch's draws and the status.
@compute @workgroup_size(256)
fn finish_adaptive(@builtin(global_invocation_id) id: vec3<u32>) {
    let c = id.x + id.y * params.row_pitch;
    let curve_count = arrayLength(&curves);
    if (c >= params.segment_count || c >= curve_count) {
        return;
    }
    let record = curves[c];
    let first = spans[record.first_segment];
    let end = curve_end(record);
    let capacity = adaptive.capacity;
    let fit = end <= capacity;
    curve_draws[c] = DrawArgs(select(0u, end - first, fit), 1u, first, 0u);
    let next_fits = c + 1u < curve_count && curve_end(curves[c + 1u]) <= capacity;
    // Exactly one invocation writes the batch's records: the last curve that fits, or curve 0
    // where none does.
    if ((fit && !next_fits) || (c == 0u && !fit)) {
        let drawn = select(0u, c + 1u, fit);
        let vertices = select(0u, end, fit);
        let total = curve_end(curves[curve_count - 1u]);
        batch_draw = DrawArgs(vertices, 1u, 0u, 0u);
        batch_strips = DrawIndexedArgs(select(0u, vertices + drawn, fit), 1u, 0u, 0, 0u);
        status.needed = total;
        status.capacity = capacity;
        status.overflow = u32(total > capacity);
        status.drawn_curves = drawn;
        status.drawn_vertices = vertices;
        status.curves = curve_count;
        status.generation = status.generation + 1u;
    }
}
