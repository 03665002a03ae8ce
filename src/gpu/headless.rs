//! A device of our own, for the command line and tests: a real GPU where there is one, else lavapipe.

use super::GpuError;

/// A device and queue created without a window, with the adapter that made them.
#[derive(Debug)]
pub struct Headless {
    /// The device, with the adapter's own limits (lavapipe: 128 MiB storage bindings).
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is, such as `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub info: wgpu::AdapterInfo,
}

/// Creates a device on the best adapter: a high-performance GPU first, then any fallback (CPU)
/// adapter. `WGPU_BACKEND` selects the backends, as in wgpu's examples. Blocks (a tool's
/// convenience: an app makes its own device). It is [`adapter`], then [`device_on`] it.
///
/// The adapter must pass [`crate::Tessellator::check_adapter`]. The device asks for the adapter's
/// full limits, for `TIMESTAMP_QUERY` where the adapter has it (for tools that time passes), and
/// for `MAPPABLE_PRIMARY_BUFFERS` where the adapter's memory is the host's (a CPU or integrated
/// GPU that offers it; [`Headless::tessellator_options`]), and for `PIPELINE_CACHE` where the
/// adapter offers it (Vulkan), so that a tool can keep its compiled pipelines between runs
/// ([`crate::gpu::TessellatorOptions::pipeline_cache`]).
pub fn device() -> Result<Headless, GpuError> {
    device_on(adapter()?)
}

/// The adapter [`device`] would create its device on, checked by
/// [`crate::Tessellator::check_adapter`]: a caller can look at it (its [`wgpu::AdapterInfo`])
/// before the driver is asked for a device, which is where a driver short of memory can crash
/// the process instead of returning an error.
pub fn adapter() -> Result<wgpu::Adapter, GpuError> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY),
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    let request = |force_fallback_adapter| {
        pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter,
            compatible_surface: None,
            ..Default::default()
        }))
    };
    let adapter = request(false)
        .or_else(|_| request(true))
        .map_err(|_| GpuError::NoAdapter)?;
    crate::Tessellator::check_adapter(&adapter)?;
    Ok(adapter)
}

/// [`device`]'s device and queue on `adapter` (from [`adapter`]).
pub fn device_on(adapter: wgpu::Adapter) -> Result<Headless, GpuError> {
    // Timestamps where the adapter has them, for tools that time their passes; pipeline caches,
    // for tools that keep their pipelines between runs; mappable outputs where the adapter's
    // memory is the host's, so that outputs are read in place.
    let info = adapter.get_info();
    let host_memory = matches!(
        info.device_type,
        wgpu::DeviceType::Cpu | wgpu::DeviceType::IntegratedGpu
    );
    let mut wanted = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::PIPELINE_CACHE;
    if host_memory {
        wanted |= wgpu::Features::MAPPABLE_PRIMARY_BUFFERS;
    }
    let features = adapter.features() & wanted;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("matspline"),
        required_features: features,
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .map_err(|e| GpuError::RequestDevice(e.to_string()))?;
    Ok(Headless {
        device,
        queue,
        info,
    })
}

impl Headless {
    /// The options a tessellator on this device should have: outputs mapped in place where the
    /// device was given mappable buffers (its adapter's memory is the host's).
    pub fn tessellator_options(&self) -> crate::gpu::TessellatorOptions {
        crate::gpu::TessellatorOptions {
            mapped_output: self
                .device
                .features()
                .contains(wgpu::Features::MAPPABLE_PRIMARY_BUFFERS),
            ..Default::default()
        }
    }

    /// A tessellator on this device with [`Headless::tessellator_options`].
    pub fn tessellator(&self) -> Result<crate::Tessellator, GpuError> {
        crate::Tessellator::with_options(&self.device, self.tessellator_options())
    }
}
