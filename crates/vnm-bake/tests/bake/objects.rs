//! Separate translucent objects (docs/DECISIONS.md, "Each separate translucent object gets its
//! own grid and bake"): media whose bounds meet are one object, and each object is a scene of its
//! own, baked with `res` voxels along its own longest axis.

use std::path::Path;

use glam::DVec3;
use vnm_bake::shapes::{cuboid, icosphere};
use vnm_bake::{bake, LutMethod, Medium, Scene};

use crate::common::{medium, options, scene};

/// A unit cube of `name` with its minimum corner at `x` on the x axis.
fn cube_at(name: &str, x: f64) -> Medium {
    medium(
        name,
        cuboid(DVec3::new(x, 0.0, 0.0), DVec3::new(x + 1.0, 1.0, 1.0), 1),
        false,
    )
}

/// Voxels labelled with medium `k` (0-based) in `labels`.
fn voxels_of(labels: &[u8], k: usize) -> usize {
    labels.iter().filter(|l| **l as usize == k + 1).count()
}

/// A unit cube and a ball 3 units beyond it: two objects, each on a grid of its own with 16
/// voxels along its longest axis; the grid over both gives each far fewer.
#[test]
fn disjoint_media_are_objects_baked_on_their_own_grids() {
    let whole = scene(vec![
        cube_at("jelly", 0.0),
        medium("ball", icosphere(DVec3::new(4.5, 0.5, 0.5), 0.5, 2), false),
    ]);
    assert!(
        whole.warnings.iter().all(|w| !w.contains("grid")),
        "no warning of a shared grid: {:?}",
        whole.warnings
    );
    let objects = whole.translucent_objects();
    let names: Vec<&str> = objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["jelly", "ball"]);
    for (object, medium) in objects.iter().zip(&whole.media) {
        assert_eq!(
            object.media,
            std::slice::from_ref(medium),
            "{}",
            object.name
        );
        assert!(object.opaque.is_empty() && object.lights.is_empty());
        assert!(object.cameras.is_empty() && object.warnings.is_empty());
    }

    let options = options(16, LutMethod::Exact);
    let shared = bake(&whole, &options).expect("bake the whole scene");
    assert_eq!(
        shared.grid,
        whole.grid(16).unwrap(),
        "Scene::grid is the bake's"
    );
    assert_eq!(shared.grid.dims[0], 16, "x is the scene's longest axis");
    for (k, object) in objects.iter().enumerate() {
        let own = bake(object, &options).expect("bake the object");
        assert_eq!(own.grid, object.grid(16).unwrap(), "{}", object.name);
        assert_eq!(
            own.grid.dims, [16; 3],
            "{}: 16 voxels along its own longest axis (all three: a cube, a ball)",
            object.name
        );
        // One unit across in voxels: 14.5 on its own grid, 16 / 4.5 voxels a unit on the shared one.
        let across_own = 1.0 / own.grid.voxel_size;
        let across_shared = 1.0 / shared.grid.voxel_size;
        assert!(
            across_own > 14.0 && across_shared < 4.0,
            "{}: {across_own} voxels across alone, {across_shared} on the shared grid",
            object.name
        );
        let (alone, together) = (voxels_of(&own.labels, 0), voxels_of(&shared.labels, k));
        assert!(
            alone > 20 * together && together > 0,
            "{}: {alone} voxels alone, {together} on the shared grid",
            object.name
        );
        assert_eq!(own.media.len(), 1);
        assert_eq!(own.media[0].name, object.media[0].name);
    }
}

/// A ball with juice inside (overlapping media) is one object, both media in file order, and
/// keeps the scene's name, so its bake is the scene's.
#[test]
fn a_ball_with_juice_inside_stays_one_object() {
    let mut juice = vnm_bake::scenes::nested_spheres();
    juice.media.swap(0, 1);
    for whole in [vnm_bake::scenes::nested_spheres(), juice] {
        let whole = whole.validate(Path::new("juice")).expect("valid");
        let objects = whole.translucent_objects();
        assert_eq!(objects.len(), 1);
        let object = &objects[0];
        assert_eq!(object.name, "nested spheres");
        assert_eq!(object.media, whole.media, "every medium, in file order");
        let options = options(8, LutMethod::Exact);
        let (own, all) = (
            bake(object, &options).unwrap(),
            bake(&whole, &options).unwrap(),
        );
        assert_eq!((own.grid, &own.labels), (all.grid, &all.labels));
    }
}

/// Objects are named after their first non-void medium, `-2`, `-3`, ... where names would
/// repeat (never taking a name another object has of its own); a void medium apart from every
/// other one is no object, with a warning.
#[test]
fn objects_get_unique_names() {
    let hole = |name: &str, x: f64| {
        medium(
            name,
            icosphere(DVec3::new(x + 0.5, 0.5, 0.5), 0.25, 1),
            true,
        )
    };
    let whole = scene(vec![
        cube_at("ball", 0.0),
        cube_at("ball", 3.0),
        hole("hole", 6.0),
        cube_at("ball", 6.0),
        cube_at("ball-2", 9.0),
        cube_at("ball", 12.0),
        hole("stray", 15.0),
    ]);
    let objects = whole.translucent_objects();
    let names: Vec<&str> = objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["ball", "ball-3", "ball-4", "ball-2", "ball-5"]);
    let media: Vec<Vec<&str>> = objects
        .iter()
        .map(|o| o.media.iter().map(|m| m.name.as_str()).collect())
        .collect();
    assert_eq!(media[2], ["hole", "ball"], "the cavity joins its cube");
    assert!(
        whole
            .warnings
            .iter()
            .any(|w| w.contains("void medium (\"stray\")") && w.contains("not baked")),
        "{:?}",
        whole.warnings
    );
    assert!(
        !whole.warnings.iter().any(|w| w.contains("\"hole\"")),
        "{:?}",
        whole.warnings
    );
}

