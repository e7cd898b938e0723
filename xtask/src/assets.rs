//! Procedural generation of the paper's two bundled scenes as binary glTF 2.0 (`.glb`) files.
//!
//! - `cube_cavity.glb` (Figure 1): a jelly cube with an off-centre spherical cavity.
//! - `bottle_wine.glb` (Figure 2): a glass bottle, red wine, an air pocket and a cork.
//!
//! Conventions (DESIGN.md §2): right-handed, +y up, metres. Every mesh primitive is a closed,
//! watertight, outward-oriented triangle surface whose material is its medium; the order of the
//! primitives is the painter's order (later media override earlier ones where they overlap).
//! Each material carries `KHR_materials_volume` (so that
//! `sigma_t = -ln(attenuationColor) / attenuationDistance`), `KHR_materials_ior`,
//! `KHR_materials_transmission`, and `extras.vnm` with the exact `sigma_t` or `void: true`.
//!
//! Every surface is checked (closed, consistently oriented, positive volume, no degenerate
//! triangle) before anything is written, and the output is byte-identical across runs.

use std::collections::{BTreeMap, HashMap};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::Path;

use anyhow::{bail, ensure, Context, Result};
use gltf_json as json;
use json::validation::{Checked::Valid, USize64};

/// Writes `cube_cavity.glb` and `bottle_wine.glb` into `out_dir` (created if missing), after
/// checking that every surface is closed, and prints what each file holds.
pub(crate) fn generate(out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("creating asset folder {}", out_dir.display()))?;
    for scene in [cube_cavity_scene(), bottle_wine_scene()] {
        let path = out_dir.join(scene.file_name);
        println!("{} ({}):", path.display(), scene.name);
        for medium in &scene.media {
            let stats = check_closed_surface(&medium.mesh)
                .with_context(|| format!("{}: medium {}", scene.name, medium.name))?;
            println!(
                "  {:<6} {:>5} vertices ({} welded), {:>5} triangles, closed, volume {:.3e} m³",
                medium.name,
                medium.mesh.positions.len(),
                stats.welded_vertices,
                medium.mesh.triangles.len(),
                stats.volume,
            );
        }
        let bytes = encode_glb(&scene)?;
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Scene description
// ---------------------------------------------------------------------------------------------

/// A scene to write: media in painter's order.
struct Scene {
    /// Human-readable scene name.
    name: &'static str,
    /// Name of the single node and mesh holding all media.
    object_name: &'static str,
    /// File name of the `.glb` inside the output folder.
    file_name: &'static str,
    /// Media in painter's order: later ones override earlier ones where they overlap.
    media: Vec<Medium>,
}

/// One medium: a closed surface, its optics and its look in ordinary glTF viewers.
struct Medium {
    /// Medium (and material) name.
    name: &'static str,
    /// What the renderer needs.
    optics: Optics,
    /// What ordinary glTF viewers need.
    look: Look,
    /// The closed boundary surface.
    mesh: TriMesh,
}

/// Optical properties of a medium, in scene units (metres).
#[derive(Clone, Copy, Debug)]
enum Optics {
    /// A homogeneous medium.
    Solid {
        /// Extinction coefficient per metre, RGB.
        sigma_t: [f64; 3],
        /// Index of refraction.
        ior: f64,
        /// `attenuationDistance` to encode `sigma_t` with (chosen so the colour is readable).
        attenuation_distance: f64,
        /// `thicknessFactor` for viewers that approximate the volume by a thickness.
        thickness: f64,
    },
    /// Empty space, e.g. a cavity or an air pocket.
    Void,
}

/// Surface look for ordinary PBR viewers (the renderer itself ignores it).
#[derive(Clone, Copy, Debug)]
struct Look {
    /// `baseColorFactor`.
    base_color: [f32; 4],
    /// `roughnessFactor`.
    roughness: f32,
    /// `transmissionFactor`.
    transmission: f32,
}

/// Look of a clear, smooth, transmissive medium.
const CLEAR: Look = Look {
    base_color: [1.0, 1.0, 1.0, 1.0],
    roughness: 0.02,
    transmission: 1.0,
};

/// An indexed triangle mesh with per-vertex normals (vertices may be duplicated at creases).
#[derive(Clone, Debug, Default)]
pub(crate) struct TriMesh {
    /// Vertex positions in metres.
    pub(crate) positions: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub(crate) normals: Vec<[f32; 3]>,
    /// Counter-clockwise (seen from outside) triangles.
    pub(crate) triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Appends a vertex and returns its index.
    fn push_vertex(&mut self, position: [f64; 3], normal: [f64; 3]) -> u32 {
        let index = self.positions.len() as u32;
        self.positions.push(position.map(|c| c as f32));
        self.normals.push(normal.map(|c| c as f32));
        index
    }

    /// Axis-aligned bounds `(min, max)` of the positions.
    pub(crate) fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for axis in 0..3 {
                min[axis] = min[axis].min(p[axis]);
                max[axis] = max[axis].max(p[axis]);
            }
        }
        (min, max)
    }
}

