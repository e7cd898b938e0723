//! The frame's transient resources by name, their formats and the sizes that decide them.

/// A transient resource of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Slot {
    LightIrradiance,
    LightVnm,
    LightPosition,
    LightDepth,
    CameraPosition,
    CameraNormal,
    CameraId,
    /// The base-colour texture of the opaque surface in view, as one sRGB-encoded RGBA8 word
    /// (`u32::MAX`, white, on the object, on a surface without one and where nothing is): it
    /// multiplies the material's colour.
    CameraTexture,
    CameraDepth,
    Radiance,
    /// Mean tau of the gather kernel (debug views).
    Tau,
    /// tau of the centre tap (AOV).
    CentreTau,
    /// Kernel-weighted transmittance (AOV).
    Transmittance,
    /// Surface reflection of the light (the reflect pass), rgb; alpha 1 on the object.
    Reflect,
    /// The environment pass: its reflection on the object (alpha 1), the background elsewhere
    /// (alpha 0).
    Environment,
    /// The see-through pass: rgb the see-through term `L_see`, alpha its weight (1 - the
    /// path's scatter) over the VNM term.
    SeeThrough,
    /// Light-exit map: Ft at the surface where each light ray leaves the object (r).
    LightExitFt,
    /// Light-exit map: surface id of the exit point.
    LightExitId,
    /// Light-exit map: world position of the exit point, w = 1 + medium.
    LightExitPosition,
    /// Light-exit map: reversed depth.
    LightExitDepth,
    /// The ground plane: rgb radiance, alpha its weight over the background.
    Ground,
    /// The ground's shadow transmittance: rgb T, alpha 1 on the plane.
    GroundShadow,
    /// The light maps box-filtered for coverage-weighted taps (`crate::model::tap_coverage`): per
    /// block, (share on the object, share * mean Ft, share * mean light NDC xy).
    LightCoverage,
    /// The opaque surfaces' shadow map: per texel, the height towards the light
    /// (`dot(x, light_dir)`) of the opaque surface nearest the light (r; -3e38 where none).
    ShadowHeight,
    /// The shadow map's depth.
    ShadowDepth,
    /// This object's caster map, a light-map texel each: rgb the transmittance of the light's
    /// ray through the object (1 where it misses), alpha the height towards the light of where
    /// the ray leaves it (`CLEAR_SHADOW_HEIGHT` where it misses). Other objects' frames read it.
    CasterMap,
    /// What the other objects' coloured shadows leave of the light at each light-map texel's
    /// surface point (rgb; one texel in a scene of one object). The gather weighs its taps by it.
    LightTint,
}

impl Slot {
    /// The texture format of the slot: the one place it is written (passes, bind group tables
    /// and generated WGSL read it from here).
    pub(crate) fn format(self) -> wgpu::TextureFormat {
        use wgpu::TextureFormat as F;
        match self {
            // 16-bit float: the light pass's three targets must fit 32 bytes per sample.
            Slot::LightIrradiance => F::Rgba16Float,
            Slot::LightVnm | Slot::CameraId | Slot::LightExitId => F::R32Uint,
            Slot::LightPosition | Slot::CameraPosition | Slot::LightExitPosition => F::Rgba32Float,
            Slot::LightDepth | Slot::CameraDepth | Slot::LightExitDepth => F::Depth32Float,
            Slot::LightExitFt => F::Rgba16Float,
            Slot::Ground | Slot::GroundShadow => F::Rgba32Float,
            Slot::CameraNormal => F::Rgba16Float,
            // sRGB codes as the images hold them (8 bits lose nothing they had), packed in one
            // word: the camera pass's four targets then fit 32 bytes a sample.
            Slot::CameraTexture => F::R32Uint,
            Slot::Radiance
            | Slot::CentreTau
            | Slot::Transmittance
            | Slot::Reflect
            | Slot::Environment
            | Slot::SeeThrough => F::Rgba32Float,
            Slot::Tau => F::Rgba16Float,
            Slot::LightCoverage => F::Rgba32Float,
            Slot::ShadowHeight => F::R32Float,
            Slot::CasterMap => F::Rgba32Float,
            Slot::LightTint => F::Rgba16Float,
            Slot::ShadowDepth => F::Depth32Float,
        }
    }

    /// Width and height of a compute pass's output of this slot in a frame of `size`: the
    /// coverage map's blocks for [`Slot::LightCoverage`], the output image for the rest.
    pub(crate) fn compute_extent(self, size: FrameSize) -> (u32, u32) {
        match self {
            Slot::LightCoverage => (size.coverage, size.coverage),
            Slot::CasterMap => (size.caster, size.caster),
            Slot::LightTint => (size.tint, size.tint),
            _ => (size.width, size.height),
        }
    }
}

/// Sizes that decide every transient target of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct FrameSize {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) light_map: u32,
    /// Side of the coverage map (`tap_coverage::coverage_side`).
    pub(crate) coverage: u32,
    /// Side of the opaque surfaces' shadow map (1 without them).
    pub(crate) shadow_map: u32,
    /// Side of the caster map ([`crate::model::limits::caster_side`]).
    pub(crate) caster: u32,
    /// Side of the light tint (the caster map's with other objects' casters, else 1).
    pub(crate) tint: u32,
}

impl FrameSize {
    /// The sizes of a frame of `settings` (and its `params`).
    pub(crate) fn of(
        settings: &crate::model::params::RenderSettings,
        params: &crate::model::params::FrameParams,
    ) -> Self {
        Self {
            width: settings.width,
            height: settings.height,
            light_map: settings.light_map,
            coverage: crate::model::tap_coverage::coverage_side(
                settings.light_map,
                params.frame.coverage_level,
            ),
            shadow_map: params.frame.shadow_map_size,
            caster: crate::model::limits::caster_side(settings.light_map),
            tint: 1,
        }
    }
}

/// What a transient texture is; equal descriptors share a texture across frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct TargetDesc {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) format: wgpu::TextureFormat,
    pub(crate) usage: wgpu::TextureUsages,
}

impl TargetDesc {
    /// A render attachment of `slot` that can also be read by a later pass and copied back.
    pub(crate) fn attachment(width: u32, height: u32, slot: Slot) -> Self {
        Self {
            width,
            height,
            format: slot.format(),
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        }
    }
}