/// Media whose bounds do not meet are separate objects; a cavity inside its cube, and media
/// overlapping through a third, are one object.
#[test]
fn media_whose_bounds_meet_are_one_object() {
    let medium = |name: &str, lo: [f64; 3], hi: [f64; 3]| Medium {
        name: name.into(),
        mesh: cuboid(DVec3::from(lo), DVec3::from(hi), 1),
        sigma_t: [1.0; 3],
        ior: 1.5,
        roughness: 0.5,
        scatter: vnm_bake::DEFAULT_SCATTER,
        is_void: false,
    };
    let scene = |media| {
        Scene {
            name: "groups".into(),
            media,
            ..Default::default()
        }
        .validate(Path::new("groups.toml"))
        .expect("valid")
    };
    let apart = scene(vec![
        medium("jelly", [0.0; 3], [1.0; 3]),
        medium("ball", [3.0, 0.0, 0.0], [4.0, 1.0, 1.0]),
    ]);
    assert_eq!(apart.medium_groups(), vec![vec![0], vec![1]]);
    assert_eq!(apart.translucent_objects().len(), 2);
    assert!(apart.warnings.is_empty(), "{:?}", apart.warnings);
    // A bridge between them makes one object of all three.
    let bridged = scene(vec![
        medium("jelly", [0.0; 3], [1.0; 3]),
        medium("ball", [3.0, 0.0, 0.0], [4.0, 1.0, 1.0]),
        medium("bridge", [0.5, 0.0, 0.0], [3.5, 0.5, 0.5]),
    ]);
    assert_eq!(bridged.medium_groups(), vec![vec![0, 1, 2]]);
    let objects = bridged.translucent_objects();
    assert_eq!(objects.len(), 1);
    assert_eq!(objects[0].name, "groups");
    let cube = vnm_bake::scenes::cube_cavity(true)
        .validate(Path::new("cube"))
        .expect("valid");
    assert_eq!(cube.medium_groups().len(), 1);
    assert_eq!(cube.translucent_objects()[0].media, cube.media);
}

/// A tilted quad (a thin-walled pane of glass, as glTF's transmission without volume gives
/// one) encloses no volume: it is left out with a warning naming it, and the cube beside it
/// is the one object; a scene of only such sheets is refused.
#[test]
fn a_flat_sheet_is_left_out_with_a_warning() {
    let corner = |u: f64, v: f64| DVec3::new(3.0 + u, u * 0.5 + v * 0.25, v);
    let pane = vnm_bake::Mesh {
        positions: vec![
            corner(0.0, 0.0),
            corner(1.0, 0.0),
            corner(1.0, 1.0),
            corner(0.0, 1.0),
        ],
        normals: Vec::new(),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    };
    let s = scene(vec![
        cube_at("jelly", 0.0),
        medium("pane", pane.clone(), false),
    ]);
    assert_eq!(s.media.len(), 1, "the pane is left out");
    assert_eq!(s.media[0].name, "jelly");
    assert!(
        s.warnings
            .iter()
            .any(|w| w.starts_with("medium \"pane\": its mesh is a flat sheet")),
        "{:?}",
        s.warnings
    );
    assert_eq!(s.translucent_objects().len(), 1);
    let alone = Scene {
        name: "panes".into(),
        media: vec![medium("pane", pane, false)],
        ..Default::default()
    };
    let e = alone
        .validate(Path::new("panes.gltf"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("panes.gltf") && e.contains("flat sheet"), "{e}");
}

/// One medium in two pieces far apart (one glTF material on two cubes) is two objects, each
/// with its own piece on its own grid; pieces whose bounds meet (a cube with a smaller one
/// inside) keep the medium whole, its mesh as given.
#[test]
fn a_medium_in_separate_pieces_is_an_object_per_piece() {
    let mut two = cuboid(DVec3::ZERO, DVec3::ONE, 1);
    two.append(&cuboid(
        DVec3::new(5.0, 0.0, 0.0),
        DVec3::new(5.5, 0.5, 0.5),
        1,
    ));
    let s = scene(vec![medium("glass", two, false)]);
    let objects = s.translucent_objects();
    let names: Vec<&str> = objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["glass", "glass-2"]);
    let bounds: Vec<_> = objects
        .iter()
        .map(|o| o.media[0].mesh.bounds().unwrap())
        .collect();
    assert_eq!(bounds[0], (DVec3::ZERO, DVec3::ONE));
    assert_eq!(
        bounds[1],
        (DVec3::new(5.0, 0.0, 0.0), DVec3::new(5.5, 0.5, 0.5))
    );
    for o in &objects {
        assert_eq!(o.media[0].mesh.triangles.len(), 12, "one cube each");
        let b = bake(o, &options(8, LutMethod::Exact)).unwrap();
        assert_eq!(*b.grid.dims.iter().max().unwrap(), 8, "its own grid");
    }
    let mut nested = cuboid(DVec3::ZERO, DVec3::ONE, 1);
    nested.append(&cuboid(DVec3::splat(0.25), DVec3::splat(0.75), 1));
    let s = scene(vec![medium("shell", nested, false)]);
    let objects = s.translucent_objects();
    assert_eq!(objects.len(), 1);
    assert_eq!(objects[0].media[0].mesh, s.media[0].mesh, "kept whole");
}
