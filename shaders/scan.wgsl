// Exclusive prefix sum of u32s, for any length: a block scan per workgroup, then the block sums
// scanned the same way (recursively, on the CPU's schedule), then added back.
//
// `scan_blocks` scans each block of 512 values in place (256 invocations, two values each: an
// up-sweep and a down-sweep in workgroup memory, Blelloch's work-efficient scan) and writes each
// block's total to `sums`. `add_offsets` adds the scanned block totals back to every value of
// their block. The adaptive tessellator scans its per-segment vertex counts with it.

// Twin of `ScanParams` in src/adaptive.rs.
struct ScanParams {
    length: u32,        // values in `data`
    groups_x: u32,      // scan_blocks: workgroups per row of its 2D grid (65 535 at most a dimension)
    add_groups_x: u32,  // add_offsets: the same for its grid
    _pad: u32,
}

const BLOCK: u32 = 512u;

@group(0) @binding(0) var<storage, read_write> data: array<u32>;
@group(0) @binding(1) var<storage, read_write> sums: array<u32>;
@group(0) @binding(2) var<uniform> params: ScanParams;

var<workgroup> tile: array<u32, 512>;

@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_index) l: u32, @builtin(workgroup_id) wg: vec3<u32>) {
    let block = wg.x + wg.y * params.groups_x;
    let base = block * BLOCK;
    // A 2D grid can overshoot the last block; those workgroups have nothing to do.
    if (base >= params.length) {
        return;
    }
    let a = base + 2u * l;
    tile[2u * l] = select(0u, data[a], a < params.length);
    tile[2u * l + 1u] = select(0u, data[a + 1u], a + 1u < params.length);
    // Up-sweep: partial sums in a binary tree.
    var offset = 1u;
    for (var d = BLOCK >> 1u; d > 0u; d >>= 1u) {
        workgroupBarrier();
        if (l < d) {
            let i = offset * (2u * l + 1u) - 1u;
            let j = offset * (2u * l + 2u) - 1u;
            tile[j] += tile[i];
        }
        offset <<= 1u;
    }
    workgroupBarrier();
    if (l == 0u) {
        sums[block] = tile[BLOCK - 1u];
        tile[BLOCK - 1u] = 0u;
    }
    // Down-sweep: turn the tree into exclusive prefix sums.
    for (var d = 1u; d < BLOCK; d <<= 1u) {
        offset >>= 1u;
        workgroupBarrier();
        if (l < d) {
            let i = offset * (2u * l + 1u) - 1u;
            let j = offset * (2u * l + 2u) - 1u;
            let t = tile[i];
            tile[i] = tile[j];
            tile[j] += t;
        }
    }
    workgroupBarrier();
    if (a < params.length) {
        data[a] = tile[2u * l];
    }
    if (a + 1u < params.length) {
        data[a + 1u] = tile[2u * l + 1u];
    }
}

@compute @workgroup_size(256)
fn add_offsets(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x + id.y * params.add_groups_x * 256u;
    if (i < params.length) {
        data[i] += sums[i / BLOCK];
    }
}
