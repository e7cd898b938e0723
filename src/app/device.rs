//! The wgpu device eframe creates for the window: egui's defaults plus the adapter's own storage
//! buffer and texture limits, so that a large LUT can be split across storage bindings exactly as
//! on the headless device of `vnm render`.

use std::sync::Arc;

/// eframe's wgpu configuration with a device that asks for the adapter's buffer and texture limits.
pub(crate) fn wgpu_configuration() -> egui_wgpu::WgpuConfiguration {
    let mut config = egui_wgpu::WgpuConfiguration::default();
    if let egui_wgpu::WgpuSetup::CreateNew(create) = &mut config.wgpu_setup {
        create.device_descriptor = Arc::new(|adapter| {
            let available = adapter.limits();
            let base = if adapter.get_info().backend == wgpu::Backend::Gl {
                wgpu::Limits::downlevel_webgl2_defaults()
            } else {
                wgpu::Limits::default()
            };
            wgpu::DeviceDescriptor {
                label: Some("vnm view device"),
                required_limits: wgpu::Limits {
                    max_storage_buffer_binding_size: available.max_storage_buffer_binding_size,
                    max_storage_buffers_per_shader_stage: available
                        .max_storage_buffers_per_shader_stage,
                    max_buffer_size: available.max_buffer_size,
                    max_texture_dimension_2d: available.max_texture_dimension_2d,
                    max_texture_dimension_3d: available.max_texture_dimension_3d,
                    ..base
                },
                ..Default::default()
            }
        });
    }
    config
}
