//! The opaque surfaces of a scene as the GPU draws them: one vertex list whose `medium` is
//! [`OPAQUE_FLAG`] `|` the surface's index, its triangles, one material per surface, and the
//! sphere the shadow map is fitted to (the opaque surfaces and the translucent object together).
//! Positions are in the translucent object's bake frame: a moved object moves them the other way.

use std::sync::Arc;

use glam::{DMat3, DVec3, Vec2, Vec3};

use crate::error::{RenderError, Result};
use crate::model::gpu_data::{GpuOpaqueMaterial, GpuVertex, OPAQUE_FLAG};
use crate::model::turn::{turn_matrix, Turn, NO_TURN};

/// Where the translucent object stands in the scene: turned by `turn` about `pivot` (its bake's
/// bounding-sphere centre), then moved by `offset` (`RenderSettings::object_turn`,
/// `RenderSettings::object_offset`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjectPlacement {
    offset: Vec3,
    turn: Turn,
    pivot: Vec3,
    /// `turn_matrix(turn)`: the scene's directions from the bake frame's.
    rotation: DMat3,
}

impl ObjectPlacement {
    /// The object turned by `turn` about `pivot` (in its bake frame), then moved by `offset`.
    pub fn new(offset: Vec3, turn: Turn, pivot: Vec3) -> Self {
        Self {
            offset,
            turn,
            pivot,
            rotation: turn_matrix(turn),
        }
    }

    /// Translation, scene units.
    pub fn offset(&self) -> Vec3 {
        self.offset
    }

    /// The turn.
    pub fn turn(&self) -> Turn {
        self.turn
    }

    /// The point it turns about, in its bake frame.
    pub fn pivot(&self) -> Vec3 {
        self.pivot
    }

    /// Scene point `p` in the object's bake frame.
    pub fn point(&self, p: DVec3) -> DVec3 {
        let (offset, pivot) = (self.offset.as_dvec3(), self.pivot.as_dvec3());
        if self.turn == NO_TURN {
            return p - offset;
        }
        self.rotation.transpose() * (p - offset - pivot) + pivot
    }

    /// Scene direction `d` in the object's bake frame (exactly `d` for no turn).
    pub fn direction(&self, d: Vec3) -> Vec3 {
        if self.turn == NO_TURN {
            return d;
        }
        (self.rotation.transpose() * d.as_dvec3()).as_vec3()
    }

    /// Scene light `light` in the object's bake frame.
    pub fn light(&self, light: &crate::model::light::Light) -> crate::model::light::Light {
        light.placed(
            |p| self.point(p.as_dvec3()).as_vec3(),
            |d| self.direction(d),
        )
    }

    /// The object's bake-frame point `p` in the scene (the inverse of [`Self::point`]).
    pub fn scene_point(&self, p: Vec3) -> Vec3 {
        if self.turn == NO_TURN {
            return p + self.offset;
        }
        let pivot = self.pivot.as_dvec3();
        (self.rotation * (p.as_dvec3() - pivot) + pivot + self.offset.as_dvec3()).as_vec3()
    }

    /// The object's bake-frame direction `d` in the scene.
    pub fn scene_direction(&self, d: Vec3) -> Vec3 {
        if self.turn == NO_TURN {
            return d;
        }
        (self.rotation * d.as_dvec3()).as_vec3()
    }

    /// The scene's directions from the bake frame's, `turn_matrix(turn)`.
    pub fn rotation(&self) -> glam::Mat3 {
        self.rotation.as_mat3()
    }

    /// [`Self::scene_point`] as a matrix: the scene from the object's bake frame.
    pub fn scene_from_object(&self) -> glam::Mat4 {
        glam::Mat4::from_translation(self.offset + self.pivot)
            * glam::Mat4::from_mat3(self.rotation())
            * glam::Mat4::from_translation(-self.pivot)
    }

    /// [`Self::point`] as a matrix: the object's bake frame from the scene.
    pub fn object_from_scene(&self) -> glam::Mat4 {
        glam::Mat4::from_translation(self.pivot)
            * glam::Mat4::from_mat3(self.rotation().transpose())
            * glam::Mat4::from_translation(-(self.offset + self.pivot))
    }
}

/// Where an opaque surface stands: turned by `turn` about the centre of its bounds, then moved
/// by `offset` (`RenderSettings::opaque_turns`, `RenderSettings::opaque_offsets`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfacePlacement {
    /// Translation, scene units.
    pub offset: Vec3,
    /// The turn.
    pub turn: Turn,
}

impl SurfacePlacement {
    /// Surface `i`'s placement in `offsets` and `turns` (none past their ends).
    pub fn nth(offsets: &[Vec3], turns: &[Turn], i: usize) -> Self {
        Self {
            offset: offsets.get(i).copied().unwrap_or(Vec3::ZERO),
            turn: turns.get(i).copied().unwrap_or(NO_TURN),
        }
    }

