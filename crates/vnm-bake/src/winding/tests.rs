//! Unit tests of the winding number: the tree against the exact sum of solid angles, the lattice
//! against the tree.

use glam::DVec3;

use super::{solid_angle, Side, WindingLattice, WindingTree};
use crate::mesh::Mesh;
use crate::shapes::icosphere;

fn triangles(mesh: &Mesh) -> Vec<[DVec3; 3]> {
    mesh.triangles
        .iter()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .collect()
}

/// Brute force: every triangle's solid angle.
fn exact(tris: &[[DVec3; 3]], p: DVec3) -> f64 {
    tris.iter().map(|t| solid_angle(t, p)).sum::<f64>() / (4.0 * std::f64::consts::PI)
}

#[test]
fn closed_sphere_is_one_inside_and_zero_outside() {
    let tris = triangles(&icosphere(DVec3::ZERO, 1.0, 3));
    let tree = WindingTree::new(tris.clone());
    for p in [
        DVec3::ZERO,
        DVec3::new(0.5, -0.3, 0.2),
        DVec3::new(0.0, 0.9, 0.0),
    ] {
        assert!((tree.winding_number(p) - 1.0).abs() < 0.01, "{p}");
    }
    for p in [
        DVec3::new(1.2, 0.0, 0.0),
        DVec3::splat(3.0),
        DVec3::new(0.0, -1.05, 0.0),
    ] {
        assert!(tree.winding_number(p).abs() < 0.01, "{p}");
    }
    // The far field agrees with the exact sum everywhere we look, near the surface too.
    let mut worst = 0.0f64;
    for i in 0..400 {
        let t = i as f64 * 0.37;
        let p = DVec3::new(t.sin(), (1.3 * t).cos(), (0.7 * t).sin()).normalize()
            * (0.02 + 0.005 * i as f64);
        worst = worst.max((tree.winding_number(p) - exact(&tris, p)).abs());
    }
    // Second-order terms at ratio 2: 0.0034 measured (module doc; the dipole alone at ratio 4
    // was 0.0082).
    assert!(worst < 0.005, "{worst}");
}

#[test]
fn a_hole_lowers_the_winding_number_by_its_solid_angle() {
    // Remove the triangles near the +y pole: seen from the centre the hole covers the solid
    // angle of a spherical cap; w(centre) = 1 - cap / 4 pi.
    let mesh = icosphere(DVec3::ZERO, 1.0, 3);
    let kept: Vec<[DVec3; 3]> = triangles(&mesh)
        .into_iter()
        .filter(|t| t.iter().any(|v| v.y < 0.8))
        .collect();
    let tree = WindingTree::new(kept.clone());
    let w = tree.winding_number(DVec3::ZERO);
    assert!((w - exact(&kept, DVec3::ZERO)).abs() < 0.01);
    assert!(w > 0.85 && w < 0.99, "{w}");
    assert!(tree.contains(DVec3::new(0.0, 0.5, 0.0)));
    assert!(!tree.contains(DVec3::new(0.0, 1.5, 0.0)));
}

/// Where the lattice answers, it agrees with the exact tree except within a small band of
/// `|w|` around 1/2 (the trilinear interpolation of smooth cells); it answers most points.
#[test]
fn the_lattice_agrees_with_the_tree_where_it_answers() {
    // A unit sphere with a 60-degree cap cut off around -y: a large hole, so much of the
    // inside is ambiguous.
    let mesh = icosphere(DVec3::ZERO, 1.0, 3);
    let tris: Vec<[DVec3; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .filter(|t| t.iter().map(|v| v.y).sum::<f64>() / 3.0 > -0.5)
        .collect();
    let tree = WindingTree::new(tris);
    let origin = DVec3::splat(-1.2);
    let lattice = WindingLattice::new(&tree, origin, 0.15, [16; 3]);
    assert!(lattice.split_cells() > 0);
    let (mut answered, mut wrong, mut worst) = (0, 0, 0.0f64);
    let n = 4000;
    for i in 0..n {
        let t = i as f64;
        let f = DVec3::new(
            (t * 0.618_034).fract(),
            (t * 0.754_877).fract(),
            (t * 0.569_840).fract(),
        );
        let p = origin + f * 2.4;
        let w = tree.winding_number(p).abs();
        if let Side::Known(inside) = lattice.side(p) {
            answered += 1;
            if inside != (w > 0.5) {
                wrong += 1;
                worst = worst.max((w - 0.5).abs());
            }
        }
    }
    eprintln!("answered {answered} of {n}, {wrong} wrong, worst |w| - 1/2 = {worst:.4}");
    assert!(answered > n * 3 / 4, "{answered}");
    // Measured: 2 of 4000 wrong, within 0.0035 of 1/2 (cells 0.15 across, radius 1).
    assert!(worst < 0.03, "{worst}");
    assert!(wrong * 100 < n, "{wrong}");
}
