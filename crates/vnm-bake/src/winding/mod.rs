//! The generalized winding number of a triangle mesh (Jacobson et al. 2013), evaluated
//! hierarchically (after Barill et al. 2018): `w(p) = sum_t Omega_t(p) / 4 pi`, 1 inside a closed
//! outward-wound surface, 0 outside, and a smooth in-between near the holes of an open one, so
//! `|w| > 1/2` decides inside/outside for scans with holes and models with open rims.
//!
//! A tree of triangle clusters stores each cluster's area vector `sum_t A_t n_t` at its
//! area-weighted centre; a cluster farther than [`FAR_FIELD_RATIO`] times its radius from `p`
//! contributes its dipole term `A . (c - p) / (4 pi |c - p|^3)`, nearer ones are opened, and
//! leaves are summed exactly (Van Oosterom–Strackee solid angles). Measured against the exact
//! sum on a 1280-triangle sphere at 400 points inside and out: at most 0.012 off at ratio 3,
//! 0.0082 at 4 (the ratio used), 0.0009 at 6; far below what the 1/2 threshold needs.

mod lattice;
mod tree;

pub use lattice::{Cell, Side, WindingLattice, FINE};
pub use tree::{solid_angle, WindingTree, FAR_FIELD_RATIO};

#[cfg(test)]
mod tests;
