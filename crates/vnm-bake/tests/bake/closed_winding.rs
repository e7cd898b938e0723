//! Closed meshes that self-intersect or cover a region twice, against brute-force winding truth
//! (tests/common/winding_truth.rs): inside is `|w| > 1/2`, so a doubly covered region (`w = 2`)
//! is inside, where crossing parity would read it as outside. Oriented closed meshes decide by
//! the signed count of crossings along each line, which is their winding number exactly.

use crate::common::winding_truth::{self, triangles, winding};
use crate::common::*;
use glam::DVec3;
use vnm_bake::{bake, LutMethod, Mesh};

/// Appends `other`'s triangles to `mesh` (one mesh, no shared vertices).
fn merge(mut mesh: Mesh, other: &Mesh) -> Mesh {
    let base = mesh.positions.len() as u32;
    mesh.positions.extend(&other.positions);
    mesh.triangles
        .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    mesh.normals.clear();
    mesh
}

/// A box bent around the y axis through 400 degrees, rising and widening as it turns, so that
/// its last 40 degrees run through its first (`w = -2` there: the bend reverses the winding,
/// which `|w|` ignores) and its end caps cut through its walls.
fn coil() -> Mesh {
    let mut mesh = cuboid(DVec3::new(0.0, -0.3, 0.7), DVec3::new(1.0, 0.3, 1.3), 16);
    let turn = 400f64.to_radians();
    for p in &mut mesh.positions {
        let theta = p.x * turn;
        let grow = theta / std::f64::consts::TAU;
        let r = p.z * (1.0 + 0.15 * grow);
        *p = DVec3::new(r * theta.cos(), p.y + 0.1 * grow, r * theta.sin());
    }
    mesh.normals.clear();
    mesh
}

/// Bakes `mesh` at res 16 and checks 300 sampled pairs against the winding truth; returns the
/// shares within a voxel of the truth for the bake and for crossing parity (odd `w`).
fn check(mesh: Mesh, doubly_covered: DVec3) -> (f64, f64) {
    let tris = triangles(&mesh);
    assert!(
        winding(&tris, doubly_covered).abs() > 1.5,
        "{doubly_covered} is not covered twice"
    );
    let s = scene(vec![medium("body", mesh, false)]);
    assert!(
        !s.warnings.iter().any(|w| w.contains("open")),
        "{:?}",
        s.warnings
    );
    let b = bake(&s, &options(16, LutMethod::Exact)).unwrap();
    // The doubly covered voxel is labelled inside.
    let v = b.grid.voxel_of(doubly_covered).unwrap();
    assert_eq!(b.labels[b.grid.linear(v)], 1, "label at {doubly_covered}");
    let pairs = sample_pairs(b.surface_voxels.len(), 300);
    let share = winding_truth::share_within_a_voxel(&b, &tris, &pairs);
    // What parity would give: inside where the winding number is odd.
    let step = b.grid.voxel_size / 4.0;
    let parity_within = pairs
        .iter()
        .filter(|&&(i, j)| {
            let (p, q) = (
                winding_truth::inner_point(&b, i),
                winding_truth::inner_point(&b, j),
            );
            let odd = |w: f64| (w.round() as i64) % 2 != 0;
            let parity = winding_truth::truth_length_by(&tris, p, q, step, odd);
            let truth = winding_truth::truth_length(&tris, p, q, step);
            (parity - truth).abs() <= b.grid.voxel_size
        })
        .count() as f64
        / pairs.len() as f64;
    (share, parity_within)
}

#[test]
fn two_overlapping_cubes_in_one_mesh_are_their_union() {
    let mesh = merge(
        cuboid(DVec3::ZERO, DVec3::ONE, 2),
        &cuboid(DVec3::splat(0.5), DVec3::splat(1.5), 2),
    );
    let (share, parity) = check(mesh, DVec3::splat(0.75));
    eprintln!(
        "overlapping cubes: {:.2}% of pairs within a voxel (parity: {:.2}%)",
        share * 100.0,
        parity * 100.0
    );
    assert!(share >= 0.995, "{share}");
    // The test can tell: parity misses the doubly covered cube on many pairs.
    assert!(parity < 0.95, "{parity}");
}