    /// `mesh` placed: its positions and normals in the scene. Unturned, a translation in f64
    /// exactly as a mesh built there would be read.
    pub fn apply(&self, mesh: &vnm_bake::Mesh) -> vnm_bake::Mesh {
        let mut out = mesh.clone();
        let shift = self.offset.as_dvec3();
        if self.turn == NO_TURN {
            out.positions.iter_mut().for_each(|p| *p += shift);
            return out;
        }
        let pivot = mesh
            .bounds()
            .map_or(DVec3::ZERO, |(lo, hi)| (lo + hi) * 0.5);
        let rotation = turn_matrix(self.turn);
        out.positions
            .iter_mut()
            .for_each(|p| *p = rotation * (*p - pivot) + pivot + shift);
        out.normals
            .iter_mut()
            .for_each(|n| *n = (rotation * n.as_dvec3()).as_vec3());
        out
    }
}

/// The most distinct base-colour textures the opaque surfaces may have (the GPU's texture
/// array layers: wgpu's default limit).
pub const MAX_TEXTURES: usize = 256;

/// The opaque surfaces of a scene, flattened for the GPU.
#[derive(Clone, Debug, Default)]
pub struct OpaqueGeometry {
    /// Every surface's vertices, in surface order.
    pub vertices: Vec<GpuVertex>,
    /// Triangles, three indices each, into `vertices`.
    pub indices: Vec<u32>,
    /// Per surface, its material.
    pub materials: Vec<GpuOpaqueMaterial>,
    /// Per surface, its name.
    pub names: Vec<String>,
    /// Per surface, its triangle count.
    pub triangle_counts: Vec<usize>,
    /// The surfaces' base-colour images, each once (a layer each on the GPU).
    pub textures: Vec<Arc<vnm_bake::TextureImage>>,
    /// Per surface, its image in `textures`, if it has one.
    pub surface_textures: Vec<Option<usize>>,
    /// The bounding sphere of the opaque surfaces and the object together: what the shadow map
    /// covers.
    pub scene_sphere: (Vec3, f32),
}

impl OpaqueGeometry {
    /// The surfaces of `surfaces` around an object whose vertices are `object_positions`.
    /// Fails on more surfaces than [`OPAQUE_FLAG`] leaves indices for, or on more vertices
    /// than a `u32` index reaches.
    pub fn new(
        surfaces: &[vnm_bake::OpaqueSurface],
        object_positions: &[[f32; 3]],
    ) -> Result<Self> {
        Self::placed(surfaces, object_positions, &[], &ObjectPlacement::default())
    }

    /// [`Self::new`] with surface `i` placed by `placements[i]` (none past the end) and
    /// everything in the bake frame of the translucent object placed by `object`.
    pub fn placed(
        surfaces: &[vnm_bake::OpaqueSurface],
        object_positions: &[[f32; 3]],
        placements: &[SurfacePlacement],
        object: &ObjectPlacement,
    ) -> Result<Self> {
        if surfaces.len() >= OPAQUE_FLAG as usize {
            return Err(RenderError::InvalidSettings(format!(
                "{} opaque surfaces: at most {} are supported",
                surfaces.len(),
                OPAQUE_FLAG - 1
            )));
        }
        let mut out = Self::default();
        for (index, surface) in surfaces.iter().enumerate() {
            let placed = placements
                .get(index)
                .copied()
                .unwrap_or_default()
                .apply(&surface.mesh);
            let mesh = &placed;
            let base = u32::try_from(out.vertices.len())
                .ok()
                .filter(|b| b.checked_add(mesh.positions.len() as u32).is_some())
                .ok_or_else(|| {
                    RenderError::InvalidSettings(
                        "the opaque surfaces have more vertices than a u32 indexes".into(),
                    )
                })?;
            out.vertices
                .extend(mesh.positions.iter().enumerate().map(|(i, p)| {
                    GpuVertex {
                        position: object.point(*p).as_vec3().to_array(),
                        normal: object
                            .direction(mesh.normals.get(i).copied().unwrap_or(Vec3::Y))
                            .to_array(),
                        medium: OPAQUE_FLAG | index as u32,
                        uv: surface
                            .texture
                            .as_ref()
                            .and_then(|t| t.uvs.get(i))
                            .copied()
                            .unwrap_or_default(),
                    }
                }));
            out.indices
                .extend(mesh.triangles.iter().flatten().map(|i| base + i));
            let m = surface.material;
            out.materials.push(GpuOpaqueMaterial {
                base_color: Vec3::from(m.base_color),
                metallic: m.metallic,
                roughness: m.roughness,
                _pad0: 0,
                _pad1: 0,
                _pad2: 0,
            });
            out.names.push(surface.name.clone());
            out.triangle_counts.push(mesh.triangles.len());
            let texture = surface.texture.as_ref().map(|t| {
                match out.textures.iter().position(|i| Arc::ptr_eq(i, &t.image)) {
                    Some(layer) => layer,
                    None => {
                        out.textures.push(t.image.clone());
                        out.textures.len() - 1
                    }
                }
            });
            out.surface_textures.push(texture);
        }
        if out.textures.len() > MAX_TEXTURES {
            return Err(RenderError::InvalidSettings(format!(
                "the opaque surfaces have {} base-colour textures: at most {MAX_TEXTURES} are \
                 supported",
                out.textures.len()
            )));
        }
        let points: Vec<[f32; 3]> = out
            .vertices
            .iter()
            .map(|v| v.position)
            .chain(object_positions.iter().copied())
            .collect();
        out.scene_sphere = crate::model::view::bounding_sphere(&points);
        Ok(out)
    }

