//! A compact BVH for line queries, walked without a stack: what [`super::MeshTracer`] traverses.
//!
//! The `bvh` crate builds the hierarchy (SAH, one item a leaf, on rayon's pool); it is then
//! flattened depth first into 32-byte nodes, subtrees of at most [`LEAF_ITEMS`] items collapsed
//! into one leaf, and the items stored in leaf order. Each node keeps its box in f32, rounded
//! outwards and padded (so a line that touches an item's f64 box always enters every box above
//! it), and the index of the node after its subtree. A walk runs forward through the array,
//! jumping past a subtree whose box the line misses. On a 1.1 M-triangle scan the 655 k nodes
//! take 20 MiB where the `bvh` crate's 2.2 M take about 270: the walk reads a tenth of the
//! memory, which is what a line query costs there.
//!
//! Box tests are done in f64 on the f32 corners, so the only rounding is the corners' outward
//! one: no item whose padded box the line meets is ever skipped.

use bvh::aabb::{Aabb, Bounded};
use bvh::bounding_hierarchy::BHShape;
use bvh::bvh::{Bvh, BvhNode};
use glam::DVec3;
use nalgebra::Point3;

/// Most items in one leaf (a subtree with this many or fewer becomes a leaf).
pub(super) const LEAF_ITEMS: usize = 4;

/// One node: its box, and where to go past its subtree; a leaf also names its items.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct Node {
    lo: [f32; 3],
    /// Index of the node after this one's subtree.
    skip: u32,
    hi: [f32; 3],
    /// A leaf's items: `first << 3 | count` (count 1 to 7) into the ordered items; 0 for an
    /// inner node (its first child is the next node).
    items: u32,
}

const _: () = assert!(std::mem::size_of::<Node>() == 32 && LEAF_ITEMS < 8);

/// The part `[t_min, t_max]` of the line `origin + t dir`, prepared for box tests.
#[derive(Clone, Copy, Debug)]
pub(super) struct Line {
    origin: DVec3,
    inv_dir: DVec3,
    /// Per axis, whether the line is parallel to it (`inv_dir` infinite).
    parallel: [bool; 3],
    /// Per axis, whether the line runs towards lower values (it enters a box at its `hi`).
    negative: [bool; 3],
    /// No axis is parallel: the box test needs no special case.
    oblique: bool,
    pub(super) t_min: f64,
    pub(super) t_max: f64,
}

impl Line {
    /// The line through `origin` along `dir` (unit or not), from `t_min` to `t_max`.
    pub(super) fn new(origin: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Self {
        let inv_dir = dir.recip();
        let parallel = inv_dir.to_array().map(f64::is_infinite);
        Self {
            origin,
            inv_dir,
            parallel,
            negative: inv_dir.to_array().map(|i| i < 0.0),
            oblique: !parallel.contains(&true),
            t_min,
            t_max,
        }
    }

    /// [`Self::meets`] for an oblique line, unrolled and without branches: every product is
    /// finite, and each slab's ends are ordered by comparison. The same answer as
    /// [`Self::meets`] (the same products, the same maxima and minima).
    #[inline(always)]
    fn meets_oblique(&self, lo: &[f32; 3], hi: &[f32; 3]) -> bool {
        let slab = |a: usize| {
            let (o, inv) = (self.origin[a], self.inv_dir[a]);
            let t0 = (f64::from(lo[a]) - o) * inv;
            let t1 = (f64::from(hi[a]) - o) * inv;
            if t0 < t1 {
                (t0, t1)
            } else {
                (t1, t0)
            }
        };
        let max = |a: f64, b: f64| if a > b { a } else { b };
        let min = |a: f64, b: f64| if a < b { a } else { b };
        let ((n0, f0), (n1, f1), (n2, f2)) = (slab(0), slab(1), slab(2));
        let near = max(max(self.t_min, n0), max(n1, n2));
        let far = min(min(self.t_max, f0), min(f1, f2));
        near <= far
    }

    /// Whether the line's part meets the box `lo..hi` (the slab test; plain comparisons, as
    /// no product is NaN: the parallel axes are tested apart).
    #[inline]
    fn meets(&self, lo: &[f32; 3], hi: &[f32; 3]) -> bool {
        let (mut near, mut far) = (self.t_min, self.t_max);
        for a in 0..3 {
            let (b0, b1) = (f64::from(lo[a]), f64::from(hi[a]));
            let o = self.origin[a];
            if self.parallel[a] {
                if o < b0 || o > b1 {
                    return false;
                }
                continue;
            }
            let (enter, leave) = if self.negative[a] { (b1, b0) } else { (b0, b1) };
            let inv = self.inv_dir[a];
            let (t_enter, t_leave) = ((enter - o) * inv, (leave - o) * inv);
            if t_enter > near {
                near = t_enter;
            }
            if t_leave < far {
                far = t_leave;
            }
        }
        near <= far
    }
}

/// Items in leaf order under a flattened hierarchy of their boxes.
#[derive(Clone, Debug)]
pub(super) struct LineBvh<T> {
    nodes: Vec<Node>,
    items: Vec<T>,
}

/// One item's box, as a shape of the `bvh` crate's builder.
struct Shape {
    aabb: Aabb<f64, 3>,
    node_index: usize,
}

impl Bounded<f64, 3> for Shape {
    fn aabb(&self) -> Aabb<f64, 3> {
        self.aabb
    }
}

impl BHShape<f64, 3> for Shape {
    fn set_bh_node_index(&mut self, index: usize) {
        self.node_index = index;
    }
    fn bh_node_index(&self) -> usize {
        self.node_index
    }
}

impl<T: Copy> LineBvh<T> {
    /// The hierarchy over `items`, each with its box `lo..hi`, every box grown by `pad`.
    pub(super) fn build(items: &[(T, DVec3, DVec3)], pad: f64) -> Self {
        if items.is_empty() {
            return Self {
                nodes: Vec::new(),
                items: Vec::new(),
            };
        }
        let mut shapes: Vec<Shape> = items
            .iter()
            .map(|(_, lo, hi)| Shape {
                aabb: Aabb::with_bounds(point(*lo - pad), point(*hi + pad)),
                node_index: 0,
            })
            .collect();
        // The split of each node is the same whichever thread builds it: the tree is the
        // sequential build's.
        let bvh = Bvh::build_with_executor(&mut shapes, bvh::bvh::rayon_executor);
        let mut out = Flattening {
            tree: &bvh.nodes,
            shapes: &shapes,
            nodes: Vec::with_capacity(items.len()),
            order: Vec::with_capacity(items.len()),
        };
        let root = shapes
            .iter()
            .fold(Aabb::empty(), |all, s| all.join(&s.aabb));
        out.subtree(0, &root);
        let order = out.order;
        Self {
            nodes: out.nodes,
            items: order.iter().map(|i| items[*i as usize].0).collect(),
        }
    }

