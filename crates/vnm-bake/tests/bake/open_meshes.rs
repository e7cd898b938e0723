//! Open meshes against winding-number truth: a sphere with five holes cut out (a scan whose base
//! has holes) and an open-rim vessel with a separate lid. The truth is the tests' own brute-force
//! generalized winding number (tests/common/winding_truth.rs: every triangle's solid angle, no
//! tree), sampled every quarter voxel along each segment; the `exact` LUT must agree within a
//! voxel for at least 99.5 % of sampled pairs.

use crate::common::winding_truth::{self, triangles};
use crate::common::*;
use glam::DVec3;
use vnm_bake::{bake, LutMethod, Mesh};

/// Share of 300 sampled pairs whose exact LUT length is within one voxel of the truth, at `res`.
fn share_within_a_voxel(mesh: Mesh, res: u32, pairs: usize) -> f64 {
    let tris = triangles(&mesh);
    let s = scene(vec![medium("body", mesh, false)]);
    assert!(
        s.warnings.iter().any(|w| w.contains("winding number")),
        "{:?}",
        s.warnings
    );
    let b = bake(&s, &options(res, LutMethod::Exact)).unwrap();
    winding_truth::share_within_a_voxel(&b, &tris, &sample_pairs(b.surface_voxels.len(), pairs))
}

/// Asserts that at least 99.5 % of 300 sampled pairs of `mesh` at `res` are within a voxel of
/// the truth (printed as `what`).
fn assert_matches_truth(what: &str, mesh: Mesh, res: u32) {
    let share = share_within_a_voxel(mesh, res, 300);
    eprintln!("{what}: {:.2}% of pairs within a voxel", share * 100.0);
    assert!(share >= 0.995, "{what}: {share}");
}

/// A sphere with five holes of `hole_deg` around its base, as a scan's supports leave them.
fn sphere_with_holes(hole_deg: f64) -> Mesh {
    let centre = DVec3::new(0.08, -0.05, 0.03);
    let sphere = vnm_bake::shapes::icosphere(centre, 1.0, 3);
    let holes: Vec<DVec3> = (0..5)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 5.0;
            DVec3::new(0.6 * a.cos(), -0.8, 0.6 * a.sin()).normalize()
        })
        .collect();
    let mut mesh = sphere.clone();
    mesh.triangles.retain(|t| {
        let c = t
            .iter()
            .map(|i| sphere.positions[*i as usize])
            .sum::<DVec3>()
            / 3.0
            - centre;
        holes
            .iter()
            .all(|h| c.normalize().angle_between(*h) > hole_deg.to_radians())
    });
    assert!(mesh.triangles.len() < sphere.triangles.len());
    mesh
}

#[test]
fn sphere_with_five_holes_matches_winding_truth() {
    assert_matches_truth("sphere with 18 degree holes", sphere_with_holes(18.0), 16);
}

/// Holes of 28 degrees (a fifth of the base open): behind them `|w|` falls under 1/2 inside the
/// sphere, so chords that never cross the surface still leave and re-enter the inside. Measured
/// 99.67 % (crossing parity alone: 95.0 %; midpoints and two probes per piece: 96.0 %).
#[test]
fn sphere_with_large_holes_matches_winding_truth() {
    assert_matches_truth("sphere with 28 degree holes", sphere_with_holes(28.0), 16);
}

/// A cup (side and bottom, open rim) of radius 1 and height 2, and a separate lid disk just
/// inside the rim, outward wound.
fn vessel_with_lid() -> Mesh {
    let n = 48u32;
    let mut mesh = Mesh::default();
    let ring = |y: f64, r: f64| -> Vec<DVec3> {
        (0..n)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / n as f64;
                DVec3::new(r * a.cos(), y, r * a.sin())
            })
            .collect()
    };
    // Side: bottom ring 0..n, top ring n..2n.
    mesh.positions.extend(ring(0.0, 1.0));
    mesh.positions.extend(ring(2.0, 1.0));
    for k in 0..n {
        let (a, b) = (k, (k + 1) % n);
        mesh.triangles.push([a, n + b, b]);
        mesh.triangles.push([a, n + a, n + b]);
    }
    // Bottom: a fan facing -y.
    let bottom = mesh.positions.len() as u32;
    mesh.positions.push(DVec3::ZERO);
    for k in 0..n {
        mesh.triangles.push([bottom, k, (k + 1) % n]);
    }
    // Lid: a separate disk facing +y, slightly inside and below the rim.
    let lid = mesh.positions.len() as u32;
    mesh.positions.extend(ring(1.97, 0.97));
    mesh.positions.push(DVec3::new(0.0, 1.97, 0.0));
    let lid_centre = lid + n;
    for k in 0..n {
        mesh.triangles
            .push([lid_centre, lid + (k + 1) % n, lid + k]);
    }
    mesh
}

