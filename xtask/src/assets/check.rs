//! The checks every generated scene passes before it is written, made by vnm-bake itself on the
//! scene its glTF importer will read back: `Scene::validate` must accept it without a single
//! warning, and a line from outside must enter each surface against its normals.

use std::path::Path;

use anyhow::{bail, ensure, Context, Result};
use vnm_bake::{Mesh, MeshTracer};

use super::{Optics, Scene};

/// A unit direction oblique to every axis (0.36² + 0.48² + 0.8² = 1), for the orientation test.
const OBLIQUE: [f64; 3] = [0.36, 0.48, 0.8];

/// The scene as vnm-bake's glTF importer reads it from the file written for `scene`
/// (`extras.vnm.sigma_t` or `void`, the `KHR_materials_ior` index, `roughnessFactor`), not yet
/// validated; only its name differs (the importer names a scene after its file).
pub(super) fn bake_scene(scene: &Scene) -> vnm_bake::Scene {
    let media = scene
        .media
        .iter()
        .map(|medium| {
            let (sigma_t, ior, scatter, is_void) = match medium.optics {
                Optics::Solid {
                    sigma_t,
                    ior,
                    scatter,
                    ..
                } => (sigma_t.map(|s| s as f32), ior as f32, scatter as f32, false),
                Optics::Void => ([0.0; 3], 1.0, vnm_bake::DEFAULT_SCATTER, true),
            };
            vnm_bake::Medium {
                name: medium.name.to_owned(),
                mesh: medium.mesh.clone(),
                sigma_t,
                ior,
                roughness: medium.look.roughness,
                scatter,
                is_void,
            }
        })
        .collect();
    vnm_bake::Scene {
        name: scene.name.to_owned(),
        media,
        warnings: Vec::new(),
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
}

/// Checks `scene` (to be written to `path`) as vnm-bake sees it and returns it validated.
///
/// [`vnm_bake::Scene::validate`] must accept it without a warning: 1 to 254 media, not all void,
/// optics in range, finite positions, indices in range, and every surface, welded by position,
/// closed (no boundary edge), manifold (no edge of more than two triangles), consistently
/// oriented (each edge used once in each direction) and without zero-area triangles. Each
/// surface must also face outward ([`check_outward`]).
pub(super) fn check_scene(scene: vnm_bake::Scene, path: &Path) -> Result<vnm_bake::Scene> {
    let checked = scene.validate(path)?;
    if !checked.warnings.is_empty() {
        bail!("{}: {}", path.display(), checked.warnings.join("; "));
    }
    for medium in &checked.media {
        check_outward(&medium.mesh)
            .with_context(|| format!("{}: medium \"{}\"", path.display(), medium.name))?;
    }
    Ok(checked)
}

/// Checks that a closed, consistently oriented mesh faces outward: a line coming from outside
/// its bounds through its first triangle first crosses it against the triangle normals
/// ([`vnm_bake::Crossing::winding`] −1), so that the signed crossing count vnm-bake's inside
/// rule reads is +1 inside (an inward-facing mesh would give −1: a negative enclosed volume).
fn check_outward(mesh: &Mesh) -> Result<()> {
    let (Some(first), Some((lo, hi))) = (mesh.triangles.first(), mesh.bounds()) else {
        bail!("the mesh is empty");
    };
    let corners = first.map(|i| mesh.positions[i as usize].to_array());
    // Twice the diagonal back from a point on the surface is outside the bounds.
    let back = 2.0 * (hi - lo).length();
    let origin: [f64; 3] = std::array::from_fn(|k| {
        (corners[0][k] + corners[1][k] + corners[2][k]) / 3.0 - back * OBLIQUE[k]
    });
    let mut crossings = Vec::new();
    MeshTracer::new([(0, mesh)]).crossings(
        origin.into(),
        OBLIQUE.into(),
        0.0,
        f64::INFINITY,
        &mut crossings,
    );
    let entry = crossings
        .iter()
        .min_by(|a, b| a.t.total_cmp(&b.t))
        .context("a line through a triangle of the mesh does not cross it")?;
    ensure!(
        entry.winding == -1,
        "the surface faces inward: a line from outside first crosses it along its normal"
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assets::cube::subdivided_cube;

    /// Checks `mesh` as the one medium of a scene.
    fn check_mesh(mesh: Mesh) -> Result<vnm_bake::Scene> {
        let medium = vnm_bake::Medium {
            name: "solid".to_owned(),
            mesh,
            sigma_t: [1.0; 3],
            ior: 1.5,
            roughness: 0.5,
            scatter: vnm_bake::DEFAULT_SCATTER,
            is_void: false,
        };
        let scene = vnm_bake::Scene {
            name: "test".to_owned(),
            media: vec![medium],
            warnings: Vec::new(),
            opaque: Vec::new(),
            lights: Vec::new(),
            cameras: Vec::new(),
        };
        check_scene(scene, Path::new("test.glb"))
    }

    #[test]
    fn check_rejects_open_inverted_and_degenerate_surfaces() {
        let cube = subdivided_cube(0.5, 2);
        assert!(check_mesh(cube.clone()).is_ok());
        let mut open = cube.clone();
        open.triangles.pop();
        assert!(check_mesh(open).is_err());
        let mut inverted = cube.clone();
        inverted.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        let error = check_mesh(inverted).expect_err("inverted").to_string();
        assert!(error.contains("solid"), "{error}");
        let mut flipped_one = cube.clone();
        flipped_one.triangles[0].swap(1, 2);
        assert!(check_mesh(flipped_one).is_err());
        let mut degenerate = cube.clone();
        let [a, b, _] = degenerate.triangles[0];
        degenerate.triangles.push([a, b, a]);
        assert!(check_mesh(degenerate).is_err());
        let mut out_of_range = cube;
        out_of_range.triangles[0][0] = u32::MAX;
        assert!(check_mesh(out_of_range).is_err());
    }
}
