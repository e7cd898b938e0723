//! Exact per-medium lengths from segment–mesh crossings.

use glam::DVec3;

use crate::trace::{Crossing, MeshTracer};

/// Reusable buffers of one worker.
#[derive(Default)]
pub struct Scratch {
    hits: Vec<Crossing>,
    inside: Vec<bool>,
}

/// Computes per-channel lengths of segments against the meshes, with painter's order.
pub struct ExactTracer<'a> {
    meshes: &'a MeshTracer,
    channel_of_medium: &'a [Option<u32>],
}

impl<'a> ExactTracer<'a> {
    /// A tracer over `meshes`; `channel_of_medium[m]` is medium m's channel (`None` for void).
    pub fn new(meshes: &'a MeshTracer, channel_of_medium: &'a [Option<u32>]) -> Self {
        Self {
            meshes,
            channel_of_medium,
        }
    }

    /// Adds to `lengths[c]` the length of `a -> b` inside the medium of channel `c`.
    ///
    /// The whole line through `a` and `b` is intersected with every mesh from outside the scene,
    /// so inside/outside of each mesh along the segment follows from the parity of the crossings
    /// before each point; each piece between crossings belongs to the last medium containing it.
    pub fn lengths(&self, a: DVec3, b: DVec3, lengths: &mut [f64], scratch: &mut Scratch) {
        let len = a.distance(b);
        if len == 0.0 {
            return;
        }
        let dir = (b - a) / len;
        scratch.hits.clear();
        self.meshes
            .crossings(a, dir, f64::NEG_INFINITY, len, &mut scratch.hits);
        scratch.hits.sort_by(|x, y| x.t.total_cmp(&y.t));
        scratch.inside.clear();
        scratch.inside.resize(self.meshes.medium_count(), false);
        let mut t = 0.0f64;
        for hit in &scratch.hits {
            if hit.t > t {
                self.add_piece(&scratch.inside, hit.t.min(len) - t, lengths);
                t = hit.t.min(len);
            }
            scratch.inside[hit.medium as usize] ^= true;
        }
        if len > t {
            self.add_piece(&scratch.inside, len - t, lengths);
        }
    }

    /// Credits a piece of segment to the channel of the last medium containing it.
    fn add_piece(&self, inside: &[bool], piece: f64, lengths: &mut [f64]) {
        if let Some(m) = inside.iter().rposition(|i| *i) {
            if let Some(c) = self.channel_of_medium[m] {
                lengths[c as usize] += piece;
            }
        }
    }
}
