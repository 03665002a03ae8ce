// Ribbons from tessellated strands: two vertices per tessellated vertex and a triangle-strip index
// list, ready to draw.
//
// One invocation per tessellated vertex (the crate's 32-byte layout: centre, width, analytic
// derivative, u). It writes the ribbon's two edges, centre ∓ ½·w·side, where side is
// normalize(cross(tangent, view)) for camera-facing ribbons (view runs from the eye to the vertex,
// or is the eye's direction for an orthographic view), or normalize(cross(tangent, normal)) for
// ribbons oriented by a normal per knot (a second batch, tessellated from the normals like the
// strands, so the normal is interpolated by the same spline). It also writes its two indices of
// its strand's triangle strip, and the strand's restart index after its last vertex, so that one
// indexed draw of the whole buffer is one strip per strand.
//
// The tangent stays the analytic derivative, only normalised. Where it vanishes (a repeated knot)
// or lies along the view, the side falls back to any vector perpendicular to what is known, so no
// vertex is ever NaN.

// Twin of `RibbonVertex` in src/gpu/ribbons/mod.rs.
struct RibbonVertex {
    position: vec4<f32>,  // xyz: the edge, centre ∓ ½·w·side; w: u, the curve parameter
    tangent: vec4<f32>,   // xyz: the unit tangent; w: the signed half width, −½·w first, +½·w second
    side: vec3<f32>,      // the unit side vector, perpendicular to the tangent and the view (normal)
    strand: u32,          // the strand's index in the batch
}

// Twin of `StrandRecord` in src/gpu/records.rs.
struct StrandRecord {
    first_vertex: u32,  // the strand's first tessellated vertex in the batch
    vertex_count: u32,
    first_index: u32,   // its strip's first index: 2·first_vertex + the strands with vertices before it (one restart each)
    _pad: u32,
}

// Twin of `RibbonView` in src/gpu/records.rs.
struct RibbonView {
    eye: vec4<f32>,       // w = 1: the eye point; w = 0: the direction the eye looks along
    oriented: u32,        // 1: sides from the normals' batch; 0: camera-facing
    uniform_count: u32,   // every strand's vertex count where they are all the same, else 0
    capacity: u32,        // the tessellated vertices the ribbons are sized for
    _pad0: u32,
}

