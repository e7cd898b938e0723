//! Small scenes built in code (for tests, benches and demos without asset files).

use glam::DVec3;
use vnm_bake::{Medium, Mesh, Scene};

pub use vnm_bake::shapes::icosphere;

/// An axis-aligned cube of edge `size` centred at `centre` with flat per-face normals.
pub fn cube(centre: DVec3, size: f64) -> Mesh {
    let mut mesh = Mesh::default();
    let h = size * 0.5;
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let mut n = DVec3::ZERO;
            n[axis] = sign;
            let (u, v) = {
                let mut u = DVec3::ZERO;
                let mut v = DVec3::ZERO;
                u[(axis + 1) % 3] = 1.0;
                v[(axis + 2) % 3] = 1.0;
                if sign < 0.0 {
                    (v, u)
                } else {
                    (u, v)
                }
            };
            let base = mesh.positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                mesh.positions.push(centre + (n + u * a + v * b) * h);
                mesh.normals.push(n.as_vec3());
            }
            mesh.triangles
                .extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
        }
    }
    mesh
}

fn medium(name: &str, mesh: Mesh, sigma_t: [f32; 3], ior: f32, is_void: bool) -> Medium {
    Medium {
        name: name.into(),
        mesh,
        sigma_t,
        ior,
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
    }
}