    /// Whether there is no opaque surface.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// The base-colour texture's linear RGB where `hit` (a hit of [`crate::view_paths::opaque_tracer`]
    /// over these surfaces: its `medium` the surface, its `triangle` the index among
    /// `indices`' triangles) lies, bilinear at the finest level; white on a surface without one.
    pub fn texture_at(&self, hit: &vnm_bake::Hit) -> Vec3 {
        let surface = hit.medium as usize;
        let Some(Some(layer)) = self.surface_textures.get(surface) else {
            return Vec3::ONE;
        };
        let t = hit.triangle as usize * 3;
        let Some(corners) = self.indices.get(t..t + 3) else {
            return Vec3::ONE;
        };
        let [a, b, c] = [0, 1, 2].map(|k| Vec2::from(self.vertices[corners[k] as usize].uv));
        let [u, v] = hit.barycentric.map(|x| x as f32);
        let uv = a * (1.0 - u - v) + b * u + c * v;
        Vec3::from(self.textures[*layer].sample(uv.to_array()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vnm_bake::{Mesh, OpaqueMaterial, OpaqueSurface};

    #[test]
    fn the_placement_matrices_are_its_point_maps() {
        let placement = ObjectPlacement::new(
            Vec3::new(1.5, -0.25, 3.0),
            [12.0, 37.0, -20.0],
            Vec3::new(0.2, 0.4, -0.6),
        );
        for p in [
            Vec3::ZERO,
            Vec3::new(1.0, 2.0, -3.0),
            Vec3::new(-0.5, 0.1, 0.7),
        ] {
            let scene = placement.scene_from_object().transform_point3(p);
            assert!(scene.distance(placement.scene_point(p)) < 1e-5, "{p}");
            let back = placement.object_from_scene().transform_point3(scene);
            assert!(back.distance(p) < 1e-5, "{p}");
            let point = placement.point(scene.as_dvec3()).as_vec3();
            assert!(point.distance(p) < 1e-5, "{p}");
        }
    }

    fn square(y: f64, name: &str) -> OpaqueSurface {
        let p = |x: f64, z: f64| glam::DVec3::new(x, y, z);
        OpaqueSurface {
            name: name.into(),
            mesh: Mesh {
                positions: vec![p(-1.0, -1.0), p(1.0, -1.0), p(1.0, 1.0), p(-1.0, 1.0)],
                normals: vec![Vec3::Y; 4],
                triangles: vec![[0, 2, 1], [0, 3, 2]],
            },
            material: OpaqueMaterial {
                base_color: [0.25, 0.5, 0.75],
                metallic: 0.5,
                roughness: 0.3,
            },
            texture: None,
        }
    }

    #[test]
    fn surfaces_are_flagged_indexed_and_offset() {
        let g =
            OpaqueGeometry::new(&[square(0.0, "a"), square(1.0, "b")], &[[0.0, 5.0, 0.0]]).unwrap();
        assert_eq!(g.vertices.len(), 8);
        assert_eq!(g.vertices[0].medium, OPAQUE_FLAG);
        assert_eq!(g.vertices[7].medium, OPAQUE_FLAG | 1);
        assert_eq!(&g.indices[6..9], &[4, 6, 5]);
        assert_eq!(g.materials[1].base_color, Vec3::new(0.25, 0.5, 0.75));
        assert_eq!(g.names, ["a", "b"]);
        // The sphere holds the object's point too.
        let (c, r) = g.scene_sphere;
        assert!(c.distance(Vec3::new(0.0, 5.0, 0.0)) <= r * 1.0001);
        assert!(c.distance(Vec3::new(1.0, 0.0, 1.0)) <= r * 1.0001);
    }
}
