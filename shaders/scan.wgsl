// Exclusive prefix sum of u32s, for any length: a block scan per workgroup, then the block sums
// scanned the same way (recursively, on the CPU's schedule), then added back.
//
// `scan_blocks` scans each block of 256 · RUN values (8 192 by default) in place and writes the
// block's total to `sums`: each of its 256 invocations sums its own run of RUN consecutive values, the 256 run totals are
// scanned in workgroup memory (Hillis and Steele's scan, 8 steps), and each invocation then writes
// its run's exclusive prefix sums from its run's offset. Most of the work is serial within an
// invocation and a block costs 17 barriers: on lavapipe, where a barrier switches between every
// invocation of the workgroup, that took a million values from about 80 ms (Blelloch's tree over
// blocks of 512, 20 barriers each) to 12 (runs of 16: 18 ms; of 64: 10 ms). Runs of 32 are a
// guess for real GPUs, unmeasured: longer runs mean fewer workgroups and strided loads. `add_offsets` adds the scanned block totals back to every
// value of their block. The adaptive tessellator scans its per-segment vertex counts with it.

// Twin of `ScanParams` in src/gpu/records.rs.
struct ScanParams {
    length: u32,        // values in `data`
    groups_x: u32,      // scan_blocks: workgroups per row of its 2D grid (65 535 at most a dimension)
    add_groups_x: u32,  // add_offsets: the same for its grid
    _pad: u32,
}

const THREADS: u32 = 256u;
// Values each invocation sums and writes serially; a block is THREADS · RUN values. Twin of the
// scan run of `Tessellator` (`TessellatorOptions::scan_run`, src/gpu/tessellator.rs), which sets it.
override RUN: u32 = 32u;

@group(0) @binding(0) var<storage, read_write> data: array<u32>;
@group(0) @binding(1) var<storage, read_write> sums: array<u32>;
@group(0) @binding(2) var<uniform> params: ScanParams;

var<workgroup> runs: array<u32, 256>;

// a + b, or the largest u32 where that overflows. Saturating adds of counts are associative, so
// every prefix sum is min(its exact value, 0xffffffff): a total too large for u32 reads as the
// largest u32 (which no buffer can hold), never as a small wrapped number.
fn add(a: u32, b: u32) -> u32 {
    let s = a + b;
    return select(s, 0xffffffffu, s < a);
}

@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_index) l: u32, @builtin(workgroup_id) wg: vec3<u32>) {
    let block = wg.x + wg.y * params.groups_x;
    let size = THREADS * RUN;
    // A 2D grid can overshoot the last block; those workgroups have nothing to do.
    if (block * size >= params.length) {
        return;
    }
    let first = block * size + l * RUN;
    let end = min(first + RUN, params.length);
    var total = 0u;
    for (var i = first; i < end; i++) {
        total = add(total, data[i]);
    }
    runs[l] = total;
    // Inclusive scan of the run totals: after step k, runs[l] sums the 2^k totals ending at l.
    for (var offset = 1u; offset < THREADS; offset <<= 1u) {
        workgroupBarrier();
        // select() evaluates both sides: the index must stay in range for l < offset too.
        let before = select(0u, runs[l - min(l, offset)], l >= offset);
        workgroupBarrier();
        runs[l] = add(runs[l], before);
    }
    workgroupBarrier();
    if (l == THREADS - 1u) {
        sums[block] = runs[l];
    }
    // The run's offset is the inclusive sum before it (not runs[l] − total, which saturation breaks).
    var sum = select(0u, runs[max(l, 1u) - 1u], l > 0u);
    for (var i = first; i < end; i++) {
        let v = data[i];
        data[i] = sum;
        sum = add(sum, v);
    }
}

@compute @workgroup_size(256)
fn add_offsets(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x + id.y * params.add_groups_x * 256u;
    if (i < params.length) {
        data[i] = add(data[i], sums[i / (THREADS * RUN)]);
    }
}
