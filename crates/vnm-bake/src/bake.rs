//! A complete bake as data ([`Bake`]): everything a .vnm file holds. The pipeline that makes
//! one is the `pipeline` module; the file format is `bakefile`.

use glam::DVec3;

use crate::grid::Grid;
use crate::scene::{OpaqueSurface, DEFAULT_ROUGHNESS, DEFAULT_SCATTER};
use crate::table::{Lut, LutMethod};

fn default_roughness() -> f32 {
    DEFAULT_ROUGHNESS
}

fn default_scatter() -> f32 {
    DEFAULT_SCATTER
}

/// One medium as the bake file records it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MediumInfo {
    /// Name.
    pub name: String,
    /// Extinction per scene unit (the default the renderer starts from; nothing baked uses it).
    pub sigma_t: [f32; 3],
    /// Index of refraction.
    pub ior: f32,
    /// Perceptual surface roughness in [0, 1]; [`DEFAULT_ROUGHNESS`] when a bake file
    /// written before the key existed does not say.
    #[serde(default = "default_roughness")]
    pub roughness: f32,
    /// How light leaves it, in [0, 1] (1 the VNM term, 0 seen through); [`DEFAULT_SCATTER`]
    /// when a bake file written before the key existed does not say.
    #[serde(default = "default_scatter")]
    pub scatter: f32,
    /// LUT channel; `None` for void media.
    pub channel: Option<u32>,
}

/// The meshes of the scene, kept in the bake so that it renders without the source files.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BakedMesh {
    /// Vertex positions (world space).
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Vertex index triples.
    pub triangles: Vec<[u32; 3]>,
    /// Medium index of each triangle.
    pub triangle_medium: Vec<u32>,
    /// 1 where the triangle is part of the exterior-facing (rendered) surface.
    pub triangle_exterior: Vec<u8>,
}

/// Where the time of a bake went, seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BakeTimings {
    /// Building the BVH.
    pub bvh_s: f64,
    /// Voxel labels and exterior.
    pub labels_s: f64,
    /// Exterior-facing triangles, surface voxels and points.
    pub surface_s: f64,
    /// The LUT.
    pub lut_s: f64,
}

/// A complete bake: everything a .vnm file holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Bake {
    /// The voxel grid.
    pub grid: Grid,
    /// Media in painter's order.
    pub media: Vec<MediumInfo>,
    /// `[nz, ny, nx]` labels: 0 empty, k = 1 + medium index.
    pub labels: Vec<u8>,
    /// Linear voxel index of each surface voxel in numbering order.
    pub surface_voxels: Vec<u32>,
    /// Endpoint of each surface voxel, world space.
    pub surface_points: Vec<[f32; 3]>,
    /// Unit normal at each endpoint, pointing to the exterior.
    pub surface_normals: Vec<[f32; 3]>,
    /// Medium (index into `media`) on the solid side of the surface at each endpoint.
    pub surface_medium: Vec<u32>,
    /// Per-channel path lengths.
    pub lut: Lut,
    /// The scene's meshes.
    pub mesh: BakedMesh,
    /// How the LUT was computed.
    pub method: LutMethod,
    /// The `--res` it was baked at.
    pub res: u32,
    /// Where the time went (zero for a bake read from a file).
    pub timings: BakeTimings,
}

impl Bake {
    /// The bake of no translucent object, for a scene of opaque surfaces only whose bounds are
    /// `[lo, hi]`: no medium, one empty voxel over the bounds, no surface voxel and no pair;
    /// its mesh is the bounds' two corners and no triangle, so a renderer frames the surfaces
    /// as it frames an object. Built in code to render the surroundings alone, never baked or
    /// written (`write_bake` refuses it).
    pub fn empty(lo: DVec3, hi: DVec3) -> Bake {
        let extent = (hi - lo).max_element();
        let voxel_size = if extent.is_finite() && extent > 0.0 {
            extent
        } else {
            1.0
        };
        Bake {
            grid: Grid {
                origin: lo.to_array(),
                voxel_size,
                dims: [1; 3],
            },
            media: Vec::new(),
            labels: vec![0],
            surface_voxels: Vec::new(),
            surface_points: Vec::new(),
            surface_normals: Vec::new(),
            surface_medium: Vec::new(),
            lut: Lut {
                surface_count: 0,
                channels: 0,
                scale: 1.0,
                data: crate::table::LutData::U16(Vec::new()),
            },
            mesh: BakedMesh {
                positions: vec![lo.as_vec3().to_array(), hi.as_vec3().to_array()],
                normals: vec![[0.0, 1.0, 0.0]; 2],
                ..BakedMesh::default()
            },
            method: LutMethod::Exact,
            res: 1,
            timings: BakeTimings::default(),
        }
    }

    /// [`Bake::empty`] over the bounds of `surfaces` (a scene's opaque surfaces); `None` when
    /// they have no vertex.
    pub fn around(surfaces: &[OpaqueSurface]) -> Option<Bake> {
        let (lo, hi) = surfaces
            .iter()
            .filter_map(|s| s.mesh.bounds())
            .reduce(|(a0, a1), (b0, b1)| (a0.min(b0), a1.max(b1)))?;
        Some(Bake::empty(lo, hi))
    }

    /// Whether this is the bake of no translucent object ([`Bake::empty`]): it has no medium.
    pub fn is_empty(&self) -> bool {
        self.media.is_empty()
    }

    /// Surface id of every voxel (`u32::MAX` for voxels that are not surface voxels), linear
    /// voxel order.
    pub fn voxel_surface_ids(&self) -> Vec<u32> {
        let mut ids = vec![u32::MAX; self.grid.voxel_count()];
        for (id, v) in self.surface_voxels.iter().enumerate() {
            ids[*v as usize] = id as u32;
        }
        ids
    }

    /// Surface point `i` as a vector.
    pub fn surface_point(&self, i: usize) -> DVec3 {
        glam::Vec3::from(self.surface_points[i]).as_dvec3()
    }

    /// LUT channel of each medium (`None` for void media).
    pub fn channel_of_medium(&self) -> Vec<Option<u32>> {
        self.media.iter().map(|m| m.channel).collect()
    }

    /// The label of each medium's channel: `label_channel[label]` (`label` 0 is empty).
    pub fn label_channel(&self) -> Vec<Option<u32>> {
        std::iter::once(None)
            .chain(self.media.iter().map(|m| m.channel))
            .collect()
    }

    /// Number of LUT channels.
    pub fn channel_count(&self) -> usize {
        self.lut.channels
    }
}
