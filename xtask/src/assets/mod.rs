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
//! Every scene is checked by vnm-bake's own rules ([`check`]) before anything is written, and
//! the output is byte-identical across runs.
//!
//! - [`cube`]: the cube with a cavity (subdivided cube, UV sphere).
//! - [`revolve`]: solids of revolution from meridian profiles.
//! - [`bottle`]: the bottle of wine's profiles and scene.
//! - [`check`]: the checks, through vnm-bake's `Scene::validate` and `MeshTracer`.
//! - [`glb`]: the binary glTF writer.

mod bottle;
mod check;
mod cube;
mod glb;
mod revolve;

use std::path::Path;

use anyhow::{Context, Result};
use vnm_bake::Mesh;

/// Writes `cube_cavity.glb` and `bottle_wine.glb` into `out_dir` (created if missing), after
/// checking every scene as vnm-bake will read it, and prints what each file holds.
pub(crate) fn generate(out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("creating asset folder {}", out_dir.display()))?;
    for scene in scenes() {
        let path = out_dir.join(scene.file_name);
        println!("{} ({}):", path.display(), scene.name);
        let checked = check::check_scene(check::bake_scene(&scene), &path)?;
        for medium in &checked.media {
            let size = medium
                .mesh
                .bounds()
                .map_or([0.0; 3], |(lo, hi)| (hi - lo).to_array());
            println!(
                "  {:<6} {:>5} vertices, {:>5} triangles, closed and outward, {:.4} x {:.4} x {:.4} m",
                medium.name,
                medium.mesh.positions.len(),
                medium.mesh.triangles.len(),
                size[0],
                size[1],
                size[2],
            );
        }
        let bytes = glb::encode_glb(&scene)?;
        std::fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// The bundled scenes, in the order they are written.
fn scenes() -> [Scene; 2] {
    [cube::cube_cavity_scene(), bottle::bottle_wine_scene()]
}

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
    /// The closed boundary surface: positions already rounded to `f32` (what the file stores),
    /// unit normals, counter-clockwise (seen from outside) triangles; vertices may be duplicated
    /// at creases.
    mesh: Mesh,
}

/// Optical properties of a medium, in scene units (metres).
#[derive(Clone, Copy, Debug)]
enum Optics {
    /// A homogeneous medium.
    Solid {
        /// Extinction coefficient per metre, RGB.
        sigma_t: [f64; 3],
        /// How light leaves it in vnm (`extras.vnm.scatter`): 1 diffuse translucency, 0 seen
        /// through; written out because `transmissionFactor` 1 alone would read as 0.
        scatter: f64,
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

/// Surface look for ordinary PBR viewers (the renderer reads only the roughness).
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

/// Appends a vertex to `mesh`, its position rounded to `f32` as the file stores it, and returns
/// its index.
fn push_vertex(mesh: &mut Mesh, position: [f64; 3], normal: [f64; 3]) -> u32 {
    let index = mesh.positions.len() as u32;
    mesh.positions
        .push(position.map(|c| f64::from(c as f32)).into());
    mesh.normals.push(normal.map(|c| c as f32).into());
    index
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
        for (scene, target) in scenes().into_iter().zip([CUBE_VERTICES, BOTTLE_VERTICES]) {
            let checked = check::check_scene(check::bake_scene(&scene), Path::new(scene.file_name))
                .unwrap_or_else(|e| panic!("{e:#}"));
            for medium in &checked.media {
                eprintln!(
                    "{} / {}: {} vertices, {} triangles, bounds {:?}",
                    scene.name,
                    medium.name,
                    medium.mesh.positions.len(),
                    medium.mesh.triangles.len(),
                    medium.mesh.bounds(),
                );
                for n in &medium.mesh.normals {
                    assert!(
                        (n.length() - 1.0).abs() < 1e-5,
                        "{}: normal {n:?}",
                        medium.name
                    );
                }
            }
            assert_near(vertex_count(&scene), target, scene.name);
        }
    }

    /// Writes the bundled assets (`cargo test -p xtask -- --ignored`) and re-reads them.
    #[test]
    #[ignore = "writes assets/"]
    fn write_bundled_assets() {
        let out_dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../assets"));
        generate(out_dir).expect("generate");
        for scene in scenes() {
            let path = out_dir.join(scene.file_name);
            glb::tests::check_import(&scene, gltf::import(&path).expect("gltf import"));
            glb::tests::check_load_scene(&scene, &path);
            let bytes = std::fs::read(&path).expect("read back");
            assert_eq!(bytes, glb::encode_glb(&scene).expect("encode"));
        }
    }
}