    /// The items, in leaf order.
    pub(super) fn items(&self) -> &[T] {
        &self.items
    }

    /// Calls `visit` with every item whose box the line's part meets (and maybe others near it).
    #[inline]
    pub(super) fn for_each_on(&self, line: &Line, visit: impl FnMut(&T)) {
        if line.oblique {
            self.walk(|n| line.meets_oblique(&n.lo, &n.hi), visit);
        } else {
            self.walk(|n| line.meets(&n.lo, &n.hi), visit);
        }
    }

    /// Calls `visit` with the items of every leaf whose box, and every box above it, `meets`.
    #[inline(always)]
    fn walk(&self, meets: impl Fn(&Node) -> bool, mut visit: impl FnMut(&T)) {
        let mut i = 0;
        while let Some(node) = self.nodes.get(i) {
            if !meets(node) {
                i = node.skip as usize;
                continue;
            }
            if node.items != 0 {
                let (first, count) = ((node.items >> 3) as usize, (node.items & 7) as usize);
                self.items[first..first + count].iter().for_each(&mut visit);
            }
            i += 1;
        }
    }

    /// The nearest hit along the line's part: `hit` gives an item's distance if the line hits
    /// it; boxes past the nearest hit found so far are skipped.
    pub(super) fn nearest<H>(
        &self,
        mut line: Line,
        mut hit: impl FnMut(&T) -> Option<(f64, H)>,
    ) -> Option<(f64, H)> {
        let mut best: Option<(f64, H)> = None;
        let mut i = 0;
        while let Some(node) = self.nodes.get(i) {
            let meets = if line.oblique {
                line.meets_oblique(&node.lo, &node.hi)
            } else {
                line.meets(&node.lo, &node.hi)
            };
            if !meets {
                i = node.skip as usize;
                continue;
            }
            if node.items != 0 {
                let (first, count) = ((node.items >> 3) as usize, (node.items & 7) as usize);
                for item in &self.items[first..first + count] {
                    if let Some((t, h)) = hit(item) {
                        if t <= line.t_max && best.as_ref().is_none_or(|b| t < b.0) {
                            line.t_max = t;
                            best = Some((t, h));
                        }
                    }
                }
            }
            i += 1;
        }
        best
    }
}

/// The depth-first flattening of a built `bvh` crate tree.
struct Flattening<'a> {
    tree: &'a [BvhNode<f64, 3>],
    shapes: &'a [Shape],
    nodes: Vec<Node>,
    /// Item indices in leaf order.
    order: Vec<u32>,
}