#[test]
fn a_self_intersecting_coil_is_inside_where_it_winds() {
    // 20 degrees into the coil, mid-height of the overlap, mid-radius of both turns.
    let theta = 20f64.to_radians();
    let p = DVec3::new(1.1 * theta.cos(), 0.05, 1.1 * theta.sin());
    let (share, parity) = check(coil(), p);
    eprintln!(
        "self-intersecting coil: {:.2}% of pairs within a voxel (parity: {:.2}%)",
        share * 100.0,
        parity * 100.0
    );
    assert!(share >= 0.995, "{share}");
    assert!(parity < 0.995, "{parity}");
}

#[test]
fn the_union_of_two_cubes_matches_its_analytic_chords() {
    // Independent of any winding number: the union's chord is A + B - (A and B).
    let (a, b, both) = (
        (DVec3::ZERO, DVec3::ONE),
        (DVec3::splat(0.5), DVec3::splat(1.5)),
        (DVec3::splat(0.5), DVec3::ONE),
    );
    let mesh = merge(cuboid(a.0, a.1, 2), &cuboid(b.0, b.1, 2));
    let bk = bake(
        &scene(vec![medium("body", mesh, false)]),
        &options(16, LutMethod::Exact),
    )
    .unwrap();
    let pairs = sample_pairs(bk.surface_voxels.len(), 2000);
    let errors = lut_errors_voxels(&bk, &pairs, |p, q| {
        vec![
            chord_in_box(p, q, a.0, a.1) + chord_in_box(p, q, b.0, b.1)
                - chord_in_box(p, q, both.0, both.1),
        ]
    });
    let (median, p99) = (percentile(&errors[0], 0.5), percentile(&errors[0], 0.99));
    eprintln!("union of cubes vs analytic: median {median:.4} voxel, p99 {p99:.4}");
    // U16 quantization and the 1e-4 voxel inward nudge of the endpoints.
    assert!(median < 0.01 && p99 < 0.05, "{median} {p99}");
}

#[test]
fn a_closed_mesh_with_a_flipped_triangle_warns_and_keeps_parity() {
    let mut cube = cuboid(DVec3::ZERO, DVec3::ONE, 2);
    cube.triangles[0].swap(1, 2);
    let s = scene(vec![medium("body", cube, false)]);
    assert!(
        s.warnings.iter().any(|w| w.contains("flipped")),
        "{:?}",
        s.warnings
    );
    // Parity ignores orientation: the cube's chords are still exact.
    let b = bake(&s, &options(12, LutMethod::Exact)).unwrap();
    let pairs = sample_pairs(b.surface_voxels.len(), 500);
    let errors = lut_errors_voxels(&b, &pairs, |p, q| {
        vec![chord_in_box(p, q, DVec3::ZERO, DVec3::ONE)]
    });
    assert!(
        percentile(&errors[0], 0.99) < 0.05,
        "{:?}",
        percentile(&errors[0], 0.99)
    );
}

/// FNV-1a (64 bit) of `bytes`.
fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Closed, oriented, non-self-intersecting meshes bake exactly as they did with crossing
/// parity: the hashes are of the labels and LUT bytes that the parity code (main at 5dd420f,
/// `vnm bake assets/<name> --res 12 --method exact`) wrote.
#[test]
fn bundled_closed_meshes_bake_as_with_parity() {
    for (name, labels, lut) in [
        (
            "cube_cavity.glb",
            0x3f05_261e_8527_b7bd,
            0xfb7a_4d93_7350_b150u64,
        ),
        (
            "bottle_wine.glb",
            0x8722_599b_a556_36a5,
            0xfa9f_def0_a34c_a02d,
        ),
    ] {
        let b = bake_bundled(name, &options(12, LutMethod::Exact));
        let vnm_bake::LutData::U16(data) = &b.lut.data else {
            panic!("{name}: not a U16 LUT");
        };
        assert_eq!(fnv1a(b.labels.iter().copied()), labels, "{name} labels");
        assert_eq!(
            fnv1a(data.iter().flat_map(|v| v.to_le_bytes())),
            lut,
            "{name} LUT"
        );
    }
}
