//! The graph's passes, one file each.

pub(crate) mod camera;
pub(crate) mod casters;
pub(crate) mod coverage;
pub(crate) mod display;
pub(crate) mod environment;
pub(crate) mod gather;
pub(crate) mod ground;
pub(crate) mod light;
pub(crate) mod reflect;
pub(crate) mod screen;
pub(crate) mod see_through;
pub(crate) mod surface;
