//! Small scenes built in code from [`crate::shapes`] (for tests, benches and demos without asset
//! files). Like a freshly imported scene they are not yet validated: pass them through
//! [`Scene::validate`] before baking.

use glam::DVec3;

use crate::mesh::Mesh;
use crate::scene::{Medium, Scene};
use crate::shapes::{cube, icosphere};

fn medium(name: &str, mesh: Mesh, sigma_t: [f32; 3], ior: f32, is_void: bool) -> Medium {
    Medium {
        name: name.into(),
        mesh,
        sigma_t,
        ior,
        roughness: crate::scene::DEFAULT_ROUGHNESS,
        scatter: crate::scene::DEFAULT_SCATTER,
        is_void,
    }
}

/// A unit jelly cube (sigma_t 2, 3, 4; ior 1.4), with a centred spherical void of radius 0.3
/// when `cavity`.
pub fn cube_cavity(cavity: bool) -> Scene {
    let mut media = vec![medium(
        "jelly",
        cube(DVec3::ZERO, 1.0),
        [2.0, 3.0, 4.0],
        1.4,
        false,
    )];
    if cavity {
        media.push(medium(
            "cavity",
            icosphere(DVec3::ZERO, 0.3, 2),
            [0.0; 3],
            1.0,
            true,
        ));
    }
    Scene {
        name: if cavity {
            "cube with cavity"
        } else {
            "solid cube"
        }
        .into(),
        media,
        warnings: vec![],
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
}

/// A glass sphere (radius 0.5) holding a smaller wine sphere: two channels.
pub fn nested_spheres() -> Scene {
    Scene {
        name: "nested spheres".into(),
        media: vec![
            medium(
                "glass",
                icosphere(DVec3::ZERO, 0.5, 2),
                [0.5, 0.5, 0.5],
                1.5,
                false,
            ),
            medium(
                "wine",
                icosphere(DVec3::new(0.05, 0.0, 0.0), 0.3, 2),
                [4.0, 12.0, 10.0],
                1.33,
                false,
            ),
        ],
        warnings: vec![],
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
}