// Twin of `RibbonDispatch` in src/gpu/records.rs: a run of vertices and the windows of the buffers
// bound for it (each window starts at an offset the device can bind).
struct RibbonDispatch {
    first_vertex: u32,  // batch vertex of invocation 0
    vertex_count: u32,
    tess_base: u32,     // batch vertex at element 0 of the tessellated (and normals) window
    ribbon_base: u32,   // ribbon vertex at element 0 of the ribbon window
    index_base: u32,    // index at element 0 of the index window
    row_pitch: u32,     // invocations per row of a 2D dispatch
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(1) var<storage, read> normals: array<Vertex>;
@group(0) @binding(2) var<storage, read> strands: array<StrandRecord>;
@group(0) @binding(3) var<uniform> view: RibbonView;
@group(0) @binding(4) var<uniform> params: RibbonDispatch;
@group(0) @binding(5) var<storage, read_write> ribbons: array<RibbonVertex>;
@group(0) @binding(6) var<storage, read_write> indices: array<u32>;
// For each block of SEARCH_BLOCK batch vertices, the strand that holds its first vertex, and the
// last strand after them (src/gpu/ribbons/plan.rs builds it, or `strands_from_offsets`): a
// vertex's strand lies between its block's entry and the next one's.
@group(0) @binding(7) var<storage, read> blocks: array<u32>;


// The strand that owns batch vertex g: the last record whose first_vertex is at most g.
fn find_strand(g: u32) -> u32 {
    if (view.uniform_count != 0u) {
        return min(g / view.uniform_count, arrayLength(&strands) - 1u);
    }
    let b = g / SEARCH_BLOCK;
    // Entries past a run's last strand may be an earlier run's: keep the bounds in order, so the
    // search ends; the caller checks that the strand found holds the vertex.
    var lo = min(blocks[b], arrayLength(&strands) - 1u);
    var hi = max(min(blocks[b + 1u] + 1u, arrayLength(&strands)), lo + 1u);
    while (hi - lo > 1u) {
        let mid = (lo + hi) / 2u;
        if (strands[mid].first_vertex <= g) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

// A unit vector perpendicular to the unit vector a.
fn perpendicular(a: vec3<f32>) -> vec3<f32> {
    let axis = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(a.x) < 0.9);
    return normalize(cross(a, axis));
}

// The unit side of a ribbon along unit tangent t that faces along f (the view, or the normal).
fn side_of(t: vec3<f32>, f: vec3<f32>) -> vec3<f32> {
    let s = cross(t, f);
    let l = length(s);
    if (l > 1e-12 * max(length(f), 1e-30)) {
        return s / l;
    }
    return perpendicular(t);
}

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let local = id.x + id.y * params.row_pitch;
    if (local >= params.vertex_count) {
        return;
    }
    let g = params.first_vertex + local;
    let s = find_strand(g);
    let strand = strands[s];
    // Ribbons that follow an adaptive batch are dispatched over its capacity: a vertex that no
    // strand drawn this run holds writes nothing.
    if (g < strand.first_vertex || g - strand.first_vertex >= strand.vertex_count) {
        return;
    }
    let v = tessellated[g - params.tess_base];
    let centre = v.position.xyz;
    let d = v.tangent.xyz;
    let dl = length(d);
    var view_dir = view.eye.xyz;
    if (view.eye.w != 0.0) {
        view_dir = centre - view.eye.xyz;
    }
    var facing = view_dir;
    if (view.oriented != 0u) {
        facing = normals[g - params.tess_base].position.xyz;
    }
    // Where the derivative vanishes there is no tangent: any direction across the facing one.
    var t = d / dl;
    if (!(dl > 1e-30)) {
        t = perpendicular(normalize(select(vec3<f32>(0.0, 0.0, 1.0), facing, length(facing) > 0.0)));
    }
    let side = side_of(t, facing);
    let h = 0.5 * v.position.w;
    let u = v.tangent.w;
    let r = 2u * g - params.ribbon_base;
    ribbons[r] = RibbonVertex(vec4<f32>(centre - h * side, u), vec4<f32>(t, -h), side, s);
    ribbons[r + 1u] = RibbonVertex(vec4<f32>(centre + h * side, u), vec4<f32>(t, h), side, s);
    let j = g - strand.first_vertex;
    let i = strand.first_index + 2u * j - params.index_base;
    indices[i] = 2u * g;
    indices[i + 1u] = 2u * g + 1u;
    if (j + 1u == strand.vertex_count) {
        indices[i + 2u] = RESTART;
    }
}

// Ribbons that follow an adaptive batch (src/gpu/ribbons/following.rs): each run, one invocation
// per strand rebuilds its record, its entries of the search table and the indexed draw from the
// scan's offsets, so nothing is read back. Strand s is the batch's curve s: its vertices run from
// the offset of its first segment to that of the next curve's (every curve has at least two
// vertices). A strand that ends past the capacity was not tessellated (the adaptive status says
// so): it gets no vertices, and the strands that fit, a prefix, are drawn.
@group(0) @binding(8) var<storage, read> offsets: array<u32>;          // the scan's: segments + 1
@group(0) @binding(9) var<storage, read> first_segments: array<u32>;   // each curve's, then the count
@group(0) @binding(10) var<storage, read_write> strands_out: array<StrandRecord>;
@group(0) @binding(11) var<storage, read_write> blocks_out: array<u32>;
@group(0) @binding(12) var<storage, read_write> draw: DrawIndexedArgs;
// The batch's status: its capacity, which differs from the ribbons' once the batch has grown (the
// ribbons were made for buffers it no longer writes, and then draw nothing).
@group(0) @binding(13) var<storage, read> batch_status: AdaptiveStatus;

fn strand_end(s: u32) -> u32 {
    return offsets[first_segments[s + 1u]];
}

@compute @workgroup_size(256)
fn strands_from_offsets(
    @builtin(global_invocation_id) id: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let s = id.x + id.y * groups.x * 256u;
    let count = arrayLength(&first_segments) - 1u;
    if (s >= count) {
        return;
    }
    let capacity = view.capacity;
    let current = batch_status.capacity == capacity;
    let first = offsets[first_segments[s]];
    let end = strand_end(s);
    let fit = current && end <= capacity;
    strands_out[s] = StrandRecord(min(first, capacity), select(0u, end - first, fit), 2u * first + s, 0u);
    // The blocks that start inside this strand (within the capacity), and after the last strand
    // the table's last entry.
    let stop = min(end, capacity);
    for (var b = (first + SEARCH_BLOCK - 1u) / SEARCH_BLOCK; b * SEARCH_BLOCK < stop; b++) {
        blocks_out[b] = s;
    }
    if (s + 1u == count && fit) {
        blocks_out[(end + SEARCH_BLOCK - 1u) / SEARCH_BLOCK] = s;
    }
    // The last strand that fits (or strand 0 where none does) writes the draw.
    let next_fits = current && s + 1u < count && strand_end(s + 1u) <= capacity;
    if ((fit && !next_fits) || (s == 0u && !fit)) {
        draw = DrawIndexedArgs(select(0u, 2u * end + s + 1u, fit), 1u, 0u, 0, 0u);
    }
}
