// The benchmark's store ceiling: the tessellator's dispatch shape and output, with nothing loaded
// and nothing computed. One invocation per segment writes that segment's S vertices (S + 1 for the
// last) with a value derived from its index, so the compiler cannot drop the stores. Measured on
// lavapipe, this loop shape stored faster than one invocation per vertex and than interleaving
// neighbouring invocations' vertices (BENCHMARKS.md).

// Twin of `StoreShape` in the benchmark crate's `src/lib.rs`; `params` and `out` are bound where
// the tessellator binds them (`matspline::low_level`), its workgroup is the tessellator's.
struct StoreShape {
    samples: u32,
    segments: u32,  // of the whole curve
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> shape: StoreShape;
@group(0) @binding(3) var<uniform> params: DispatchParams;
@group(0) @binding(4) var<storage, read_write> out: array<Vertex>;

@compute @workgroup_size(256)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let local = id.x + id.y * params.row_pitch;
    if (local >= params.segment_count) {
        return;
    }
    let i = params.first_segment + local;
    let s = shape.samples;
    let first = i * s - params.window_vertex;
    let count = s + u32(i + 1u == shape.segments);
    let v = vec4<f32>(f32(i));
    for (var j = 0u; j < count; j++) {
        out[first + j] = Vertex(v, v);
    }
}
