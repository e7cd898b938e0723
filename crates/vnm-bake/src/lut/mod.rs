//! The path-length LUT (DESIGN §3.6): for every pair of surface voxels and every channel, the
//! length of the segment between their surface points that lies in that channel's medium.
//!
//! The table itself (its entries, type and layout) is data, in the `table` module; this module
//! computes it: every pair ([`full`]) or chosen pairs ([`pairs`]), by [`dda`] or by [`exact`]
//! lengths.

pub(crate) mod dda;
pub(crate) mod exact;
pub(crate) mod full;
pub(crate) mod pairs;
mod quantize;
