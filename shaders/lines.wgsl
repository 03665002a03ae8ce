// Anti-aliased, optionally dashed lines through tessellated curves, in two steps.
//
// `prep` (compute, one invocation per curve) maps the curve's vertices to pixels, drops vertices
// closer than a quarter pixel to the previous kept one, links each kept vertex to its kept
// neighbours and accumulates arc length in pixels, so dashes have equal length wherever the curve
// is fast or slow. Where the curve's vertices are is read from its draw, as the tessellation
// wrote it this run: an adaptive run moves them whenever the knots move. Invocation 0 also writes
// the line draw's instance count (overlays and this run's vertices), so nothing past them, left
// from a run that made more, is drawn.
//
// `vs_line`/`fs_line` draw one quad per kept vertex: the capsule from it to its next kept vertex.
// A pixel is drawn only by the segment nearest to it among its neighbours, so consecutive
// capsules never blend twice where they overlap, and joins come out round. Coverage is the exact
// distance to the segment: 1 inside the line, falling to 0 over one pixel at its edge.
//
// Each joint's tie is decided once: both pieces of a joint call `first_owns` with the same
// arguments in the same order, on the same pixel position (snapped, see `SNAP`), so they get the
// same answer bit for bit and exactly one of them keeps the pixel. Deciding it in each piece's own
// terms let rounding drop a pixel from both (pinholes at the outside of thick bends) or keep it in
// both (blended twice).

// Twin of `LineVertex` in src/render/records.rs.
struct LineVertex {
    pos: vec2<f32>,  // pixels, origin at the top left, y down
    s: f32,          // arc length from the start of the curve, pixels
    style: u32,
    prev: u32,       // previous kept vertex, or NONE
    next: u32,       // next kept vertex, or NONE (also for dropped vertices)
    _pad0: u32,
    _pad1: u32,
}

// Twin of `PrepCurve` in src/render/records.rs.
struct PrepCurve {
    curve: u32,         // the curve's draw in `curve_draws`
    style: u32,
    line_base: u32,     // the line vertex of tessellated vertex 0 (after the overlays)
    _pad: u32,
    transform: vec4<f32>, // pixel = (x·t.x + t.z, y·t.y + t.w)
}


// Twin of `StyleRecord` in src/render/records.rs.
struct Style {
    colour: vec4<f32>,  // straight (not premultiplied) RGBA
    dash: vec4<f32>,    // on, off, on, off lengths in pixels; dash.x = 0 is solid
    width: f32,         // pixels
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

const NONE: u32 = 0xffffffffu;

// `LineOut::links`: which neighbours the piece has (from the vertex links, not from positions, so
// that the two pieces of a joint agree that it is one).
const HAS_BEFORE: u32 = 1u;
const HAS_AFTER: u32 = 2u;

// The grid, per pixel, that fragment positions are snapped to. The interpolated position of one
// pixel differs by rounding (about 1e-4 px) between the quads that cover it; snapped, it is the
// same number in each. Pixel centres of a picture drawn 1:1 at a whole-pixel offset lie on the
// grid, so nothing moves there; elsewhere a position moves by at most 1/128 px.
const SNAP: f32 = 64.0;

@group(0) @binding(1) var<storage, read> prep_curves: array<PrepCurve>;
@group(0) @binding(2) var<storage, read_write> prep_out: array<LineVertex>;
@group(0) @binding(5) var<storage, read> curve_draws: array<DrawArgs>;  // the tessellation's, per curve
@group(0) @binding(6) var<storage, read> all_draw: DrawArgs;            // the tessellation's, every vertex
@group(0) @binding(7) var<storage, read_write> line_draw: DrawArgs;     // the line draw's
// (`DrawArgs`, a `DrawIndirectArgs`, is shared.wgsl's.)

@compute @workgroup_size(64)
fn prep(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x == 0u) {
        // The curves' vertices are the first `all_draw.vertex_count` (the drawn curves are a
        // prefix of the batch, contiguous from vertex 0), after the overlays.
        line_draw = DrawArgs(6u, prep_curves[0].line_base + all_draw.vertex_count, 0u, 0u);
    }
    if (id.x >= arrayLength(&prep_curves)) {
        return;
    }
    let c = prep_curves[id.x];
    let d = curve_draws[c.curve];
    var last = NONE;
    var last_pos = vec2<f32>(0.0);
    var s = 0.0;
    for (var k = 0u; k < d.vertex_count; k++) {
        let p = tessellated[d.first_vertex + k].position.xy * c.transform.xy + c.transform.zw;
        let o = c.line_base + d.first_vertex + k;
        let is_last = k + 1u == d.vertex_count;
        if (last != NONE && distance(p, last_pos) < 0.25 && !is_last) {
            prep_out[o] = LineVertex(p, s, c.style, NONE, NONE, 0u, 0u);
            continue;
        }
        if (last != NONE) {
            s += distance(p, last_pos);
            prep_out[last].next = o;
        }
        prep_out[o] = LineVertex(p, s, c.style, last, NONE, 0u, 0u);
        last = o;
        last_pos = p;
    }
}

// The draw's bindings are numbered after prep's, so that the two entry points can share the file.
@group(0) @binding(3) var<storage, read> lines: array<LineVertex>;
@group(0) @binding(4) var<storage, read> styles: array<Style>;

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) pixel: vec2<f32>,
    @location(1) @interpolate(flat) a: vec2<f32>,
    @location(2) @interpolate(flat) b: vec2<f32>,
    @location(3) @interpolate(flat) before: vec2<f32>,  // the previous kept vertex (= a at a start)
    @location(4) @interpolate(flat) after: vec2<f32>,   // the vertex after b (= b at an end)
    @location(5) @interpolate(flat) s_a: f32,
    @location(6) @interpolate(flat) style: u32,
    @location(7) @interpolate(flat) links: u32,  // HAS_BEFORE | HAS_AFTER
}