impl Flattening<'_> {
    /// Appends the subtree under tree node `index`, whose box is `aabb`.
    fn subtree(&mut self, index: usize, aabb: &Aabb<f64, 3>) {
        let at = self.nodes.len();
        let (lo, hi) = outward(aabb);
        self.nodes.push(Node {
            lo,
            skip: 0,
            hi,
            items: 0,
        });
        let first = self.order.len();
        if self.fits_in_leaf(index, LEAF_ITEMS).is_some() {
            self.collect(index);
            let count = self.order.len() - first;
            self.nodes[at].items = ((first as u32) << 3) | count as u32;
        } else if let BvhNode::Node {
            child_l_index,
            child_l_aabb,
            child_r_index,
            child_r_aabb,
            ..
        } = &self.tree[index]
        {
            self.subtree(*child_l_index, child_l_aabb);
            self.subtree(*child_r_index, child_r_aabb);
        }
        self.nodes[at].skip = self.nodes.len() as u32;
    }

    /// The item count under tree node `index` if it is at most `budget`.
    fn fits_in_leaf(&self, index: usize, budget: usize) -> Option<usize> {
        match &self.tree[index] {
            BvhNode::Leaf { .. } => (budget >= 1).then_some(1),
            BvhNode::Node {
                child_l_index,
                child_r_index,
                ..
            } => {
                let left = self.fits_in_leaf(*child_l_index, budget.checked_sub(1)?)?;
                let right = self.fits_in_leaf(*child_r_index, budget - left)?;
                Some(left + right)
            }
        }
    }

    /// Appends the items under tree node `index` to the order.
    fn collect(&mut self, index: usize) {
        match &self.tree[index] {
            BvhNode::Leaf { shape_index, .. } => {
                debug_assert_eq!(self.shapes[*shape_index].node_index, index);
                self.order.push(*shape_index as u32);
            }
            BvhNode::Node {
                child_l_index,
                child_r_index,
                ..
            } => {
                let (l, r) = (*child_l_index, *child_r_index);
                self.collect(l);
                self.collect(r);
            }
        }
    }
}

/// The box's corners in f32, rounded outwards.
fn outward(aabb: &Aabb<f64, 3>) -> ([f32; 3], [f32; 3]) {
    let lo = [0, 1, 2].map(|a| {
        let x = aabb.min[a];
        let f = x as f32;
        if f64::from(f) > x {
            step_down(f)
        } else {
            f
        }
    });
    let hi = [0, 1, 2].map(|a| {
        let x = aabb.max[a];
        let f = x as f32;
        if f64::from(f) < x {
            -step_down(-f)
        } else {
            f
        }
    });
    (lo, hi)
}

/// The largest f32 below finite `f` (`f32::next_down`, which needs Rust 1.86).
fn step_down(f: f32) -> f32 {
    if f == 0.0 {
        -f32::from_bits(1)
    } else if f > 0.0 {
        f32::from_bits(f.to_bits() - 1)
    } else {
        f32::from_bits(f.to_bits() + 1)
    }
}

