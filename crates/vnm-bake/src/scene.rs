//! The scene model: an ordered list of media, each a closed triangle mesh (DESIGN §2), the
//! opaque surfaces around them, drawn and shaded but never baked, and the lights (DESIGN §9).

mod cameras;
mod lights;
mod objects;
mod overlap;
mod textures;

pub(crate) use cameras::default_camera_name;
pub use cameras::SceneCamera;
pub(crate) use lights::default_light_name;
pub use lights::{LightKind, SceneLight};
pub use textures::{srgb_to_linear, SurfaceTexture, TextureImage, TextureWrap};

use std::path::{Path, PathBuf};

use glam::DVec3;

use crate::error::{BakeError, Result};
use crate::grid::Grid;
use crate::mesh::Mesh;
use crate::winding::WindingTree;

/// One region of the scene: a mesh bounding it and what fills it.
#[derive(Clone, Debug, PartialEq)]
pub struct Medium {
    /// Name shown to users (material name).
    pub name: String,
    /// The closed surface bounding the region.
    pub mesh: Mesh,
    /// Extinction coefficient per scene unit, RGB, finite and >= 0.
    pub sigma_t: [f32; 3],
    /// Index of refraction.
    pub ior: f32,
    /// Perceptual surface roughness in [0, 1] (glTF `roughnessFactor`; the GGX alpha is its
    /// square). Not baked: a slider changes it without a re-bake.
    pub roughness: f32,
    /// How light leaves it, in [0, 1]: 1 diffuses it (the VNM term alone: jelly, wax, skin), 0
    /// lets the camera see through (clear glass, water, wine); between, a mix. Not baked.
    pub scatter: f32,
    /// Empty space (a cavity): it carves earlier media and gets no LUT channel.
    pub is_void: bool,
}

/// What an opaque surface is made of: glTF's metallic-roughness model, shaded with the same GGX
/// lobe, environment and lights as the translucent surfaces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpaqueMaterial {
    /// Linear base colour, RGB in [0, 1] (glTF `baseColorFactor`, MTL `Kd`).
    pub base_color: [f32; 3],
    /// Metalness in [0, 1]: 0 a dielectric (diffuse base colour, F0 = 0.04), 1 a metal (F0 = the
    /// base colour, no diffuse).
    pub metallic: f32,
    /// Perceptual roughness in [0, 1] (the GGX alpha is its square).
    pub roughness: f32,
}

impl OpaqueMaterial {
    /// What a scene TOML `[[opaque]]` or an MTL material gets for what it does not say: light
    /// grey (0.8, MTL's customary `Kd`), a dielectric, half rough.
    pub const PLAIN: OpaqueMaterial = OpaqueMaterial {
        base_color: [0.8; 3],
        metallic: 0.0,
        roughness: 0.5,
    };
}

/// A surface light does not enter (a floor, a table, a wall): drawn, shaded and casting shadows,
/// never voxelized or baked.
#[derive(Clone, Debug, PartialEq)]
pub struct OpaqueSurface {
    /// Name shown to users (the node's or material's name).
    pub name: String,
    /// Its triangles, in scene space; open meshes and single-sided sheets are fine.
    pub mesh: Mesh,
    /// What it is made of.
    pub material: OpaqueMaterial,
    /// Its base-colour texture (times `material.base_color`), if it has one.
    pub texture: Option<SurfaceTexture>,
}

impl OpaqueSurface {
    /// Appends `part` to the mesh, with its texture coordinates `uvs` (one per vertex of `part`)
    /// when the surface is textured; a textured surface's part without them gets `(0, 0)`.
    pub fn append(&mut self, part: &Mesh, uvs: Option<&[[f32; 2]]>) {
        self.mesh.append(part);
        if let Some(texture) = &mut self.texture {
            match uvs {
                Some(uvs) => texture.uvs.extend_from_slice(uvs),
                None => texture
                    .uvs
                    .extend(std::iter::repeat_n([0.0; 2], part.positions.len())),
            }
        }
    }
}

/// An ordered list of media; later media override earlier ones where interiors overlap. The
/// opaque surfaces around them and the lights are kept beside the media and never baked.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// Human-readable name.
    pub name: String,
    /// Media in painter's order.
    pub media: Vec<Medium>,
    /// Opaque surfaces (drawn and shaded, not baked).
    pub opaque: Vec<OpaqueSurface>,
    /// Lights, in file order; empty: the renderer's default light.
    pub lights: Vec<SceneLight>,
    /// Cameras, in file order (glTF perspective cameras); a renderer may look through one.
    pub cameras: Vec<SceneCamera>,
    /// Warnings raised while importing (open meshes, degenerate triangles, ...).
    pub warnings: Vec<String>,
}

