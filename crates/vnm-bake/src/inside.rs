//! How each medium decides inside/outside (docs/DECISIONS.md, "Inside/outside"): everywhere by
//! the winding rule `|w| > 1/2`, evaluated the cheapest exact way its mesh allows.
//!
//! - An oriented closed mesh (every edge used as often in each direction) has an integer
//!   winding number, and along a line it is the signed count of the crossings before a point
//!   (entering `+1`, leaving `-1`): inside iff the count is not 0. This is exact also where the
//!   mesh self-intersects or covers a region twice (`w = 2` is inside), and equals crossing
//!   parity where it does not, so such meshes give the same results as parity did.
//! - An open mesh (some edge used an odd number of times) has a fractional winding number; it is
//!   evaluated by a [`WindingTree`].
//! - A closed mesh with flipped triangles has no meaningful winding number; its inside is the
//!   crossing parity (which ignores orientation), what its consistently oriented version's
//!   winding rule gives where it does not self-intersect.

use glam::DVec3;

use crate::mesh_check::{closure, Closure};
use crate::winding::WindingTree;

/// The inside rule of one medium.
pub(crate) enum InsideRule {
    /// Crossing parity (a closed mesh with flipped triangles).
    Parity,
    /// The signed crossing count (an oriented closed mesh).
    Signed,
    /// The generalized winding number (an open mesh).
    Winding(WindingTree),
}

impl InsideRule {
    /// The rule for a mesh given as its triangles.
    pub(crate) fn for_triangles(triangles: Vec<[DVec3; 3]>) -> Self {
        match closure(&triangles) {
            Closure::Open => Self::Winding(WindingTree::new(triangles)),
            Closure::Oriented => Self::Signed,
            Closure::Unoriented => Self::Parity,
        }
    }

    /// Updates a line's running `count` for this medium at a crossing of sign `winding` (the
    /// crossing's own `winding`: `+1` leaving, `-1` entering); [`counted_inside`] reads it.
    /// Meaningless (but harmless) for [`InsideRule::Winding`].
    pub(crate) fn step(&self, count: &mut i32, winding: i8) {
        match self {
            Self::Parity => *count ^= 1,
            Self::Signed | Self::Winding(_) => *count -= i32::from(winding),
        }
    }

    /// The winding-number tree of an open mesh.
    pub(crate) fn tree(&self) -> Option<&WindingTree> {
        match self {
            Self::Winding(tree) => Some(tree),
            _ => None,
        }
    }
}

/// Whether a running count of [`InsideRule::step`] says inside: the parity is odd, or the
/// winding number of an oriented closed mesh is not 0 (`|w| >= 1 > 1/2`).
pub(crate) fn counted_inside(count: i32) -> bool {
    count != 0
}
