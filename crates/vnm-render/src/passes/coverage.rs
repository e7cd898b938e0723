//! The coverage pass: the light maps box-filtered into the coverage map that the gather's
//! coverage-weighted taps read (shaders/tap_coverage.wgsl, [`crate::model::tap_coverage`]). Runs every
//! frame after the light pass (the block size follows the taps and the radius, which change
//! without the light); costs one read of the VNM and the irradiance map.

use crate::passes::screen::{ScreenKernel, ScreenPass};

/// The coverage pass.
pub(crate) struct TapCoveragePass {
    kernel: ScreenKernel,
}

impl TapCoveragePass {
    pub(crate) fn new(device: &wgpu::Device, frame_layout: &wgpu::BindGroupLayout) -> Self {
        Self {
            kernel: ScreenKernel::new(
                device,
                "tap coverage",
                ("tap_coverage.wgsl", &["cs_coverage"]),
                frame_layout,
                None,
                crate::program::bindings::tap_coverage_group(),
            ),
        }
    }
}

impl ScreenPass for TapCoveragePass {
    fn kernel(&self) -> &ScreenKernel {
        &self.kernel
    }
}