/// An open mesh whose winding number is ambiguous at more than this share of its bounds' voxels
/// gets a warning.
pub const AMBIGUOUS_WARNING_SHARE: f64 = 0.2;

/// The share of a 16^3 lattice of voxel centres over `mesh`'s bounds where its winding number
/// lies between 1/4 and 3/4 (neither clearly outside nor clearly inside).
pub fn ambiguous_share(mesh: &Mesh) -> f64 {
    const N: usize = 16;
    let Some((lo, hi)) = mesh.bounds() else {
        return 0.0;
    };
    let tree = WindingTree::new(
        mesh.triangles
            .iter()
            .map(|t| t.map(|i| mesh.positions[i as usize]))
            .collect(),
    );
    let size = (hi - lo).max(DVec3::splat((hi - lo).max_element() * 1e-3));
    let mut ambiguous = 0;
    for i in 0..N * N * N {
        let cell = DVec3::new((i % N) as f64, ((i / N) % N) as f64, (i / (N * N)) as f64);
        let w = tree
            .winding_number(lo + (cell + 0.5) / N as f64 * size)
            .abs();
        if (0.25..=0.75).contains(&w) {
            ambiguous += 1;
        }
    }
    ambiguous as f64 / (N * N * N) as f64
}

/// Default index of refraction of a medium that does not say (glTF's default).
pub const DEFAULT_IOR: f32 = 1.5;

/// Default roughness of a medium that does not say: a scene TOML or MTL without the key, a glTF
/// primitive without a material (a glTF material without `roughnessFactor` gets glTF's own
/// default, 1). Smooth but not a mirror, like polished jelly or plastic (docs/DECISIONS.md).
pub const DEFAULT_ROUGHNESS: f32 = 0.2;

/// Default `scatter` of a medium that does not say: 1, the paper's diffuse translucency (a glTF
/// material with `KHR_materials_transmission` gets `1 - transmissionFactor` instead).
pub const DEFAULT_SCATTER: f32 = 1.0;

/// The roughness of an MTL `Ns` (Phong exponent), by Walter et al. 2007's equivalence of a
/// Phong lobe of exponent `Ns` with a microfacet lobe of width `alpha = sqrt(2 / (Ns + 2))`,
/// and `roughness = sqrt(alpha)`: Ns 0 is 1, Ns 1000 is 0.211. NaN or negative `Ns` counts as 0.
pub fn roughness_from_phong_exponent(ns: f32) -> f32 {
    let ns = if ns.is_finite() {
        ns.max(0.0)
    } else if ns > 0.0 {
        f32::MAX
    } else {
        0.0
    };
    (2.0 / (ns + 2.0)).sqrt().sqrt()
}