// ---------------------------------------------------------------------------------------------
// Scene 1: cube with a spherical cavity (Figure 1)
// ---------------------------------------------------------------------------------------------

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
fn cube_cavity_scene() -> Scene {
    Scene {
        name: "cube with cavity",
        object_name: "cube_with_cavity",
        file_name: "cube_cavity.glb",
        media: vec![
            Medium {
                name: "jelly",
                optics: Optics::Solid {
                    sigma_t: [18.0, 24.0, 36.0],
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
fn subdivided_cube(half: f64, n: usize) -> TriMesh {
    // (normal axis, sign, u axis, v axis) with u × v = outward normal.
    const FACES: [(usize, f64, usize, usize); 6] = [
        (0, 1.0, 1, 2),
        (0, -1.0, 2, 1),
        (1, 1.0, 2, 0),
        (1, -1.0, 0, 2),
        (2, 1.0, 0, 1),
        (2, -1.0, 1, 0),
    ];
    let mut mesh = TriMesh::default();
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
                mesh.push_vertex(p, normal);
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
fn uv_sphere(centre: [f64; 3], radius: f64, segments: usize, stacks: usize) -> TriMesh {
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

// ---------------------------------------------------------------------------------------------
// Solids of revolution
// ---------------------------------------------------------------------------------------------

/// A point of a meridian profile in the (r, y) half-plane, with its outward unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ProfilePoint {
    /// Distance from the +y axis (exactly 0 at a pole).
    pub(crate) r: f64,
    /// Height.
    pub(crate) y: f64,
    /// Radial component of the outward normal.
    pub(crate) nr: f64,
    /// Vertical component of the outward normal.
    pub(crate) ny: f64,
}

impl ProfilePoint {
    /// The point moved `distance` against its normal (into the solid), keeping the normal.
    fn inset(self, distance: f64) -> Self {
        let r = if self.r == 0.0 {
            0.0
        } else {
            self.r - distance * self.nr
        };
        Self {
            r,
            y: self.y - distance * self.ny,
            ..self
        }
    }
}

/// A smooth run of profile points; consecutive sections meet at a crease, where both hold the
/// same point with different normals.
pub(crate) type Section = Vec<ProfilePoint>;

/// Revolves a meridian profile around the +y axis (then moves it by `centre`).
///
/// The profile runs counter-clockwise in the (r, y) half-plane, from a pole on the axis at the
/// bottom to a pole on the axis at the top; only its first and last points may lie on the axis.
/// Each off-axis point becomes a ring of `segments` vertices, each pole a single vertex.
fn revolve(sections: &[Section], segments: usize, centre: [f64; 3]) -> TriMesh {
    /// Where a profile point's vertices start.
    #[derive(Clone, Copy)]
    enum Ring {
        /// A single vertex on the axis.
        Pole(u32),
        /// `segments` consecutive vertices.
        Loop(u32),
    }
    let directions: Vec<(f64, f64)> = (0..segments)
        .map(|j| {
            let angle = TAU * j as f64 / segments as f64;
            (angle.cos(), angle.sin())
        })
        .collect();
    let mut mesh = TriMesh::default();
    for section in sections {
        let mut previous = None;
        for p in section {
            let ring = if p.r == 0.0 {
                Ring::Pole(mesh.push_vertex(
                    [centre[0], centre[1] + p.y, centre[2]],
                    [0.0, p.ny.signum(), 0.0],
                ))
            } else {
                let first = mesh.positions.len() as u32;
                for &(c, s) in &directions {
                    mesh.push_vertex(
                        [centre[0] + p.r * c, centre[1] + p.y, centre[2] - p.r * s],
                        [p.nr * c, p.ny, -p.nr * s],
                    );
                }
                Ring::Loop(first)
            };
            if let Some(below) = previous {
                for j in 0..segments as u32 {
                    let k = (j + 1) % segments as u32;
                    match (below, ring) {
                        (Ring::Loop(a), Ring::Loop(b)) => {
                            mesh.triangles.push([a + j, a + k, b + k]);
                            mesh.triangles.push([a + j, b + k, b + j]);
                        }
                        (Ring::Pole(a), Ring::Loop(b)) => mesh.triangles.push([a, b + k, b + j]),
                        (Ring::Loop(a), Ring::Pole(b)) => mesh.triangles.push([a + j, a + k, b]),
                        // Two poles in a row span nothing; `check_closed_surface` reports the hole.
                        (Ring::Pole(_), Ring::Pole(_)) => {}
                    }
                }
            }
            previous = Some(ring);
        }
    }
    mesh
}

/// A piece of a meridian profile, parametrised by `s` in `[0, 1]`.
#[derive(Clone, Copy, Debug)]
enum Curve {
    /// A straight segment.
    Line {
        /// Start `[r, y]`.
        from: [f64; 2],
        /// End `[r, y]`.
        to: [f64; 2],
    },
    /// A circular arc, counter-clockwise from `from_angle` to `to_angle` (radians).
    Arc {
        /// Centre `[r, y]`.
        centre: [f64; 2],
        /// Radius.
        radius: f64,
        /// Start angle.
        from_angle: f64,
        /// End angle (greater than the start angle).
        to_angle: f64,
    },
    /// `y` linear from `from[1]` to `to[1]` while `r` eases from `from[0]` to `to[0]` along a
    /// half cosine, so it meets vertical walls tangentially (shoulders, flares).
    EaseR {
        /// Start `[r, y]`.
        from: [f64; 2],
        /// End `[r, y]`.
        to: [f64; 2],
    },
    /// `r` linear from `from[0]` to `to[0]` while `y` eases along a half cosine, so it meets
    /// horizontal floors tangentially (the punt of a bottle).
    EaseY {
        /// Start `[r, y]`.
        from: [f64; 2],
        /// End `[r, y]`.
        to: [f64; 2],
    },
}

impl Curve {
    /// Position and tangent (derivative with respect to `s`) at `s`.
    fn eval(self, s: f64) -> ([f64; 2], [f64; 2]) {
        // Written as weighted sums so that s = 0 and s = 1 give the end values exactly.
        let ease = |a: f64, b: f64| {
            let w = (1.0 - (PI * s).cos()) / 2.0;
            (a * (1.0 - w) + b * w, (b - a) * PI * (PI * s).sin() / 2.0)
        };
        let lerp = |a: f64, b: f64| (a * (1.0 - s) + b * s, b - a);
        match self {
            Curve::Line { from, to } => {
                let (r, dr) = lerp(from[0], to[0]);
                let (y, dy) = lerp(from[1], to[1]);
                ([r, y], [dr, dy])
            }
            Curve::Arc {
                centre,
                radius,
                from_angle,
                to_angle,
            } => {
                let angle = from_angle + (to_angle - from_angle) * s;
                let (sin, cos) = angle.sin_cos();
                let speed = (to_angle - from_angle) * radius;
                (
                    [centre[0] + radius * cos, centre[1] + radius * sin],
                    [-speed * sin, speed * cos],
                )
            }
            Curve::EaseR { from, to } => {
                let (r, dr) = ease(from[0], to[0]);
                let (y, dy) = lerp(from[1], to[1]);
                ([r, y], [dr, dy])
            }
            Curve::EaseY { from, to } => {
                let (r, dr) = lerp(from[0], to[0]);
                let (y, dy) = ease(from[1], to[1]);
                ([r, y], [dr, dy])
            }
        }
    }

    /// `segments + 1` points from start to end; the normal is the tangent turned clockwise
    /// (outward for a counter-clockwise profile). Ends of lines and eased curves are exact.
    fn sample(self, segments: usize) -> Section {
        (0..=segments)
            .map(|i| {
                let s = i as f64 / segments as f64;
                let ([r, y], [dr, dy]) = self.eval(s);
                let length = dr.hypot(dy);
                ProfilePoint {
                    r,
                    y,
                    nr: dy / length,
                    ny: -dr / length,
                }
            })
            .collect()
    }
}

/// Joins tangent-continuous curves, each sampled with its segment count, into one section
/// (the shared end points appear once).
fn smooth_section(curves: &[(Curve, usize)]) -> Section {
    let mut section = Section::new();
    for &(curve, segments) in curves {
        let points = curve.sample(segments);
        let skip = usize::from(!section.is_empty());
        section.extend(points.into_iter().skip(skip));
    }
    section
}

/// A flat disc of radius `rim` at height `y` in `segments` rings: the top cap (from the rim in to
/// the axis, normal +y) when `top`, else the bottom cap (from the axis out to the rim, normal −y).
fn disc(rim: f64, y: f64, segments: usize, top: bool) -> Section {
    let ny = if top { 1.0 } else { -1.0 };
    let mut points: Section = (0..=segments)
        .map(|i| {
            let r = match i {
                0 => 0.0,
                _ if i == segments => rim,
                _ => rim * i as f64 / segments as f64,
            };
            ProfilePoint { r, y, nr: 0.0, ny }
        })
        .collect();
    if top {
        points.reverse();
    }
    points
}

// ---------------------------------------------------------------------------------------------
// Scene 2: bottle of wine (Figure 2)
// ---------------------------------------------------------------------------------------------

/// Segments around the bottle's axis.
const BOTTLE_SEGMENTS: usize = 96;
/// Outer body radius.
const BODY_RADIUS: f64 = 0.037;
/// Radius of the rounded heel between base and body.
const HEEL_RADIUS: f64 = 0.008;
/// Height of the punt (the base's dome) at the axis.
const PUNT_HEIGHT: f64 = 0.005;
/// Radius where the punt meets the flat standing ring.
const PUNT_RADIUS: f64 = 0.022;
/// Height where the cylindrical body ends and the shoulder starts.
const SHOULDER_BOTTOM: f64 = 0.185;
/// Height where the shoulder ends and the neck starts.
const SHOULDER_TOP: f64 = 0.240;
/// Outer neck radius.
const NECK_RADIUS: f64 = 0.014;
/// Height where the neck flares into the lip.
const LIP_BOTTOM: f64 = 0.284;
/// Height where the flare reaches the lip radius.
const LIP_FLARE_TOP: f64 = 0.288;
/// Outer lip radius.
const LIP_RADIUS: f64 = 0.0158;
/// Radius of the rounded outer edge of the lip.
const LIP_ROUNDING: f64 = 0.0015;
/// Height of the bottle (top of the lip).
const BOTTLE_HEIGHT: f64 = 0.300;
/// Glass wall thickness.
const WALL: f64 = 0.003;
/// Wine fill level (60 % of the cylindrical body height).
const FILL_LEVEL: f64 = 0.6 * SHOULDER_BOTTOM;
/// Top of the air pocket, a bit below the lip.
const AIR_TOP: f64 = 0.287;
/// Cork radius: between the inner (0.011) and outer (0.014) neck radius, so it plugs the neck.
const CORK_RADIUS: f64 = 0.0118;
/// Bottom of the cork, overlapping the top of the air pocket.
const CORK_BOTTOM: f64 = 0.281;
/// Top of the cork, 1.5 cm above the lip.
const CORK_TOP: f64 = BOTTLE_HEIGHT + 0.015;

// The wine ends in the body; the cork plugs the neck: wider than its inside, narrower than its
// outside, reaching down into the air pocket (which ends in the neck) and out above the lip.
const _: () = assert!(HEEL_RADIUS < FILL_LEVEL && FILL_LEVEL < SHOULDER_BOTTOM);
const _: () = assert!(NECK_RADIUS - WALL < CORK_RADIUS && CORK_RADIUS < NECK_RADIUS);
const _: () = assert!(SHOULDER_TOP < CORK_BOTTOM && CORK_BOTTOM < AIR_TOP);
const _: () = assert!(AIR_TOP < BOTTLE_HEIGHT && BOTTLE_HEIGHT + 0.01 < CORK_TOP);

/// The meridian profiles of the bottle's four media, in painter's order.
#[derive(Clone, Debug)]
pub(crate) struct BottleProfiles {
    /// Outer surface of the glass (the whole bottle as a solid).
    pub(crate) glass: Vec<Section>,
    /// Inner surface of the glass up to the fill level, capped.
    pub(crate) wine: Vec<Section>,
    /// Inner surface of the glass from the fill level to below the lip, capped.
    pub(crate) air: Vec<Section>,
    /// The cork plugging the neck.
    pub(crate) cork: Vec<Section>,
}

/// The outer profile's curves below the neck, from the bottom pole: punt, standing ring, heel,
/// body below and above the fill level, and shoulder, each with its segment count. The inner
/// surface of the glass is these curves inset by the wall.
fn bottle_lower_curves() -> [(Curve, usize); 6] {
    let heel_centre = [BODY_RADIUS - HEEL_RADIUS, HEEL_RADIUS];
    [
        (
            Curve::EaseY {
                from: [0.0, PUNT_HEIGHT],
                to: [PUNT_RADIUS, 0.0],
            },
            7,
        ),
        (
            Curve::Line {
                from: [PUNT_RADIUS, 0.0],
                to: [heel_centre[0], 0.0],
            },
            2,
        ),
        (
            Curve::Arc {
                centre: heel_centre,
                radius: HEEL_RADIUS,
                from_angle: -FRAC_PI_2,
                to_angle: 0.0,
            },
            6,
        ),
        (
            Curve::Line {
                from: [BODY_RADIUS, HEEL_RADIUS],
                to: [BODY_RADIUS, FILL_LEVEL],
            },
            3,
        ),
        (
            Curve::Line {
                from: [BODY_RADIUS, FILL_LEVEL],
                to: [BODY_RADIUS, SHOULDER_BOTTOM],
            },
            2,
        ),
        (
            Curve::EaseR {
                from: [BODY_RADIUS, SHOULDER_BOTTOM],
                to: [NECK_RADIUS, SHOULDER_TOP],
            },
            16,
        ),
    ]
}

/// The outer neck wall from the shoulder up to height `top`, with its segment count.
fn neck(top: f64) -> (Curve, usize) {
    (
        Curve::Line {
            from: [NECK_RADIUS, SHOULDER_TOP],
            to: [NECK_RADIUS, top],
        },
        4,
    )
}

/// The outer profile above the neck: flare, lip wall, rounded lip edge and top disc.
fn bottle_lip_curves() -> [(Curve, usize); 4] {
    let edge = [LIP_RADIUS - LIP_ROUNDING, BOTTLE_HEIGHT - LIP_ROUNDING];
    [
        (
            Curve::EaseR {
                from: [NECK_RADIUS, LIP_BOTTOM],
                to: [LIP_RADIUS, LIP_FLARE_TOP],
            },
            3,
        ),
        (
            Curve::Line {
                from: [LIP_RADIUS, LIP_FLARE_TOP],
                to: [LIP_RADIUS, edge[1]],
            },
            2,
        ),
        (
            Curve::Arc {
                centre: edge,
                radius: LIP_ROUNDING,
                from_angle: 0.0,
                to_angle: FRAC_PI_2,
            },
            3,
        ),
        (
            Curve::Line {
                from: [edge[0], BOTTLE_HEIGHT],
                to: [0.0, BOTTLE_HEIGHT],
            },
            3,
        ),
    ]
}

/// Insets every point of a section by the glass wall thickness.
fn inset(section: Section) -> Section {
    section.into_iter().map(|p| p.inset(WALL)).collect()
}

/// The meridian profiles of glass, wine, air and cork.
pub(crate) fn bottle_profiles() -> BottleProfiles {
    let lower = bottle_lower_curves();
    let (below_fill, above_fill) = lower.split_at(4);

    let mut outer = lower.to_vec();
    outer.push(neck(LIP_BOTTOM));
    outer.extend(bottle_lip_curves());
    let glass = vec![smooth_section(&outer)];

    let wine_wall = inset(smooth_section(below_fill));
    let fill_rim = wine_wall.last().map_or(0.0, |p| p.r);
    let wine = vec![wine_wall, disc(fill_rim, FILL_LEVEL, 4, true)];

    let mut air_curves = above_fill.to_vec();
    air_curves.push(neck(AIR_TOP));
    let air_wall = inset(smooth_section(&air_curves));
    let air_rim = air_wall.last().map_or(0.0, |p| p.r);
    let air = vec![
        disc(fill_rim, FILL_LEVEL, 4, false),
        air_wall,
        disc(air_rim, AIR_TOP, 3, true),
    ];

    let cork_wall = Curve::Line {
        from: [CORK_RADIUS, CORK_BOTTOM],
        to: [CORK_RADIUS, CORK_TOP],
    }
    .sample(3);
    let cork = vec![
        disc(CORK_RADIUS, CORK_BOTTOM, 2, false),
        cork_wall,
        disc(CORK_RADIUS, CORK_TOP, 2, true),
    ];

    BottleProfiles {
        glass,
        wine,
        air,
        cork,
    }
}

/// The scene of Figure 2: a glass bottle holding red wine, an air pocket and a cork.
fn bottle_wine_scene() -> Scene {
    let profiles = bottle_profiles();
    let mesh = |sections: &[Section]| revolve(sections, BOTTLE_SEGMENTS, [0.0; 3]);
    Scene {
        name: "bottle of wine",
        object_name: "wine_bottle",
        file_name: "bottle_wine.glb",
        media: vec![
            Medium {
                name: "glass",
                optics: Optics::Solid {
                    sigma_t: [0.6, 0.5, 0.7],
                    ior: 1.5,
                    attenuation_distance: 0.5,
                    thickness: WALL,
                },
                look: CLEAR,
                mesh: mesh(&profiles.glass),
            },
            Medium {
                name: "wine",
                optics: Optics::Solid {
                    sigma_t: [8.0, 90.0, 110.0],
                    ior: 1.34,
                    attenuation_distance: 0.02,
                    thickness: 2.0 * (BODY_RADIUS - WALL),
                },
                look: CLEAR,
                mesh: mesh(&profiles.wine),
            },
            Medium {
                name: "air",
                optics: Optics::Void,
                look: Look {
                    roughness: 0.0,
                    ..CLEAR
                },
                mesh: mesh(&profiles.air),
            },
            Medium {
                name: "cork",
                optics: Optics::Solid {
                    sigma_t: [400.0, 500.0, 650.0],
                    ior: 1.5,
                    attenuation_distance: 0.004,
                    thickness: 2.0 * CORK_RADIUS,
                },
                // Opaque brown in viewers; the renderer uses the (large) sigma_t.
                look: Look {
                    base_color: [0.45, 0.30, 0.18, 1.0],
                    roughness: 0.8,
                    transmission: 0.0,
                },
                mesh: mesh(&profiles.cork),
            },
        ],
    }
}

// ---------------------------------------------------------------------------------------------
// Surface check
// ---------------------------------------------------------------------------------------------

/// Smallest triangle area accepted (1 µm²), in m².
const MIN_TRIANGLE_AREA: f64 = 1e-12;

/// What `check_closed_surface` measured.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SurfaceStats {
    /// Vertices after welding identical positions.
    pub(crate) welded_vertices: usize,
    /// Enclosed volume in m³ (positive: outward orientation).
    pub(crate) volume: f64,
}

/// Checks that `mesh`, welded by exact position, is closed (every edge shared by exactly two
/// triangles), consistently oriented (each directed edge used once), outward (positive volume)
/// and free of degenerate triangles.
pub(crate) fn check_closed_surface(mesh: &TriMesh) -> Result<SurfaceStats> {
    let mut weld: HashMap<[u32; 3], u32> = HashMap::new();
    let welded: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            let next = weld.len() as u32;
            *weld.entry(p.map(f32::to_bits)).or_insert(next)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    let mut volume = 0.0;
    for (t, triangle) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = triangle.map(|i| mesh.positions.get(i as usize).map(|p| p.map(f64::from)));
        let (Some(a), Some(b), Some(c)) = (a, b, c) else {
            bail!("triangle {t} indexes a missing vertex");
        };
        let normal = cross(sub(b, a), sub(c, a));
        let area = 0.5 * dot(normal, normal).sqrt();
        ensure!(
            area > MIN_TRIANGLE_AREA,
            "triangle {t} is degenerate (area {area:e} m²)"
        );
        volume += dot(a, cross(b, c)) / 6.0;
        let ids = triangle.map(|i| welded[i as usize]);
        for k in 0..3 {
            let edge = (ids[k], ids[(k + 1) % 3]);
            if let Some(other) = edges.insert(edge, t) {
                bail!("triangles {other} and {t} use the same directed edge: not consistently oriented or not manifold");
            }
        }
    }
    for &(a, b) in edges.keys() {
        ensure!(
            edges.contains_key(&(b, a)),
            "edge {a}-{b} is on a boundary: the surface is not closed"
        );
    }
    ensure!(
        volume > 0.0,
        "enclosed volume {volume:e} m³ is not positive: the surface faces inward"
    );
    Ok(SurfaceStats {
        welded_vertices: weld.len(),
        volume,
    })
}

/// `a - b`.
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Dot product.
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

// ---------------------------------------------------------------------------------------------
// glTF encoding
// ---------------------------------------------------------------------------------------------

/// Extensions every generated file uses.
const EXTENSIONS_USED: [&str; 3] = [
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
];

/// Encodes a scene as a binary glTF file: one node holding one mesh with a primitive per medium,
/// in painter's order.
fn encode_glb(scene: &Scene) -> Result<Vec<u8>> {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some("vnm xtask assets".to_owned()),
            ..Default::default()
        },
        extensions_used: EXTENSIONS_USED.map(str::to_owned).to_vec(),
        ..Default::default()
    };
    let buffer = root.push(json::Buffer {
        byte_length: USize64(0),
        name: None,
        uri: None,
        extensions: None,
        extras: None,
    });
    let mut bin = Vec::new();
    let mut primitives = Vec::new();
    for medium in &scene.media {
        let material = root.push(material(medium)?);
        primitives.push(primitive(
            &mut root,
            &mut bin,
            buffer,
            &medium.mesh,
            material,
        ));
    }
    root.buffers[buffer.value()].byte_length = USize64(bin.len() as u64);
    let mesh = root.push(json::Mesh {
        name: Some(scene.object_name.to_owned()),
        primitives,
        weights: None,
        extensions: None,
        extras: None,
    });
    let node = root.push(json::Node {
        name: Some(scene.object_name.to_owned()),
        mesh: Some(mesh),
        ..Default::default()
    });
    let scene_index = root.push(json::Scene {
        name: Some(scene.name.to_owned()),
        nodes: vec![node],
        extensions: None,
        extras: None,
    });
    root.scene = Some(scene_index);
    let json_bytes = json::serialize::to_vec(&root).context("serialising glTF JSON")?;
    glb_container(&json_bytes, &bin)
}

/// The glTF material of a medium.
// The extension struct gains fields with gltf-json features that other crates may enable.
#[allow(clippy::needless_update)]
fn material(medium: &Medium) -> Result<json::Material> {
    use json::extensions::material as ext;
    let (ior, volume, vnm) = match medium.optics {
        Optics::Solid {
            sigma_t,
            ior,
            attenuation_distance,
            thickness,
        } => {
            let volume = ext::Volume {
                thickness_factor: ext::ThicknessFactor(thickness as f32),
                attenuation_distance: ext::AttenuationDistance(attenuation_distance as f32),
                attenuation_color: ext::AttenuationColor(
                    sigma_t.map(|s| (-s * attenuation_distance).exp() as f32),
                ),
                ..Default::default()
            };
            (ior, Some(volume), serde_json::json!({ "sigma_t": sigma_t }))
        }
        Optics::Void => (1.0, None, serde_json::json!({ "void": true })),
    };
    let extras = serde_json::to_string(&serde_json::json!({ "vnm": vnm }))?;
    Ok(json::Material {
        name: Some(medium.name.to_owned()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor(medium.look.base_color),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(medium.look.roughness),
            ..Default::default()
        },
        extensions: Some(ext::Material {
            transmission: Some(ext::Transmission {
                transmission_factor: ext::TransmissionFactor(medium.look.transmission),
                ..Default::default()
            }),
            volume,
            ior: Some(ext::Ior {
                ior: ext::IndexOfRefraction(ior as f32),
                ..Default::default()
            }),
            ..Default::default()
        }),
        extras: Some(json::extras::RawValue::from_string(extras)?),
        ..Default::default()
    })
}

/// Appends a mesh's indices, positions and normals to `bin` and returns its primitive.
fn primitive(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    mesh: &TriMesh,
    material: json::Index<json::Material>,
) -> json::mesh::Primitive {
    use json::accessor::{ComponentType, Type};
    use json::buffer::Target;
    let (min, max) = mesh.bounds();
    let vertices = mesh.positions.len();
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    type Bounds = Option<([f32; 3], [f32; 3])>;
    let mut accessor = |bytes: Vec<u8>, count: usize, component, type_, target, bounds: Bounds| {
        let view = root.push(json::buffer::View {
            buffer,
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(bin.len() as u64)),
            byte_stride: None,
            name: None,
            target: Some(Valid(target)),
            extensions: None,
            extras: None,
        });
        bin.extend_from_slice(&bytes);
        let (min, max) = bounds.unzip();
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64(count as u64),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: None,
            type_: Valid(type_),
            min: min.map(|v| serde_json::json!(v)),
            max: max.map(|v| serde_json::json!(v)),
            name: None,
            normalized: false,
            sparse: None,
        })
    };
    let index_accessor = accessor(
        le_bytes(indices.iter().map(|i| i.to_le_bytes())),
        indices.len(),
        ComponentType::U32,
        Type::Scalar,
        Target::ElementArrayBuffer,
        None,
    );
    let position_accessor = accessor(
        le_bytes(mesh.positions.iter().flatten().map(|c| c.to_le_bytes())),
        vertices,
        ComponentType::F32,
        Type::Vec3,
        Target::ArrayBuffer,
        Some((min, max)),
    );
    let normal_accessor = accessor(
        le_bytes(mesh.normals.iter().flatten().map(|c| c.to_le_bytes())),
        vertices,
        ComponentType::F32,
        Type::Vec3,
        Target::ArrayBuffer,
        None,
    );
    json::mesh::Primitive {
        attributes: BTreeMap::from([
            (Valid(json::mesh::Semantic::Positions), position_accessor),
            (Valid(json::mesh::Semantic::Normals), normal_accessor),
        ]),
        extensions: None,
        extras: None,
        indices: Some(index_accessor),
        material: Some(material),
        mode: Valid(json::mesh::Mode::Triangles),
        targets: None,
    }
}