#[test]
fn open_rim_vessel_with_a_separate_lid_matches_winding_truth() {
    assert_matches_truth("vessel with lid", vessel_with_lid(), 16);
}

#[test]
fn a_single_open_sheet_warns_with_the_ambiguous_share() {
    // One sheet folded a little along z = 0, like a shallow roof: nowhere clearly inside (a
    // flat one is no medium at all: it is left out).
    let sheet = Mesh {
        positions: vec![
            DVec3::new(-1.0, 0.0, -1.0),
            DVec3::new(1.0, 0.0, -1.0),
            DVec3::new(1.0, 0.2, 0.0),
            DVec3::new(-1.0, 0.2, 0.0),
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(-1.0, 0.0, 1.0),
        ],
        normals: Vec::new(),
        triangles: vec![[0, 2, 1], [0, 3, 2], [3, 4, 2], [3, 5, 4]],
    };
    let share = vnm_bake::ambiguous_share(&sheet);
    assert!(share > vnm_bake::AMBIGUOUS_WARNING_SHARE, "{share}");
    let s = scene(vec![medium("sheet", sheet, false)]);
    let warning = s
        .warnings
        .iter()
        .find(|w| w.contains("ambiguous"))
        .expect("an ambiguity warning");
    assert!(
        warning.contains("test-scene") && warning.contains('%'),
        "{warning}"
    );
    // A closed mesh is nowhere ambiguous.
    let ball = vnm_bake::shapes::icosphere(DVec3::ZERO, 1.0, 2);
    assert!(vnm_bake::ambiguous_share(&ball) < 0.05);
}

/// A body with a spout, as the Newell teapot's pieces are: a sphere open at the top (a hole where
/// a lid would sit) and an open tube that cuts through its wall, from inside the sphere to
/// outside, both of one medium. Inside the sphere the tube's inside has `w` near 2 and steps to
/// 1 across the tube's wall (inside on both sides), and `w` passes 1/2 around both of the tube's
/// rims without a crossing. Before the lattice kept its rims' cells from being connected, took
/// the side of a crossing only where inside and outside corners meet, and let a piece take the
/// owner of the end it reaches first, the teapot itself (common-3d-test-models `teapot.obj`, not
/// bundled: it states no licence) had 21 of 300 pairs at res 40 more than a voxel off, worst 9.2
/// voxels; after, none (worst 0.21).
fn body_with_spout() -> Mesh {
    let centre = DVec3::ZERO;
    let sphere = vnm_bake::shapes::icosphere(centre, 1.0, 3);
    let mut mesh = sphere.clone();
    mesh.triangles.retain(|t| {
        let c = t
            .iter()
            .map(|i| sphere.positions[*i as usize])
            .sum::<DVec3>()
            / 3.0;
        c.normalize().angle_between(DVec3::Y) > 25f64.to_radians()
    });
    // The spout: a tube of radius 0.25 along a tilted axis from 0.4 inside to 1.8 outside.
    let axis = DVec3::new(1.0, 0.45, 0.2).normalize();
    let u = axis.cross(DVec3::Z).normalize();
    let v = axis.cross(u);
    let (n, rings) = (24u32, 8u32);
    let first = mesh.positions.len() as u32;
    for r in 0..=rings {
        let along = 0.4 + 1.4 * r as f64 / rings as f64;
        for k in 0..n {
            let a = k as f64 * std::f64::consts::TAU / n as f64;
            mesh.positions
                .push(axis * along + (u * a.cos() + v * a.sin()) * 0.25);
        }
    }
    for r in 0..rings {
        for k in 0..n {
            let (a, b) = (first + r * n + k, first + r * n + (k + 1) % n);
            let (c, d) = (a + n, b + n);
            // Outward wound: the tube's normal points away from its axis.
            mesh.triangles.push([a, b, d]);
            mesh.triangles.push([a, d, c]);
        }
    }
    mesh
}

#[test]
fn a_body_with_a_spout_cutting_into_it_matches_winding_truth() {
    assert_matches_truth("body with spout", body_with_spout(), 24);
}