impl Scene {
    /// Bounds of every medium together, or `None` when no medium has a vertex. Opaque surfaces
    /// are left out: the bake's grid fits the translucent media.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        self.media
            .iter()
            .filter_map(|m| m.mesh.bounds())
            .reduce(|(a0, a1), (b0, b1)| (a0.min(b0), a1.max(b1)))
    }

    /// The grid a bake at `res` puts over the media: `res` voxels along the longest axis of
    /// [`Scene::bounds`] ([`Grid::fit`]). [`crate::bake()`] bakes on this grid.
    pub fn grid(&self, res: u32) -> Result<Grid> {
        let (lo, hi) = self
            .bounds()
            .ok_or_else(|| BakeError::InvalidOptions("the scene has no vertex".into()))?;
        Grid::fit(lo, hi, res)
    }

    /// The LUT channel of each medium: non-void media get 0, 1, 2, ... in order; void media none.
    pub fn channels(&self) -> Vec<Option<u32>> {
        let mut next = 0;
        self.media
            .iter()
            .map(|m| {
                (!m.is_void).then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect()
    }

    /// Number of LUT channels (non-void media).
    pub fn channel_count(&self) -> usize {
        self.media.iter().filter(|m| !m.is_void).count()
    }

    /// Why the scene has nothing to bake, when it has no medium (opaque surfaces only): the
    /// surfaces named, and what makes a medium in each format; `None` when it has one.
    pub fn nothing_to_bake(&self) -> Option<String> {
        self.media.is_empty().then(|| {
            format!(
                "the scene has only opaque surfaces ({}): nothing translucent to bake (a medium \
                 is a glTF material with KHR_materials_transmission, KHR_materials_volume or \
                 extras.vnm, or a primitive without a material; an MTL material with vnm_ keys; \
                 a TOML [[medium]])",
                name_list(self.opaque.iter().map(|o| o.name.as_str()))
            )
        })
    }

    /// Multiplies every position by `factor`, lights' positions and ranges included (sigma_t is
    /// per scene unit and is left alone, as are light intensities).
    pub fn scaled(&self, factor: f64) -> Scene {
        let mut out = self.clone();
        let meshes = out
            .media
            .iter_mut()
            .map(|m| &mut m.mesh)
            .chain(out.opaque.iter_mut().map(|o| &mut o.mesh));
        for mesh in meshes {
            for p in &mut mesh.positions {
                *p *= factor;
            }
        }
        let scale = |v: &mut [f32; 3]| *v = v.map(|c| (c as f64 * factor) as f32);
        for light in &mut out.lights {
            match &mut light.kind {
                LightKind::Directional { .. } => {}
                LightKind::Point { position } | LightKind::Spot { position, .. } => scale(position),
            }
            if let Some(range) = &mut light.range {
                *range = (*range as f64 * factor) as f32;
            }
        }
        for camera in &mut out.cameras {
            scale(&mut camera.position);
        }
        out
    }

    /// Checks what every importer must guarantee: at most 254 media, not all void, finite positions,
    /// indices in range, non-empty meshes, finite non-negative sigma_t, a finite positive ior and
    /// a roughness and a scatter in [0, 1] (NaN refused);
    /// opaque surfaces get the same mesh checks (open meshes are fine for them) and a base colour,
    /// metallic and roughness in [0, 1]. Drops zero-area triangles and records them, open media
    /// and non-manifold edges, opaque surfaces that cut into a medium and void media apart from
    /// every other medium (they carve nothing) as warnings; fills in missing normals. Checks
    /// every light ([`SceneLight::validate`]) and scales its direction or axis to unit length. A
    /// scene of opaque surfaces only is valid (it renders, but has nothing to bake:
    /// [`Scene::nothing_to_bake`]); a scene of no mesh is refused.
    pub fn validate(mut self, path: &Path) -> Result<Scene> {
        if self.media.is_empty() && self.opaque.is_empty() {
            return Err(BakeError::scene(path, "the scene has no mesh"));
        }
        if self.media.len() > 254 {
            return Err(BakeError::scene(
                path,
                format!("{} media; at most 254 are supported", self.media.len()),
            ));
        }
        if !self.media.is_empty() && self.media.iter().all(|m| m.is_void) {
            return Err(BakeError::scene(
                path,
                "every medium is void: nothing to render",
            ));
        }
        let mut warnings = std::mem::take(&mut self.warnings);
        let mut flat = vec![false; self.media.len()];
        for (m, flat) in self.media.iter_mut().zip(&mut flat) {
            let what = format!("medium \"{}\"", m.name);
            if let Some(c) = m.sigma_t.iter().find(|c| !c.is_finite() || **c < 0.0) {
                return Err(BakeError::scene(
                    path,
                    format!("{what}: sigma_t component {c} must be finite and >= 0"),
                ));
            }
            if !m.ior.is_finite() || m.ior <= 0.0 {
                return Err(BakeError::scene(
                    path,
                    format!("{what}: ior {} must be finite and > 0", m.ior),
                ));
            }
            if !(0.0..=1.0).contains(&m.roughness) {
                return Err(BakeError::scene(
                    path,
                    format!("{what}: roughness {} must be in [0, 1]", m.roughness),
                ));
            }
            if !(0.0..=1.0).contains(&m.scatter) {
                return Err(BakeError::scene(
                    path,
                    format!("{what}: scatter {} must be in [0, 1]", m.scatter),
                ));
            }
            let report = check_mesh(path, &what, &mut m.mesh, &mut warnings)?;
            // A flat sheet (a glTF material with transmission and no volume on a quad: glass
            // thin-walled by the spec) encloses nothing to bake.
            if !m.is_void && is_flat(&m.mesh) {
                warnings.push(format!(
                    "{what}: its mesh is a flat sheet and encloses no volume (thin-walled \
                     transmission is not modelled): left out"
                ));
                *flat = true;
                continue;
            }
            if report.boundary_edges > 0 {
                warnings.push(format!(
                    "{what}: the mesh is open ({} boundary edge(s)); inside/outside is decided by \
                     its generalized winding number",
                    report.boundary_edges
                ));
                let share = ambiguous_share(&m.mesh);
                if share > AMBIGUOUS_WARNING_SHARE {
                    warnings.push(format!(
                        "{}: {what}: the winding number is ambiguous (between 1/4 and 3/4) at \
                         {:.0}% of the voxels of its bounds: the mesh hardly encloses a volume, \
                         so its inside is unreliable",
                        path.display(),
                        share * 100.0
                    ));
                }
            }
            if report.boundary_edges == 0
                && m.mesh.closure() == crate::mesh_check::Closure::Unoriented
            {
                warnings.push(format!(
                    "{what}: the mesh is closed but some triangles are flipped (an edge is not used \
                     as often in each direction); inside/outside is decided by crossing parity, \
                     so regions it covers twice read as outside"
                ));
            }
            if report.nonmanifold_edges > 0 {
                warnings.push(format!(
                    "{what}: {} non-manifold edge(s) (used by more than two triangles)",
                    report.nonmanifold_edges
                ));
            }
            m.mesh.fill_missing_normals();
        }
        let mut left_out = flat.into_iter();
        self.media.retain(|_| !left_out.next().unwrap_or(false));
        if self.media.is_empty() && self.opaque.is_empty() {
            return Err(BakeError::scene(
                path,
                "every medium is a flat sheet: nothing to render",
            ));
        }
        if !self.media.is_empty() && self.media.iter().all(|m| m.is_void) {
            return Err(BakeError::scene(
                path,
                "every medium left is void: nothing to render",
            ));
        }
        for o in &mut self.opaque {
            let what = format!("opaque \"{}\"", o.name);
            let OpaqueMaterial {
                base_color,
                metallic,
                roughness,
            } = o.material;
            let unit = |x: f32| (0.0..=1.0).contains(&x);
            if let Some(c) = base_color.iter().find(|c| !unit(**c)) {
                return Err(BakeError::scene(
                    path,
                    format!("{what}: base_color component {c} must be finite and in [0, 1]"),
                ));
            }
            for (key, value) in [("metallic", metallic), ("roughness", roughness)] {
                if !unit(value) {
                    return Err(BakeError::scene(
                        path,
                        format!("{what}: {key} {value} must be finite and in [0, 1]"),
                    ));
                }
            }
            // Open meshes, sheets and non-manifold edges are fine: nothing is inside an opaque
            // surface.
            check_mesh(path, &what, &mut o.mesh, &mut warnings)?;
            o.mesh.fill_missing_normals();
            if let Some(texture) = &o.texture {
                if texture.uvs.len() != o.mesh.positions.len() {
                    return Err(BakeError::scene(
                        path,
                        format!(
                            "{what}: {} texture coordinates for {} vertices",
                            texture.uvs.len(),
                            o.mesh.positions.len()
                        ),
                    ));
                }
                if let Some(i) = texture
                    .uvs
                    .iter()
                    .position(|uv| !uv.iter().all(|c| c.is_finite()))
                {
                    return Err(BakeError::scene(
                        path,
                        format!("{what}: texture coordinate {i} is not finite"),
                    ));
                }
            }
        }
        for light in &mut self.lights {
            light.validate().map_err(|m| BakeError::scene(path, m))?;
            light.normalize();
        }
        for camera in &self.cameras {
            camera.validate().map_err(|m| BakeError::scene(path, m))?;
        }
        warnings.extend(self.opaque_cuts());
        warnings.extend(self.stray_voids());
        self.warnings = warnings;
        Ok(self)
    }

    /// The media in groups whose bounds overlap, directly or through others (each group a
    /// separate object, baked on its own grid: [`Scene::translucent_objects`]), in order of their
    /// first medium; a cavity lies within what it carves and joins its group.
    pub fn medium_groups(&self) -> Vec<Vec<usize>> {
        let bounds: Vec<Option<(DVec3, DVec3)>> =
            self.media.iter().map(|m| m.mesh.bounds()).collect();
        let overlap = |a: usize, b: usize| match (bounds[a], bounds[b]) {
            (Some((alo, ahi)), Some((blo, bhi))) => alo.cmple(bhi).all() && blo.cmple(ahi).all(),
            _ => false,
        };
        // Union-find over the pairs that overlap.
        let mut parent: Vec<usize> = (0..self.media.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for a in 0..self.media.len() {
            for b in a + 1..self.media.len() {
                if overlap(a, b) {
                    let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                    parent[ra.max(rb)] = ra.min(rb);
                }
            }
        }
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut group_of_root = std::collections::HashMap::new();
        for i in 0..self.media.len() {
            let r = root(&mut parent, i);
            let g = *group_of_root.entry(r).or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
            groups[g].push(i);
        }
        groups
    }

    /// A warning for each opaque surface that cuts into a non-void medium (see
    /// [`overlap::cuts_into`]).
    fn opaque_cuts(&self) -> Vec<String> {
        let mut trees: Vec<Option<WindingTree>> = self.media.iter().map(|_| None).collect();
        let mut warnings = Vec::new();
        for o in &self.opaque {
            for (m, tree) in self.media.iter().zip(&mut trees) {
                if !m.is_void && overlap::cuts_into(&o.mesh, &m.mesh, tree) {
                    warnings.push(format!(
                        "opaque \"{}\" cuts into medium \"{}\": the medium is baked whole and \
                         each pixel shows the nearer surface",
                        o.name, m.name
                    ));
                }
            }
        }
        warnings
    }
}

/// Whether every vertex of `mesh` lies within a millionth of its bounds' diagonal of the plane
/// of its largest triangle: a flat sheet, which encloses no volume.
fn is_flat(mesh: &Mesh) -> bool {
    let Some((lo, hi)) = mesh.bounds() else {
        return true;
    };
    let diagonal = (hi - lo).length();
    let largest = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            ((b - a).cross(c - a), a)
        })
        .max_by(|x, y| x.0.length_squared().total_cmp(&y.0.length_squared()));
    let Some((normal, on)) = largest.filter(|(n, _)| n.length_squared() > 0.0) else {
        return true;
    };
    let normal = normal.normalize();
    mesh.positions
        .iter()
        .all(|p| (*p - on).dot(normal).abs() <= 1e-6 * diagonal)
}

