//! Scene 1 (Figure 1): a jelly cube with an off-centre spherical cavity.

use std::f64::consts::PI;

use vnm_bake::Mesh;

use super::revolve::{revolve, ProfilePoint};
use super::{push_vertex, Look, Medium, Optics, Scene, CLEAR};

/// Half the edge length of the jelly cube.
const CUBE_HALF: f64 = 0.05;
/// Grid cells along each cube edge (6 (n+1)² = 1,350 vertices).
const CUBE_CELLS: usize = 14;
/// Radius of the cavity.
const CAVITY_RADIUS: f64 = 0.03;
/// Centre of the cavity, slightly off the cube's centre.
const CAVITY_CENTRE: [f64; 3] = [0.008, 0.005, 0.0];
/// Segments around the cavity sphere.
const CAVITY_SEGMENTS: usize = 32;
/// Stacks from pole to pole of the cavity sphere (2 + 21·32 = 674 vertices).
const CAVITY_STACKS: usize = 22;

/// The scene of Figure 1: a jelly cube (0.1 m) containing an off-centre spherical cavity.
pub(super) fn cube_cavity_scene() -> Scene {
    Scene {
        name: "cube with cavity",
        object_name: "cube_with_cavity",
        file_name: "cube_cavity.glb",
        media: vec![
            Medium {
                name: "jelly",
                optics: Optics::Solid {
                    sigma_t: [18.0, 24.0, 36.0],
                    // Jelly scatters: the paper's diffuse translucency.
                    scatter: 1.0,
                    ior: 1.4,
                    attenuation_distance: 0.05,
                    thickness: 2.0 * CUBE_HALF,
                },
                look: Look {
                    roughness: 0.1,
                    ..CLEAR
                },
                mesh: subdivided_cube(CUBE_HALF, CUBE_CELLS),
            },
            Medium {
                name: "cavity",
                optics: Optics::Void,
                look: Look {
                    roughness: 0.0,
                    ..CLEAR
                },
                mesh: uv_sphere(CAVITY_CENTRE, CAVITY_RADIUS, CAVITY_SEGMENTS, CAVITY_STACKS),
            },
        ],
    }
}

/// Coordinate of grid line `i` of `n` across `[-half, half]`; the ends are exact, so faces that
/// share an edge share bit-identical vertices there.
fn grid_coordinate(half: f64, i: usize, n: usize) -> f64 {
    match i {
        0 => -half,
        _ if i == n => half,
        _ => -half + 2.0 * half * i as f64 / n as f64,
    }
}

/// An axis-aligned cube of half-edge `half` centred at the origin, each face an `n`×`n` grid
/// with its own vertices (flat normals); the faces meet at bit-identical edge vertices.
pub(super) fn subdivided_cube(half: f64, n: usize) -> Mesh {
    // (normal axis, sign, u axis, v axis) with u × v = outward normal.
    const FACES: [(usize, f64, usize, usize); 6] = [
        (0, 1.0, 1, 2),
        (0, -1.0, 2, 1),
        (1, 1.0, 2, 0),
        (1, -1.0, 0, 2),
        (2, 1.0, 0, 1),
        (2, -1.0, 1, 0),
    ];
    let mut mesh = Mesh::default();
    for (axis, sign, u, v) in FACES {
        let mut normal = [0.0; 3];
        normal[axis] = sign;
        let first = mesh.positions.len();
        for j in 0..=n {
            for i in 0..=n {
                let mut p = [0.0; 3];
                p[axis] = sign * half;
                p[u] = grid_coordinate(half, i, n);
                p[v] = grid_coordinate(half, j, n);
                push_vertex(&mut mesh, p, normal);
            }
        }
        let at = |i: usize, j: usize| (first + j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                mesh.triangles.push([a, b, c]);
                mesh.triangles.push([a, c, d]);
            }
        }
    }
    mesh
}

/// A UV sphere of `radius` around `centre` with `segments` around +y and `stacks` pole to pole.
fn uv_sphere(centre: [f64; 3], radius: f64, segments: usize, stacks: usize) -> Mesh {
    let meridian = (0..=stacks)
        .map(|i| {
            let phi = PI * i as f64 / stacks as f64;
            let (nr, ny) = (phi.sin(), -phi.cos());
            // Exact poles: sin(π) is not exactly zero.
            let r = if i == 0 || i == stacks {
                0.0
            } else {
                radius * nr
            };
            ProfilePoint {
                r,
                y: radius * ny,
                nr,
                ny,
            }
        })
        .collect();
    revolve(&[meridian], segments, centre)
}