/// Concatenates little-endian 4-byte words.
fn le_bytes(words: impl Iterator<Item = [u8; 4]>) -> Vec<u8> {
    words.flatten().collect()
}

/// Wraps JSON and binary data in a GLB container: 12-byte header, JSON chunk padded with
/// spaces, BIN chunk padded with zeros, both to 4-byte multiples.
fn glb_container(json: &[u8], bin: &[u8]) -> Result<Vec<u8>> {
    let json_length = json.len().next_multiple_of(4);
    let bin_length = bin.len().next_multiple_of(4);
    let total = u32::try_from(12 + 8 + json_length + 8 + bin_length)
        .context("the GLB file would exceed 4 GiB")?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    for (kind, data, padded, pad) in [
        (b"JSON", json, json_length, b' '),
        (b"BIN\0", bin, bin_length, 0),
    ] {
        out.extend_from_slice(&(padded as u32).to_le_bytes());
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        out.resize(out.len() + padded - data.len(), pad);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Vertex count of the paper's Figure 1 scene.
    const CUBE_VERTICES: usize = 2_020;
    /// Vertex count of the paper's Figure 2 scene.
    const BOTTLE_VERTICES: usize = 10_604;

    /// Total vertex count of a scene's media.
    fn vertex_count(scene: &Scene) -> usize {
        scene.media.iter().map(|m| m.mesh.positions.len()).sum()
    }

    /// Asserts `count` is within ±10 % of `target`.
    fn assert_near(count: usize, target: usize, what: &str) {
        let error = (count as f64 - target as f64).abs() / target as f64;
        assert!(
            error <= 0.1,
            "{what}: {count} vertices, want {target} ± 10 %"
        );
    }

    #[test]
    fn every_surface_is_closed_outward_and_sized_like_the_paper() {
        for (scene, target) in [
            (cube_cavity_scene(), CUBE_VERTICES),
            (bottle_wine_scene(), BOTTLE_VERTICES),
        ] {
            for medium in &scene.media {
                let stats = check_closed_surface(&medium.mesh)
                    .unwrap_or_else(|e| panic!("{}: {e:#}", medium.name));
                let (min, max) = medium.mesh.bounds();
                eprintln!(
                    "{} / {}: {} vertices ({} welded), {} triangles, volume {:.3e} m³, bounds {min:?}..{max:?}",
                    scene.name,
                    medium.name,
                    medium.mesh.positions.len(),
                    stats.welded_vertices,
                    medium.mesh.triangles.len(),
                    stats.volume,
                );
                for n in &medium.mesh.normals {
                    let length = n.iter().map(|c| c * c).sum::<f32>().sqrt();
                    assert!((length - 1.0).abs() < 1e-5, "{}: normal {n:?}", medium.name);
                }
            }
            assert_near(vertex_count(&scene), target, scene.name);
        }
    }

    #[test]
    fn check_rejects_open_and_inverted_surfaces() {
        let cube = subdivided_cube(0.5, 2);
        assert!(check_closed_surface(&cube).is_ok());
        let mut open = cube.clone();
        open.triangles.pop();
        assert!(check_closed_surface(&open).is_err());
        let mut inverted = cube.clone();
        inverted.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        assert!(check_closed_surface(&inverted).is_err());
        let mut flipped_one = cube;
        flipped_one.triangles[0].swap(1, 2);
        assert!(check_closed_surface(&flipped_one).is_err());
    }

    /// Distance from point `p` to segment `a`-`b` in the (r, y) plane.
    fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (ab, ap) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
        let t = ((ap[0] * ab[0] + ap[1] * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1])).clamp(0.0, 1.0);
        (ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1])
    }

    /// Whether segments `a`-`b` and `c`-`d` cross.
    fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
        let side = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
            ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])).signum()
        };
        side(a, b, c) != side(a, b, d) && side(c, d, a) != side(c, d, b)
    }

    /// The segments of a profile (creases contribute no segment).
    fn segments(sections: &[Section]) -> Vec<([f64; 2], [f64; 2])> {
        sections
            .iter()
            .flat_map(|s| s.windows(2).map(|w| ([w[0].r, w[0].y], [w[1].r, w[1].y])))
            .collect()
    }

    /// Whether `p` (off the axis) lies inside the region bounded by `outline` and the axis.
    fn inside(p: [f64; 2], outline: &[([f64; 2], [f64; 2])]) -> bool {
        // Count crossings of the ray from p towards +r.
        let crossings = outline
            .iter()
            .filter(|(a, b)| {
                (a[1] > p[1]) != (b[1] > p[1])
                    && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
            })
            .count();
        crossings % 2 == 1
    }

    #[test]
    fn inner_bottle_surfaces_stay_a_wall_inside_the_glass() {
        let profiles = bottle_profiles();
        let outer = segments(&profiles.glass);
        for (name, sections) in [("wine", &profiles.wine), ("air", &profiles.air)] {
            let inner = segments(sections);
            let mut closest = f64::INFINITY;
            for &(a, b) in &inner {
                assert!(
                    inside(a, &outer) || a[0] == 0.0,
                    "{name}: {a:?} outside the glass"
                );
                for &(c, d) in &outer {
                    assert!(!segments_cross(a, b, c, d), "{name} crosses the glass");
                    closest = closest
                        .min(point_segment_distance(a, c, d))
                        .min(point_segment_distance(c, a, b));
                }
            }
            eprintln!("{name}: closest to the outer glass surface {closest:.5} m");
            assert!(
                closest > 0.9 * WALL,
                "{name}: only {closest} m from the outside"
            );
        }
    }

    /// What `gltf::import` returns.
    type Imported = (
        gltf::Document,
        Vec<gltf::buffer::Data>,
        Vec<gltf::image::Data>,
    );

    /// Imports a GLB and checks it against the scene it was made from.
    fn check_import(scene: &Scene, imported: Imported) {
        let (document, buffers, _) = imported;
        let primitives: Vec<_> = document.meshes().flat_map(|m| m.primitives()).collect();
        assert_eq!(primitives.len(), scene.media.len(), "{}", scene.name);
        for (primitive, medium) in primitives.iter().zip(&scene.media) {
            let material = primitive.material();
            assert_eq!(material.name(), Some(medium.name));
            let reader = primitive.reader(|b| Some(&buffers[b.index()]));
            let indices: Vec<u32> = reader.read_indices().expect("indices").into_u32().collect();
            let imported = TriMesh {
                positions: reader.read_positions().expect("positions").collect(),
                normals: reader.read_normals().expect("normals").collect(),
                triangles: indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect(),
            };
            assert_eq!(imported.positions, medium.mesh.positions, "{}", medium.name);
            assert_eq!(imported.normals, medium.mesh.normals, "{}", medium.name);
            assert_eq!(imported.triangles, medium.mesh.triangles, "{}", medium.name);
            check_closed_surface(&imported).expect("imported surface is closed");
            let extras: serde_json::Value =
                serde_json::from_str(material.extras().as_ref().expect("extras").get())
                    .expect("extras JSON");
            match medium.optics {
                Optics::Solid { sigma_t, ior, .. } => {
                    let volume = material.volume().expect("KHR_materials_volume");
                    let color = volume.attenuation_color();
                    let distance = volume.attenuation_distance();
                    for c in 0..3 {
                        let read = -f64::from(color[c]).ln() / f64::from(distance);
                        let error = (read - sigma_t[c]).abs() / sigma_t[c];
                        assert!(
                            error < 1e-4,
                            "{}: sigma_t {read} vs {}",
                            medium.name,
                            sigma_t[c]
                        );
                        assert_eq!(extras["vnm"]["sigma_t"][c].as_f64(), Some(sigma_t[c]));
                    }
                    assert_eq!(material.ior(), Some(ior as f32));
                }
                Optics::Void => {
                    assert!(material.volume().is_none());
                    assert_eq!(extras["vnm"]["void"], serde_json::json!(true));
                }
            }
        }
        let used: Vec<&str> = document.extensions_used().collect();
        assert_eq!(used, EXTENSIONS_USED);
    }

    #[test]
    fn glb_round_trips_through_the_gltf_crate_deterministically() {
        for scene in [cube_cavity_scene(), bottle_wine_scene()] {
            let bytes = encode_glb(&scene).expect("encode");
            assert_eq!(bytes.len() % 4, 0);
            assert_eq!(bytes, encode_glb(&scene).expect("encode again"));
            check_import(&scene, gltf::import_slice(&bytes).expect("gltf import"));
        }
    }

    /// Writes the bundled assets (`cargo test -p xtask -- --ignored`) and re-reads them.
    #[test]
    #[ignore = "writes assets/"]
    fn write_bundled_assets() {
        let out_dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../assets"));
        generate(out_dir).expect("generate");
        for scene in [cube_cavity_scene(), bottle_wine_scene()] {
            let path = out_dir.join(scene.file_name);
            check_import(&scene, gltf::import(&path).expect("gltf import"));
            let bytes = std::fs::read(&path).expect("read back");
            assert_eq!(bytes, encode_glb(&scene).expect("encode"));
        }
    }
}