fn to_clip(p: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(p.x / canvas.size.x * 2.0 - 1.0, 1.0 - p.y / canvas.size.y * 2.0, 0.0, 1.0);
}

@vertex
fn vs_line(@builtin(vertex_index) corner: u32, @builtin(instance_index) k: u32) -> LineOut {
    var out: LineOut;
    let v = lines[k];
    if (v.next == NONE) {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);  // no segment starts here: outside the view
        return out;
    }
    let w = lines[v.next];
    let st = styles[v.style];
    let a = v.pos;
    let b = w.pos;
    // The capsule's bounding quad, with room for the anti-aliased edge and MSAA samples.
    let r = 0.5 * st.width + 1.5;
    let len = distance(a, b);
    let dir = select(vec2<f32>(1.0, 0.0), (b - a) / len, len > 1e-6);
    let normal = vec2<f32>(-dir.y, dir.x);
    // Two triangles: corners (0,0) (1,0) (0,1) and (0,1) (1,0) (1,1) in (along, across).
    var alongs = array<f32, 6>(0.0, 1.0, 0.0, 0.0, 1.0, 1.0);
    var acrosses = array<f32, 6>(-1.0, -1.0, 1.0, 1.0, -1.0, 1.0);
    let along = alongs[corner];
    let across = acrosses[corner];
    let p = select(a - dir * r, b + dir * r, along > 0.5) + normal * (across * r);
    out.clip = to_clip(p);
    out.pixel = p;
    out.a = a;
    out.b = b;
    out.before = a;
    out.links = 0u;
    if (v.prev != NONE) {
        out.before = lines[v.prev].pos;
        out.links |= HAS_BEFORE;
    }
    out.after = b;
    if (w.next != NONE) {
        out.after = lines[w.next].pos;
        out.links |= HAS_AFTER;
    }
    out.s_a = v.s;
    out.style = v.style;
    return out;
}

// Distance from p to the segment ab, and the parameter of the nearest point.
fn segment_distance(p: vec2<f32>, a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let ab = b - a;
    let l2 = dot(ab, ab);
    let t = select(0.0, clamp(dot(p - a, ab) / l2, 0.0, 1.0), l2 > 1e-12);
    return vec2<f32>(distance(p, a + t * ab), t);
}

// v / |v|, or 0 for a vector too short to have a direction.
fn unit(v: vec2<f32>) -> vec2<f32> {
    let l = length(v);
    return select(vec2<f32>(0.0), v / l, l > 1e-6);
}

// Whether the piece a→b, rather than the piece b→c after it, draws the pixel p near their joint b:
// the nearer one, ties to the later. Both pieces call this with the same arguments in the same
// order, so their answers are the same bit for bit.
fn first_owns(p: vec2<f32>, a: vec2<f32>, b: vec2<f32>, c: vec2<f32>) -> bool {
    let first = segment_distance(p, a, b);
    let second = segment_distance(p, b, c);
    if (first.y >= 1.0 && second.y <= 0.0) {
        // Past the joint on the outside of the bend both nearest points are b, and the distances
        // are equal but for rounding: the bisector of the bend splits that wedge instead, the
        // same line that divides the pixels inside the bend.
        return dot(p - b, unit(b - a) + unit(c - b)) < 0.0;
    }
    return first.x < second.x;
}

// How far inside the nearest dash s is (negative outside), for the pattern on, off, on, off.
fn dash_depth(s: f32, d: vec4<f32>) -> f32 {
    let period = d.x + d.y + d.z + d.w;
    let m = s - floor(s / period) * period;
    var best = -1e9;
    // The two dashes of this period and the first of the next and the second of the previous.
    var starts = array<f32, 4>(0.0, d.x + d.y, period, d.x + d.y - period);
    var ends = array<f32, 4>(d.x, d.x + d.y + d.z, period + d.x, d.x + d.y + d.z - period);
    for (var i = 0u; i < 4u; i++) {
        if (ends[i] > starts[i]) {
            best = max(best, min(m - starts[i], ends[i] - m));
        }
    }
    return best;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    let st = styles[in.style];
    // The same position in every piece that covers this pixel.
    let p = round(in.pixel * SNAP) / SNAP;
    let own = segment_distance(p, in.a, in.b);
    // Leave the pixel to a neighbouring piece that owns it, decided as that piece decides it.
    if ((in.links & HAS_AFTER) != 0u && !first_owns(p, in.a, in.b, in.after)) {
        discard;
    }
    if ((in.links & HAS_BEFORE) != 0u && first_owns(p, in.before, in.a, in.b)) {
        discard;
    }
    var coverage = clamp(0.5 * st.width + 0.5 - own.x, 0.0, 1.0);
    if (st.dash.x > 0.0) {
        let s = in.s_a + own.y * distance(in.a, in.b);
        coverage *= clamp(dash_depth(s, st.dash) + 0.5, 0.0, 1.0);
    }
    if (coverage <= 0.0) {
        discard;
    }
    let alpha = st.colour.a * coverage;
    return vec4<f32>(st.colour.rgb * alpha, alpha);  // premultiplied
}
