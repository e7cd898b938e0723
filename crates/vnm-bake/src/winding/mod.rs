//! The generalized winding number of a triangle mesh (Jacobson et al. 2013), evaluated
//! hierarchically (after Barill et al. 2018): `w(p) = sum_t Omega_t(p) / 4 pi`, 1 inside a closed
//! outward-wound surface, 0 outside, and a smooth in-between near the holes of an open one, so
//! `|w| > 1/2` decides inside/outside for scans with holes and models with open rims.
//!
//! A tree of triangle clusters stores each cluster's area vector `sum_t A_t n_t` at its
//! area-weighted centre, and its first and second moments about it; a cluster farther than
//! [`FAR_FIELD_RATIO`] times its radius from `p` contributes the Taylor expansion of its solid
//! angle to second order (its dipole term `A . (c - p) / (4 pi |c - p|^3)` and two more),
//! nearer ones are opened, and leaves are summed exactly (Van Oosterom–Strackee solid angles).
//! Measured against the exact sum on a 1280-triangle sphere at 400 points inside and out, from
//! 0.02 to 2 from its centre: at most 0.0034 off at ratio 2 (the ratio used), 0.0012 at 2.5,
//! 0.00013 at 4; the dipole alone was 0.0082 off at ratio 4. Near a surface ratio 2 opens far
//! fewer clusters: the 1.1 M-triangle bunny's labels take 3.5 s instead of 6.7 s
//! (docs/DECISIONS.md).

mod lattice;
mod tree;

pub use lattice::{Cell, Side, WindingLattice, FINE};
pub use tree::{solid_angle, WindingTree, FAR_FIELD_RATIO};

#[cfg(test)]
mod tests;
