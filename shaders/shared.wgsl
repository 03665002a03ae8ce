// Records and constants that several shaders use, declared once. Every shader of the crate is this
// file followed by its own (src/shaders.rs puts them together; WGSL has no includes), and a test
// reads each record here and in the shaders through naga and checks it against its Rust twin:
// size, alignment and every member's offset (src/shaders.rs, `twins`).

// One tessellated vertex, 32 bytes: the crate's output and `tessellate --format bin`'s record.
// Twin of `Vertex` in src/spline/vertex.rs.
struct Vertex {
    position: vec4<f32>,  // S(t): x, y, z, and the interpolated width w
    tangent: vec4<f32>,   // S'(t) in x, y, z; w = u = (i + t) / n, the curve parameter
}

// One dispatch over a run of segments whose vertices lie in the window of the output bound for it.
// Twin of `DispatchParams` in src/gpu/records.rs.
struct DispatchParams {
    first_segment: u32,  // batch segment of invocation 0
    segment_count: u32,  // invocations
    window_vertex: u32,  // output vertex index of the bound window's element 0
    row_pitch: u32,      // invocations per row of a 2D dispatch
}

// The canvas of a picture, for shaders that draw in pixels. Twin of `Canvas` in src/render/records.rs.
struct Canvas {
    size: vec2<f32>,
    _pad: vec2<f32>,
}

// Bindings several shaders share, at numbers no shader uses for anything else (so that every
// shader can declare them; a pipeline's layout holds only those its entry points use).
// The tessellated vertices a pass reads (the line renderer's prep, the ribbons).
@group(0) @binding(16) var<storage, read> tessellated: array<Vertex>;
// The canvas of a picture drawn in pixels (the line renderer, its dots and text).
@group(0) @binding(17) var<uniform> canvas: Canvas;

// The index that ends one strip of an indexed strip draw (WebGPU's restart index for Uint32).
// Twin of `RESTART` in src/gpu/records.rs.
const RESTART: u32 = 0xffffffffu;

// Entries of a search table cover blocks of this many segments, points or vertices.
// Twin of `SEARCH_BLOCK` in src/gpu/records.rs.
const SEARCH_BLOCK: u32 = 256u;

// The arguments of one indirect draw, as the GPU writes them for the app to draw with
// (`draw_indirect`). wgpu's `DrawIndirectArgs`.
struct DrawArgs {
    vertex_count: u32,
    instance_count: u32,
    first_vertex: u32,
    first_instance: u32,
}

// The arguments of one indirect indexed draw (`draw_indexed_indirect`). wgpu's `DrawIndexedIndirectArgs`.
struct DrawIndexedArgs {
    index_count: u32,
    instance_count: u32,
    first_index: u32,
    base_vertex: i32,
    first_instance: u32,
}

// What an adaptive run made, written by its last pass, for the app to read (asynchronously) and
// act on, and for ribbons that follow the batch. Twin of `AdaptiveStatus` in src/gpu/adaptive.rs.
struct AdaptiveStatus {
    needed: u32,          // vertices the whole batch needs (saturating: 0xffffffff means at least that)
    capacity: u32,        // vertices the buffers hold
    overflow: u32,        // 1 where needed > capacity: the curves from drawn_curves on were not written
    drawn_curves: u32,    // the curves written and drawn, a prefix of the batch
    drawn_vertices: u32,  // their vertices
    curves: u32,          // the batch's curves
    generation: u32,      // runs so far (wraps)
    _pad: u32,
}
