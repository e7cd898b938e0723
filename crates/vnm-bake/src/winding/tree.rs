//! The hierarchical generalized winding number of one triangle soup (the winding module's doc
//! says how, and how accurately).

use glam::DVec3;

/// A cluster is far when its centre is this many radii from the query point.
pub const FAR_FIELD_RATIO: f64 = 4.0;

/// Triangles per leaf.
const LEAF_SIZE: usize = 8;

/// One cluster of the tree.
struct Node {
    /// Area-weighted centroid.
    centre: DVec3,
    /// Largest distance from `centre` to a vertex of the cluster.
    radius: f64,
    /// `sum_t (b - a) x (c - a) / 2` over the cluster.
    area_vector: DVec3,
    /// Leaf: triangle range; inner: children.
    children: Children,
}

enum Children {
    Leaf(std::ops::Range<usize>),
    Inner(usize, usize),
}

/// A mesh ready for fast winding-number queries.
pub struct WindingTree {
    pub(super) triangles: Vec<[DVec3; 3]>,
    nodes: Vec<Node>,
}

/// The solid angle of triangle `t` seen from `p` (signed: positive when `p` is behind its
/// counter-clockwise face).
pub fn solid_angle(t: &[DVec3; 3], p: DVec3) -> f64 {
    let [a, b, c] = t.map(|v| v - p);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let det = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * det.atan2(den)
}

impl WindingTree {
    /// The tree over `triangles`.
    pub fn new(triangles: Vec<[DVec3; 3]>) -> Self {
        let mut tree = Self {
            triangles,
            nodes: Vec::new(),
        };
        let n = tree.triangles.len();
        if n > 0 {
            tree.build(0..n);
        }
        tree
    }

    /// Builds the node over `range` (reordering the triangles in place); returns its index.
    fn build(&mut self, range: std::ops::Range<usize>) -> usize {
        let tris = &self.triangles[range.clone()];
        let mut area_vector = DVec3::ZERO;
        let (mut weighted, mut area_sum) = (DVec3::ZERO, 0.0);
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for [a, b, c] in tris {
            let cross = (*b - *a).cross(*c - *a) * 0.5;
            let area = cross.length();
            area_vector += cross;
            let centroid = (*a + *b + *c) / 3.0;
            weighted += centroid * area;
            area_sum += area;
            lo = lo.min(centroid);
            hi = hi.max(centroid);
        }
        let centre = if area_sum > 0.0 {
            weighted / area_sum
        } else {
            (lo + hi) * 0.5
        };
        let radius = tris
            .iter()
            .flatten()
            .map(|v| v.distance(centre))
            .fold(0.0, f64::max);
        let index = self.nodes.len();
        self.nodes.push(Node {
            centre,
            radius,
            area_vector,
            children: Children::Leaf(range.clone()),
        });
        if range.len() > LEAF_SIZE {
            let axis = (hi - lo).max_position();
            let key = |t: &[DVec3; 3]| (t[0][axis] + t[1][axis] + t[2][axis]) / 3.0;
            let mid = range.start + range.len() / 2;
            self.triangles[range.clone()]
                .select_nth_unstable_by(mid - range.start, |x, y| key(x).total_cmp(&key(y)));
            let left = self.build(range.start..mid);
            let right = self.build(mid..range.end);
            self.nodes[index].children = Children::Inner(left, right);
        }
        index
    }

    /// The generalized winding number at `p`.
    pub fn winding_number(&self, p: DVec3) -> f64 {
        if self.nodes.is_empty() {
            return 0.0;
        }
        let mut omega = 0.0;
        let mut stack = Vec::with_capacity(64);
        stack.push(0usize);
        while let Some(i) = stack.pop() {
            let node = &self.nodes[i];
            let d = node.centre - p;
            let dist = d.length();
            if dist > FAR_FIELD_RATIO * node.radius {
                // The cluster as one dipole: its area vector at its centre.
                omega += node.area_vector.dot(d) / (dist * dist * dist);
                continue;
            }
            match &node.children {
                Children::Leaf(range) => {
                    omega += self.triangles[range.clone()]
                        .iter()
                        .map(|t| solid_angle(t, p))
                        .sum::<f64>();
                }
                Children::Inner(l, r) => {
                    stack.push(*l);
                    stack.push(*r);
                }
            }
        }
        omega / (4.0 * std::f64::consts::PI)
    }

    /// Whether `p` is inside: `|w(p)| > 1/2` (the sign only says how the mesh is wound).
    pub fn contains(&self, p: DVec3) -> bool {
        self.winding_number(p).abs() > 0.5
    }
}
