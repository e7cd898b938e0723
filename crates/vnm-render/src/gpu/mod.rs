//! The device and what lives on it: the headless device, textures and buffers, read-back.

pub(crate) mod casters;
pub(crate) mod device;
pub(crate) mod light_sums;
pub(crate) mod opaque_textures;
pub(crate) mod readback;
pub(crate) mod resources;
pub(crate) mod util;
