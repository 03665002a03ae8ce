//! Starting the GPU under an address-space limit: what lavapipe needs to start, checked before the driver is asked for a device.
//!
//! Under a low `ulimit -v`, Mesa's lavapipe does not fail with an error: `vkCreateDevice` dies of
//! SIGSEGV, or LLVM aborts with `LLVM ERROR: out of memory`, and no message of ours is seen. So the
//! adapter is found first ([`headless::adapter`]), and where it is lavapipe, what its start-up
//! takes (measured, [`lavapipe_need`]) is compared with what the limit leaves before the device is
//! asked for. Another driver's need is not known here: it is not checked (`docs/cli.md`).

use crate::{Failure, bad, budget, gpu_failure};
use matspline::GpuError;
use matspline::gpu::headless::{self, Headless};

/// Address space lavapipe's start-up (the device and the pipelines of every command) takes beyond
/// what the process has mapped once the adapter is found: with no rasterizer thread, and for each
/// of the first four threads and each after. Measured here (Mesa 25.0, LLVM 15) by bisecting
/// `ulimit -v` for `tessellate`, `hair` and `figure1` with `LP_NUM_THREADS` 0, 1, 2, 4 and 8 (the
/// command that needs most, `tessellate`: 629, 776, 920, 1208 and 1527 MiB in all), less the
/// 326 MiB mapped when the adapter is found, plus 16 MiB.
const LAVAPIPE_BASE: u64 = 319 << 20;
const LAVAPIPE_FIRST_THREADS: u64 = 147 << 20;
const LAVAPIPE_LATER_THREADS: u64 = 80 << 20;

/// What finding the adapter itself maps (lavapipe and LLVM loaded): below it no adapter is found.
const LAVAPIPE_ENUMERATION: u64 = 232 << 20;

/// Mesa's cap on lavapipe's rasterizer threads (`LP_MAX_THREADS`).
const LAVAPIPE_MAX_THREADS: u64 = 32;

/// The headless device, where the address-space limit leaves lavapipe what it needs to start;
/// otherwise an input error (status 2, as for any memory a run cannot have) saying what is needed
/// and what the limit leaves. `cpu_hint`: the command has `--cpu`.
pub fn device(cpu_hint: bool) -> Result<Headless, Failure> {
    let adapter = match headless::adapter() {
        Ok(adapter) => adapter,
        // Under a low limit the driver cannot even be enumerated: say so rather than blame the
        // installation alone.
        Err(e @ GpuError::NoAdapter) => {
            check(
                "the GPU (lavapipe, where it is the driver)",
                false,
                cpu_hint,
            )?;
            return Err(gpu_failure(e, cpu_hint));
        }
        Err(e) => return Err(gpu_failure(e, cpu_hint)),
    };
    let info = adapter.get_info();
    if info.device_type == matspline::wgpu::DeviceType::Cpu && info.name.contains("llvmpipe") {
        check(
            &format!("the GPU, lavapipe `{}`,", info.name),
            true,
            cpu_hint,
        )?;
    }
    headless::device_on(adapter).map_err(|e| gpu_failure(e, cpu_hint))
}

/// Refuses to start lavapipe (`what`) where the address-space limit leaves less than it needs
/// (`found`: once its adapter is found).
fn check(what: &str, found: bool, cpu_hint: bool) -> Result<(), Failure> {
    let Some((limit, left)) = budget::address_space() else {
        return Ok(());
    };
    let threads = lavapipe_threads();
    let need = lavapipe_need(threads) + if found { 0 } else { LAVAPIPE_ENUMERATION };
    if left >= need {
        return Ok(());
    }
    let instead = if cpu_hint {
        "; raise the limit, or pass --cpu to use the f64 CPU reference, which needs no GPU"
    } else {
        "; raise the limit (this command has no CPU path)"
    };
    Err(bad(format!(
        "{what} needs about {} of address space to start ({threads} rasterizer threads; \
         LP_NUM_THREADS sets them), more than the {} that this process's address-space limit \
         (ulimit -v, {} in all) leaves{instead}",
        budget::human_bytes(need as u128),
        budget::human_bytes(left as u128),
        budget::human_bytes(limit as u128),
    )))
}

/// The rasterizer threads lavapipe starts: `LP_NUM_THREADS`, else one per CPU this process may
/// run on, at most Mesa's cap.
fn lavapipe_threads() -> u64 {
    let own = std::env::var("LP_NUM_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<u64>().ok());
    let cpus = || {
        std::thread::available_parallelism()
            .map(|n| n.get() as u64)
            .unwrap_or(1)
    };
    own.unwrap_or_else(cpus).min(LAVAPIPE_MAX_THREADS)
}

/// Address space lavapipe's start-up needs with `threads` rasterizer threads.
fn lavapipe_need(threads: u64) -> u64 {
    let first = threads.min(4);
    LAVAPIPE_BASE + first * LAVAPIPE_FIRST_THREADS + (threads - first) * LAVAPIPE_LATER_THREADS
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_need_grows_with_the_threads() {
        use super::lavapipe_need;
        assert!(lavapipe_need(0) < lavapipe_need(1));
        assert_eq!(
            lavapipe_need(6) - lavapipe_need(4),
            2 * super::LAVAPIPE_LATER_THREADS
        );
    }
}