/// The mesh checks media and opaque surfaces share: finite positions, indices in range,
/// zero-area triangles dropped (with a warning), not empty. `what` names the mesh's owner.
fn check_mesh(
    path: &Path,
    what: &str,
    mesh: &mut Mesh,
    warnings: &mut Vec<String>,
) -> Result<crate::mesh_check::MeshReport> {
    let n = mesh.positions.len();
    if let Some((i, p)) = mesh
        .positions
        .iter()
        .enumerate()
        .find(|(_, p)| !p.is_finite())
    {
        return Err(BakeError::scene(
            path,
            format!("{what}: vertex {i} is not finite ({p})"),
        ));
    }
    if let Some(t) = mesh
        .triangles
        .iter()
        .find(|t| t.iter().any(|i| *i as usize >= n))
    {
        return Err(BakeError::scene(
            path,
            format!("{what}: triangle {t:?} indexes past the {n} vertices"),
        ));
    }
    let mut report = crate::mesh_check::check(mesh);
    if report.degenerate > 0 {
        warnings.push(format!(
            "{what}: dropped {} zero-area triangle(s)",
            report.degenerate
        ));
        mesh.triangles = std::mem::take(&mut report.kept);
    }
    if mesh.triangles.is_empty() {
        return Err(BakeError::scene(path, format!("{what}: the mesh is empty")));
    }
    Ok(report)
}

/// `"a", "b", "c"` for at most five names, then how many more.
fn name_list<'a>(names: impl ExactSizeIterator<Item = &'a str>) -> String {
    const SHOWN: usize = 5;
    let total = names.len();
    let mut list: Vec<String> = names.take(SHOWN).map(|n| format!("\"{n}\"")).collect();
    if total > SHOWN {
        list.push(format!("and {} more", total - SHOWN));
    }
    list.join(", ")
}

/// A path relative to a scene file's directory.
pub(crate) fn resolve_relative(scene_file: &Path, relative: &str) -> PathBuf {
    scene_file
        .parent()
        .unwrap_or_else(|| Path::new("."))
        .join(relative)
}
