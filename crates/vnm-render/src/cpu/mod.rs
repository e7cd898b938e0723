//! CPU twins of the gather (one per GPU method, [`gather_twin`]) and the converged CPU
//! reference ([`reference()`]).

mod reference;
mod twin;

pub use reference::{reference, reference_aovs, DEFAULT_REFERENCE_TAPS};
pub use twin::{gather_twin, gather_twin_pixels, raymarch_tau, TwinPixel};
