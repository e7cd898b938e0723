//! The headless device used by the CLI and the tests.

use crate::error::{RenderError, Result};

/// A device with its queue and the adapter it came from.
pub struct HeadlessDevice {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description (name, backend, device type).
    pub adapter: wgpu::AdapterInfo,
    /// Whether the device has `TIMESTAMP_QUERY` (enabled on real GPUs that offer it, never on a
    /// CPU adapter unless forced, since llvmpipe's readings are wrong).
    pub timestamps: bool,
}

/// Creates a device without a window. With `VNM_TEST_ADAPTER=cpu` a `DeviceType::Cpu` adapter
/// (lavapipe, llvmpipe) is preferred; otherwise the default adapter (`WGPU_BACKEND` honoured).
/// The device gets the adapter's limits (storage buffer binding size and count in particular, so
/// a large LUT can be split across bindings of the largest size the adapter allows).
pub fn headless_device() -> Result<HeadlessDevice> {
    headless_device_with_limits(|_| {})
}

/// [`headless_device`] that also enables `TIMESTAMP_QUERY` on a CPU adapter when it offers it:
/// to exercise the timestamp path on llvmpipe (whose readings are wrong), not to measure.
pub fn headless_device_forcing_timestamps() -> Result<HeadlessDevice> {
    create(|_| {}, true)
}

/// [`headless_device`] with the requested limits adjusted by `adjust` (e.g. a small storage
/// binding size, to exercise splitting the LUT across bindings).
pub fn headless_device_with_limits(
    adjust: impl FnOnce(&mut wgpu::Limits),
) -> Result<HeadlessDevice> {
    create(adjust, false)
}

fn create(
    adjust: impl FnOnce(&mut wgpu::Limits),
    force_timestamps: bool,
) -> Result<HeadlessDevice> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let want_cpu = std::env::var("VNM_TEST_ADAPTER").is_ok_and(|v| v.eq_ignore_ascii_case("cpu"));
    let adapter = if want_cpu {
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        let cpu = adapters
            .into_iter()
            .find(|a| a.get_info().device_type == wgpu::DeviceType::Cpu);
        match cpu {
            Some(a) => a,
            None => {
                return Err(RenderError::NoAdapter(
                    " of type Cpu (VNM_TEST_ADAPTER=cpu)".into(),
                ))
            }
        }
    } else {
        let options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        };
        pollster::block_on(instance.request_adapter(&options))
            .map_err(|e| RenderError::NoAdapter(format!(" ({e})")))?
    };
    let info = adapter.get_info();
    let limits = adapter.limits();
    let mut required_limits = wgpu::Limits {
        max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
        max_storage_buffers_per_shader_stage: limits.max_storage_buffers_per_shader_stage,
        max_buffer_size: limits.max_buffer_size,
        max_texture_dimension_2d: limits.max_texture_dimension_2d,
        max_texture_dimension_3d: limits.max_texture_dimension_3d,
        ..wgpu::Limits::default()
    };
    adjust(&mut required_limits);
    let offered = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
    let timestamps = offered && (force_timestamps || info.device_type != wgpu::DeviceType::Cpu);
    let descriptor = wgpu::DeviceDescriptor {
        label: Some("vnm headless"),
        required_features: if timestamps {
            wgpu::Features::TIMESTAMP_QUERY
        } else {
            wgpu::Features::empty()
        },
        required_limits,
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    };
    let (device, queue) =
        pollster::block_on(adapter.request_device(&descriptor)).map_err(|source| {
            RenderError::Device {
                adapter: info.name.clone(),
                source,
            }
        })?;
    Ok(HeadlessDevice {
        device,
        queue,
        adapter: info,
        timestamps,
    })
}
