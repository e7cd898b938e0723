//! Brute-force winding-number truth for the inside/outside tests: every triangle's solid angle
//! (no tree, no far field), sampled densely along each segment.

use glam::DVec3;
use vnm_bake::{Bake, Mesh};

/// Brute-force generalized winding number of `tris` at `p` (Van Oosterom–Strackee).
pub fn winding(tris: &[[DVec3; 3]], p: DVec3) -> f64 {
    let omega: f64 = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| v - p);
            let (la, lb, lc) = (a.length(), b.length(), c.length());
            let det = a.dot(b.cross(c));
            2.0 * det.atan2(la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la)
        })
        .sum();
    omega / (4.0 * std::f64::consts::PI)
}

/// The triangles of `mesh` as vertex triples.
pub fn triangles(mesh: &Mesh) -> Vec<[DVec3; 3]> {
    mesh.triangles
        .iter()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .collect()
}

/// Length of `a -> b` where `inside(w)` holds for the winding number, midpoint samples at most
/// `step` apart (so the sampling error is at most `step / 2` per change of side).
pub fn truth_length_by(
    tris: &[[DVec3; 3]],
    a: DVec3,
    b: DVec3,
    step: f64,
    inside: impl Fn(f64) -> bool,
) -> f64 {
    let len = a.distance(b);
    let n = (len / step).ceil().max(1.0) as usize;
    let count = (0..n)
        .filter(|k| inside(winding(tris, a.lerp(b, (*k as f64 + 0.5) / n as f64))))
        .count();
    len * count as f64 / n as f64
}

/// Length of `a -> b` inside `tris` by the winding rule `|w| > 1/2`.
pub fn truth_length(tris: &[[DVec3; 3]], a: DVec3, b: DVec3, step: f64) -> f64 {
    truth_length_by(tris, a, b, step, |w| w.abs() > 0.5)
}

/// The endpoints the `exact` LUT is defined between: surface points moved 1e-4 voxel inside
/// along the outward normal (a path between two points of one face runs under it).
pub fn inner_point(bake: &Bake, i: usize) -> DVec3 {
    let inset = bake.grid.voxel_size * 1e-4;
    bake.surface_point(i) - glam::Vec3::from(bake.surface_normals[i]).as_dvec3() * inset
}

/// Share of `pairs` whose channel-0 LUT length is within one voxel of the winding truth of
/// `tris` (sampled every quarter voxel: at most an eighth of a voxel off per change of side).
pub fn share_within_a_voxel(bake: &Bake, tris: &[[DVec3; 3]], pairs: &[(usize, usize)]) -> f64 {
    let step = bake.grid.voxel_size / 4.0;
    let within = pairs
        .iter()
        .filter(|&&(i, j)| {
            let truth = truth_length(tris, inner_point(bake, i), inner_point(bake, j), step);
            (bake.lut.length(i, j, 0) as f64 - truth).abs() <= bake.grid.voxel_size
        })
        .count();
    within as f64 / pairs.len() as f64
}
