//! `cargo bench`: the benchmark's main rows under divan's harness, at 100 000 segments × 16 samples.
//!
//! `matspline bench` is the full run (all sizes, the store ceiling, the memory bound, whole
//! commands and the peers, in one table); this harness gives the same main measurements divan's
//! statistics: `cargo bench -p matspline-bench`.

use matspline_bench::workload;

use matspline::spline::reference;
use matspline::{Basis, Batch, Tessellator, Vertex};
use matspline_bench::SAMPLES;
use std::sync::OnceLock;

const SEGMENTS: u64 = 100_000;

fn main() {
    divan::main();
}

struct Gpu {
    headless: matspline::gpu::headless::Headless,
    tessellator: Tessellator,
}

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        let headless = matspline::gpu::headless::device()
            .expect("a GPU adapter (apt-get install mesa-vulkan-drivers)");
        let tessellator = Tessellator::new(&headless.device).expect("the pipeline builds");
        Gpu {
            headless,
            tessellator,
        }
    })
}

fn basis(name: &str) -> Basis {
    if name == "bspline" {
        Basis::bspline()
    } else {
        Basis::catmull_rom()
    }
}

/// Our tessellation on the adapter, buffers created once; one iteration is submit and wait.
#[divan::bench(args = ["bspline", "catmull-rom"])]
fn gpu_tessellate(bencher: divan::Bencher, name: &str) {
    let g = gpu();
    let batch = Batch::uniform(&[workload(&basis(name), SEGMENTS)], SAMPLES).unwrap();
    // Behind a lock: a run takes the curves mutably (an adaptive one may grow), a bench `Fn`.
    let resident = std::sync::Mutex::new(
        g.tessellator
            .upload(
                &g.headless.device,
                &batch,
                &matspline::UploadOptions::uniform(),
            )
            .unwrap(),
    );
    bencher
        .counter(divan::counter::BytesCount::new(batch.output_bytes()))
        .bench(|| {
            g.tessellator
                .run(
                    &g.headless.device,
                    &g.headless.queue,
                    &mut resident.lock().unwrap(),
                )
                .unwrap()
        });
}

/// The same, plus the copy back into host memory.
#[divan::bench(args = ["bspline", "catmull-rom"])]
fn gpu_tessellate_and_read_back(bencher: divan::Bencher, name: &str) {
    let g = gpu();
    let batch = Batch::uniform(&[workload(&basis(name), SEGMENTS)], SAMPLES).unwrap();
    // Behind a lock: a run takes the curves mutably (an adaptive one may grow), a bench `Fn`.
    let resident = std::sync::Mutex::new(
        g.tessellator
            .upload(
                &g.headless.device,
                &batch,
                &matspline::UploadOptions::uniform(),
            )
            .unwrap(),
    );
    let (device, queue) = (&g.headless.device, &g.headless.queue);
    bencher
        .counter(divan::counter::BytesCount::new(batch.output_bytes()))
        .bench(|| {
            let mut resident = resident.lock().unwrap();
            g.tessellator.run(device, queue, &mut resident).unwrap();
            resident.read_vertices(device, queue).unwrap()
        });
}

/// Our f64 CPU reference writing the same 32-byte records, one thread.
#[divan::bench(args = ["bspline", "catmull-rom"])]
fn cpu_reference(bencher: divan::Bencher, name: &str) {
    let curve = workload(&basis(name), SEGMENTS);
    let mut out: Vec<Vertex> = Vec::with_capacity((SEGMENTS * SAMPLES as u64 + 1) as usize);
    bencher
        .counter(divan::counter::BytesCount::new(
            (SEGMENTS * SAMPLES as u64 + 1) * 32,
        ))
        .bench_local(|| {
            out.clear();
            out.extend(
                reference::uniform(&curve, SAMPLES)
                    .unwrap()
                    .map(|v| Vertex::from(&v)),
            );
        });
}
