//! CPU twins of the gather (one per GPU method, [`gather_twin`]) and of the reflect pass
//! ([`reflect_twin`]), and the converged CPU reference ([`reference()`]).

mod environment;
mod exact_shadow;
mod gather_taps;
mod ground;
mod lookup;
mod quadrature;
mod raymarch;
mod reference;
mod reference_objects;
mod reference_surroundings;
mod reflect;
mod see_through;
mod traced_taps;
mod twin;

pub use environment::{add_environment, background, environment_at, environment_twin};
pub use exact_shadow::exact_shadows;
pub use ground::{
    floor_point, ground_twin, opaque_visibility, shadow_from_maps, shadow_visibility,
};
pub use lookup::{LutLookup, Stencil, STENCIL_SIZE};
pub use quadrature::{reference_kernel, rule_shape};
pub use raymarch::{field_sigma, raymarch_tau};
pub use reference::{
    reference, reference_among, reference_aovs, reference_with_convergence, reference_with_opaque,
    Convergence, DEFAULT_REFERENCE_TAPS, PATH_END_INSET_VOXELS,
};
pub use reference_objects::{reference_objects, reference_scene};
pub use reference_surroundings::{reference_surroundings, reference_surroundings_of};
pub use reflect::{add_reflection, lit_by_light_map, reflect_at, reflect_twin};
pub use see_through::{add_see_through, see_through_at, see_through_twin, SeenEnvironment};
pub use traced_taps::{traced_taps, TapMaps};
pub use twin::{
    gather_twin, gather_twin_pixels, gather_twin_with_cells, gather_twin_with_table, TwinPixel,
};
