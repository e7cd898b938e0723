//! The hierarchical generalized winding number of one triangle soup (the winding module's doc
//! says how, and how accurately).

use glam::DVec3;

/// A cluster is far when its centre is this many radii from the query point.
pub const FAR_FIELD_RATIO: f64 = 2.0;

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
    /// The far field's first- and second-order moments about `centre`.
    moments: Moments,
    /// Leaf: triangle range; inner: children.
    children: Children,
}

/// A cluster's moments about its centre `c` for the far field's Taylor terms (after Barill et
/// al. 2018), each triangle `t` with area vector `A_t`, centroid offset `d_t = x_t - c` and
/// vertex offsets `v - c`:
/// - `first[i][j] = sum_t A_t,i d_t,j`,
/// - `second[i][jk] = sum_t A_t,i / 12 (sum_v (v - c)_j (v - c)_k + 9 d_t,j d_t,k)`, the `jk`
///   pairs packed as xx, yy, zz, xy, xz, yz (the exact second moment of each triangle over its
///   area, times its unit normal).
#[derive(Clone, Copy, Default)]
struct Moments {
    first: [[f64; 3]; 3],
    second: [[f64; 6]; 3],
}

/// The packed index of the symmetric pair `(j, k)` in [`Moments::second`].
const PAIR: [[usize; 3]; 3] = [[0, 3, 4], [3, 1, 5], [4, 5, 2]];

impl Moments {
    /// The moments of `triangles` about `centre`.
    fn of(triangles: &[[DVec3; 3]], centre: DVec3) -> Self {
        let mut m = Self::default();
        for [a, b, c] in triangles {
            let area = ((*b - *a).cross(*c - *a) * 0.5).to_array();
            let d = ((*a + *b + *c) / 3.0 - centre).to_array();
            let v = [*a, *b, *c].map(|v| (v - centre).to_array());
            let mut outer = [0.0; 6];
            for j in 0..3 {
                for k in j..3 {
                    outer[PAIR[j][k]] = (v[0][j] * v[0][k]
                        + v[1][j] * v[1][k]
                        + v[2][j] * v[2][k]
                        + 9.0 * d[j] * d[k])
                        / 12.0;
                }
            }
            for ((first, second), a) in m.first.iter_mut().zip(&mut m.second).zip(area) {
                for (f, d) in first.iter_mut().zip(d) {
                    *f += a * d;
                }
                for (s, o) in second.iter_mut().zip(outer) {
                    *s += a * o;
                }
            }
        }
        m
    }

    /// The first- and second-order terms of the cluster's solid angle seen from `r = c - p`
    /// at distance `dist`: the Taylor terms of `sum_t integral n . (x - p) / |x - p|^3 dA`
    /// about the centre.
    fn terms(&self, r: DVec3, dist: f64) -> f64 {
        let r = r.to_array();
        let inv2 = 1.0 / (dist * dist);
        let inv3 = inv2 / dist;
        let inv5 = inv3 * inv2;
        let inv7 = inv5 * inv2;
        // First order: J_ij N_ij, J = I / |r|^3 - 3 r r^T / |r|^5.
        let (mut trace, mut rnr) = (0.0, 0.0);
        for i in 0..3 {
            trace += self.first[i][i];
            for j in 0..3 {
                rnr += r[i] * self.first[i][j] * r[j];
            }
        }
        let first = trace * inv3 - 3.0 * rnr * inv5;
        // Second order: H_ijk S_ijk / 2, H = -3 (d_ij r_k + d_ik r_j + d_jk r_i) / |r|^5
        // + 15 r_i r_j r_k / |r|^7.
        let (mut mixed, mut traced, mut cubic) = (0.0, 0.0, 0.0);
        for i in 0..3 {
            let s = &self.second[i];
            for k in 0..3 {
                mixed += r[k] * s[PAIR[i][k]];
            }
            traced += r[i] * (s[0] + s[1] + s[2]);
            let mut rsr = 0.0;
            for j in 0..3 {
                for k in 0..3 {
                    rsr += r[j] * s[PAIR[j][k]] * r[k];
                }
            }
            cubic += r[i] * rsr;
        }
        let second = 0.5 * (-3.0 * (2.0 * mixed + traced) * inv5 + 15.0 * cubic * inv7);
        first + second
    }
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
            moments: Moments::of(tris, centre),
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
                // The cluster's dipole (its area vector at its centre) and the Taylor terms of
                // its moments.
                omega +=
                    node.area_vector.dot(d) / (dist * dist * dist) + node.moments.terms(d, dist);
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