fn point(v: DVec3) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Boxes of a jittered 3D lattice of small cubes, item = its index.
    fn cubes(n: usize) -> Vec<(u32, DVec3, DVec3)> {
        let mut out = Vec::new();
        let mut seed = 7u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            f64::from(seed >> 8) / f64::from(1u32 << 24)
        };
        for i in 0..n * n * n {
            let c = DVec3::new((i % n) as f64, ((i / n) % n) as f64, (i / (n * n)) as f64)
                + DVec3::new(next(), next(), next()) * 0.5;
            let half = 0.1 + 0.3 * next();
            out.push((i as u32, c - half, c + half));
        }
        out
    }

    /// The items whose padded box `line` meets, by brute force.
    fn brute(items: &[(u32, DVec3, DVec3)], line: &Line, pad: f64) -> Vec<u32> {
        let mut hits: Vec<u32> = items
            .iter()
            .filter(|(_, lo, hi)| meets_f64(line, *lo - pad, *hi + pad))
            .map(|(i, _, _)| *i)
            .collect();
        hits.sort_unstable();
        hits
    }

    /// The slab test as the tracer did it before, with NaN-aware min and max.
    fn meets_f64(line: &Line, lo: DVec3, hi: DVec3) -> bool {
        let (mut near, mut far) = (line.t_min, line.t_max);
        for a in 0..3 {
            let o = line.origin[a];
            if line.parallel[a] {
                if o < lo[a] || o > hi[a] {
                    return false;
                }
                continue;
            }
            let (t0, t1) = ((lo[a] - o) * line.inv_dir[a], (hi[a] - o) * line.inv_dir[a]);
            near = near.max(t0.min(t1));
            far = far.min(t0.max(t1));
            if near > far {
                return false;
            }
        }
        true
    }

    #[test]
    fn every_item_a_line_meets_is_visited() {
        let items = cubes(12);
        let pad = 1e-9;
        let bvh = LineBvh::build(&items, pad);
        assert_eq!(bvh.items().len(), items.len());
        let mut seed = 11u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            f64::from(seed >> 8) / f64::from(1u32 << 24)
        };
        // Random oblique segments through the lattice (the unrolled test's case).
        let random: Vec<Line> = (0..200)
            .map(|_| {
                let origin = DVec3::new(next(), next(), next()) * 12.0;
                let dir = (DVec3::new(next(), next(), next()) - 0.5).normalize();
                Line::new(origin, dir, -next() * 3.0, next() * 6.0)
            })
            .collect();
        let lines = [
            Line::new(DVec3::new(-1.0, 3.3, 4.1), DVec3::X, 0.0, 20.0),
            Line::new(DVec3::new(2.0, 2.0, -1.0), DVec3::Z, 1.0, 5.0),
            Line::new(
                DVec3::new(-1.0, -1.0, -1.0),
                DVec3::new(1.0, 1.1, 0.9).normalize(),
                f64::NEG_INFINITY,
                f64::INFINITY,
            ),
            Line::new(
                DVec3::new(5.5, 0.2, 7.0),
                DVec3::new(-0.3, 1.0, 0.2).normalize(),
                0.0,
                6.0,
            ),
        ];
        let mut met = 0;
        for line in lines.iter().chain(&random) {
            let expected = brute(&items, line, pad);
            let mut got = Vec::new();
            bvh.for_each_on(line, |i| got.push(*i));
            got.sort_unstable();
            // Every item the line meets is visited; the walk may visit others near it (leaves
            // hold up to four items, and a leaf's box is their union), but prunes the rest.
            for i in &expected {
                assert!(got.binary_search(i).is_ok(), "item {i} missed");
            }
            assert!(
                got.len() * 8 < items.len(),
                "{} of {} visited",
                got.len(),
                items.len()
            );
            met += usize::from(!expected.is_empty());
        }
        assert!(met > 100, "only {met} lines meet a box");
    }

    #[test]
    fn the_nearest_hit_is_the_nearest_box_entry() {
        let items = cubes(10);
        let bvh = LineBvh::build(&items, 0.0);
        let origin = DVec3::new(-2.0, 4.2, 4.3);
        let dir = DVec3::new(1.0, 0.05, -0.02).normalize();
        let line = Line::new(origin, dir, 0.0, f64::INFINITY);
        // "Hit" an item at its box's entry distance.
        let entry = |i: &u32| {
            let (_, lo, hi) = items[*i as usize];
            let probe = Line::new(origin, dir, 0.0, f64::INFINITY);
            meets_f64(&probe, lo, hi).then(|| {
                let t = [0, 1, 2]
                    .map(|a| {
                        let (t0, t1) = ((lo[a] - origin[a]) / dir[a], (hi[a] - origin[a]) / dir[a]);
                        t0.min(t1)
                    })
                    .into_iter()
                    .fold(0.0f64, f64::max);
                (t, *i)
            })
        };
        let best = bvh
            .nearest(line, entry)
            .expect("the line crosses the lattice");
        let brute = items
            .iter()
            .filter_map(|(i, _, _)| entry(i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        assert_eq!(best.1, brute.1);
        assert_eq!(best.0, brute.0);
    }

    #[test]
    fn step_down_is_the_next_f32_below() {
        for f in [1.0f32, -1.0, 0.0, 0.1, -3.5e-20, 1e30] {
            let d = step_down(f);
            assert!(d < f, "{f}");
            // Nothing lies between them: halfway rounds to one of the two.
            let mid = (f64::from(d) + f64::from(f)) / 2.0;
            assert!(mid as f32 == d || mid as f32 == f, "{f}");
        }
    }

    #[test]
    fn f32_corners_round_outwards() {
        let aabb = Aabb::with_bounds(
            Point3::new(0.1, -0.3, 1e-3),
            Point3::new(0.7, 1.0 / 3.0, 12345.678),
        );
        let (lo, hi) = outward(&aabb);
        for a in 0..3 {
            assert!(f64::from(lo[a]) <= aabb.min[a]);
            assert!(f64::from(hi[a]) >= aabb.max[a]);
        }
    }

    #[test]
    fn an_empty_set_has_nothing_to_visit() {
        let bvh = LineBvh::<u32>::build(&[], 0.0);
        let mut n = 0;
        bvh.for_each_on(&Line::new(DVec3::ZERO, DVec3::X, 0.0, 1.0), |_| n += 1);
        assert_eq!(n, 0);
        assert!(bvh
            .nearest(Line::new(DVec3::ZERO, DVec3::X, 0.0, 1.0), |_| Some((
                0.0,
                ()
            )))
            .is_none());
    }
}
