//! The camera's paths through the media, for the see-through term (DESIGN §9, "Seeing through").
//!
//! Each pixel's camera ray is traced through the object's meshes on the CPU, in f64, by the one
//! mesh tracer ([`vnm_bake::MeshTracer`]): refracted by Snell's law at every interface between
//! two media of different ior (outer and inner: air → glass → wine → glass → air), weighted by
//! the Fresnel transmittance there ([`fresnel_transmittance`], the same exact unpolarized
//! Fresnel as the gather's), and reflected where the interface reflects totally, for at most
//! [`MAX_PATH_EVENTS`] events (a path past them is dropped: it carries no light). What the
//! medium is on each side of a crossing is decided by the tracer's own inside rule (winding
//! numbers for open meshes) just before and past it, in painter's order, so coincident faces
//! (wine against the inside of its glass) are one interface.
//!
//! A path keeps its length in each LUT channel it crossed, so that a sigma_t change re-weights
//! it without a new trace ([`ViewPaths`] depends on the camera, the image size, the object's
//! placement and the media's ior only, [`ViewPathKey`]). Its direction out of the object is
//! what the see-through pass looks up in the environment.

use glam::{DVec3, Mat4, Vec3};
use rayon::prelude::*;

use crate::error::{RenderError, Result};
use crate::model::gpu_data::GpuViewPath;
use crate::model::opaque_textures::srgb8_code;
use crate::model::optics::fresnel_transmittance;

pub use crate::model::limits::{MAX_PATH_EVENTS, NO_CHANNEL, NO_SURFACE, PATH_CHANNELS};

/// Steps (crossings, events or not) a path may take: a path that stalls on an edge ends.
const MAX_PATH_STEPS: u32 = 64;

/// Crossings within this many voxels of each other along a path are one interface (coincident
/// faces of two media).
const JOIN_VOXELS: f64 = 1e-4;

/// How far past an interface, in voxels, the medium beyond it is asked.
const PROBE_VOXELS: f64 = 2e-3;

/// How a path ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathEnd {
    /// The camera ray meets no medium: the path is the camera ray itself.
    Missed,
    /// It left the object towards [`ViewPath::exit_dir`].
    Left,
    /// It had more than [`MAX_PATH_EVENTS`] events (dropped: throughput 0).
    TooManyEvents,
    /// It crossed more than [`PATH_CHANNELS`] distinct channels (dropped: throughput 0).
    TooManyChannels,
}

/// One camera ray's transmitted branch through the media.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewPath {
    /// Unit direction of the ray that leaves the object (the camera ray's where it missed).
    pub exit_dir: DVec3,
    /// Where it leaves the object (the camera ray's origin where it missed).
    pub exit_point: DVec3,
    /// Product of the Fresnel transmittances of the interfaces it crossed (a total internal
    /// reflection weighs 1); 0 for a dropped path.
    pub throughput: f64,
    /// `(channel, length)` of each LUT channel it crossed, in the order first entered (the
    /// surface medium's first); `None` after the last.
    pub lengths: [Option<(u32, f64)>; PATH_CHANNELS],
    /// Refractions and total internal reflections.
    pub events: u32,
    /// How it ended.
    pub end: PathEnd,
    /// The opaque surface the ray that leaves meets first: its index, the point and the unit
    /// shading normal there.
    pub hit: Option<(u32, DVec3, DVec3)>,
    /// The surface's base-colour texture there, as [`GpuViewPath::hit_texture`] packs it
    /// (`u32::MAX`, white, without one or without a hit).
    pub hit_texture: u32,
}

impl ViewPath {
    /// The path as the see-through pass reads it.
    pub fn to_gpu(&self) -> GpuViewPath {
        let mut lengths = [0.0f32; PATH_CHANNELS];
        let mut channels = 0u32;
        for (k, entry) in self.lengths.iter().enumerate() {
            let (c, l) = entry.unwrap_or((NO_CHANNEL, 0.0));
            lengths[k] = l as f32;
            channels |= c.min(NO_CHANNEL) << (8 * k);
        }
        GpuViewPath {
            exit_dir: self.exit_dir.as_vec3(),
            throughput: self.throughput as f32,
            lengths: Vec3::from(lengths),
            channels,
            exit_point: self.exit_point.as_vec3(),
            events: self.events,
            hit_point: self.hit.map_or(Vec3::ZERO, |h| h.1.as_vec3()),
            hit_surface: self.hit.map_or(NO_SURFACE, |h| h.0),
            hit_normal: self.hit.map_or(Vec3::ZERO, |h| h.2.as_vec3()),
            hit_texture: self.hit_texture,
        }
    }

    /// Adds `length` in `channel`; false when the path already holds [`PATH_CHANNELS`] others.
    fn add(&mut self, channel: u32, length: f64) -> bool {
        for entry in &mut self.lengths {
            match entry {
                Some((c, l)) if *c == channel => {
                    *l += length;
                    return true;
                }
                None => {
                    *entry = Some((channel, length));
                    return true;
                }
                Some(_) => {}
            }
        }
        false
    }
}

/// What a path's trace depends on: a change of any of these needs a new trace.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewPathKey {
    /// The camera (in the object's bake frame: the placement is in it).
    pub clip_from_world: Mat4,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Index of refraction per medium.
    pub ior: Vec<f32>,
    /// Which placement of the opaque surfaces the paths met (`Renderer`'s count of uploads).
    pub opaque_version: u64,
}

impl ViewPathKey {
    /// The key of a frame of `settings` (and its `params`) among the opaque surfaces of
    /// `opaque_version`.
    pub fn of(
        settings: &crate::model::params::RenderSettings,
        params: &crate::model::params::FrameParams,
        opaque_version: u64,
    ) -> Self {
        Self {
            clip_from_world: params.frame.clip_from_world,
            width: settings.width,
            height: settings.height,
            ior: settings.ior.clone(),
            opaque_version,
        }
    }
}

/// Every pixel's [`ViewPath`], row-major, top row first.
#[derive(Clone, Debug)]
pub struct ViewPaths {
    /// What they were traced for.
    pub key: ViewPathKey,
    /// One per pixel.
    pub paths: Vec<ViewPath>,
}

impl ViewPaths {
    /// The paths as the see-through pass's storage buffer holds them.
    pub fn to_gpu(&self) -> Vec<GpuViewPath> {
        self.paths.iter().map(ViewPath::to_gpu).collect()
    }
}

/// The scratch space of one thread's traces.
#[derive(Default)]
pub struct PathScratch {
    crossings: Vec<vnm_bake::Crossing>,
    containment: Vec<vnm_bake::Crossing>,
    /// The triangles of the interface a path stands on, which it must not meet again at 0.
    last: Vec<u32>,
    /// The interface before it.
    previous: Vec<u32>,
}

/// Traces camera paths through one bake's media.
pub struct ViewPathTracer<'a> {
    tracer: &'a vnm_bake::MeshTracer,
    bake: &'a vnm_bake::Bake,
    /// Unit shading normal of each vertex (the bake's, as the camera pass interpolates them).
    normals: Vec<DVec3>,
    /// The opaque surfaces a path that leaves can meet (in the bake's frame): their tracer
    /// ([`opaque_tracer`]) and what it was built from (for their textures).
    opaque: Option<(
        &'a vnm_bake::MeshTracer,
        &'a crate::model::opaque::OpaqueGeometry,
    )>,
}

/// A tracer over the opaque surfaces of `geometry` (placed in the bake's frame), each its own
/// mesh so that a hit names its surface; `None` without any.
pub fn opaque_tracer(
    geometry: &crate::model::opaque::OpaqueGeometry,
) -> Option<vnm_bake::MeshTracer> {
    if geometry.indices.is_empty() {
        return None;
    }
    let positions: Vec<DVec3> = geometry
        .vertices
        .iter()
        .map(|v| Vec3::from(v.position).as_dvec3())
        .collect();
    let normals: Vec<Vec3> = geometry
        .vertices
        .iter()
        .map(|v| Vec3::from(v.normal))
        .collect();
    let mut meshes: Vec<vnm_bake::Mesh> = (0..geometry.materials.len())
        .map(|_| vnm_bake::Mesh {
            positions: positions.clone(),
            normals: normals.clone(),
            triangles: Vec::new(),
        })
        .collect();
    for t in geometry.indices.chunks_exact(3) {
        let surface =
            geometry.vertices[t[0] as usize].medium & !crate::model::gpu_data::OPAQUE_FLAG;
        if let Some(mesh) = meshes.get_mut(surface as usize) {
            mesh.triangles.push([t[0], t[1], t[2]]);
        }
    }
    Some(vnm_bake::MeshTracer::from_surfaces(
        meshes.iter().enumerate(),
    ))
}

impl<'a> ViewPathTracer<'a> {
    /// A path tracer over `bake`'s meshes, through `tracer` (built from the same bake).
    pub fn new(tracer: &'a vnm_bake::MeshTracer, bake: &'a vnm_bake::Bake) -> Result<Self> {
        let normals = bake
            .mesh
            .shading_vertices()
            .map_err(|e| RenderError::InvalidBake(e.to_string()))?
            .iter()
            .map(|v| Vec3::from(v.normal).as_dvec3())
            .collect();
        Ok(Self {
            tracer,
            bake,
            normals,
            opaque: None,
        })
    }

    /// Paths that leave meet the surfaces of `geometry`, traced by `tracer` (its
    /// [`opaque_tracer`]).
    pub fn with_opaque(
        mut self,
        tracer: Option<&'a vnm_bake::MeshTracer>,
        geometry: &'a crate::model::opaque::OpaqueGeometry,
    ) -> Self {
        self.opaque = tracer.map(|t| (t, geometry));
        self
    }

    /// Every pixel's path for `key`'s camera and size, with `key.ior` per medium.
    pub fn trace_image(&self, key: &ViewPathKey) -> ViewPaths {
        let world_from_clip = key.clip_from_world.inverse().as_dmat4();
        let (w, h) = (key.width, key.height);
        let paths = (0..w * h)
            .into_par_iter()
            .map_init(PathScratch::default, |scratch, i| {
                let (x, y) = (i % w, i / w);
                let ndc_x = (x as f64 + 0.5) / w as f64 * 2.0 - 1.0;
                let ndc_y = 1.0 - (y as f64 + 0.5) / h as f64 * 2.0;
                let near = world_from_clip.project_point3(DVec3::new(ndc_x, ndc_y, 0.0));
                let far = world_from_clip.project_point3(DVec3::new(ndc_x, ndc_y, 1.0));
                let dir = (far - near).normalize_or(DVec3::NEG_Z);
                self.trace(near, dir, &key.ior, scratch)
            })
            .collect();
        ViewPaths {
            key: key.clone(),
            paths,
        }
    }

    /// The path of the ray `origin + t dir` (`origin` outside every medium), with `ior` per
    /// medium.
    pub fn trace(
        &self,
        origin: DVec3,
        dir: DVec3,
        ior: &[f32],
        scratch: &mut PathScratch,
    ) -> ViewPath {
        let PathScratch {
            crossings,
            containment,
            last,
            previous,
        } = scratch;
        last.clear();
        let voxel = self.bake.grid.voxel_size;
        let (join, probe) = (JOIN_VOXELS * voxel, PROBE_VOXELS * voxel);
        let ior_of = |m: Option<usize>| m.map_or(1.0, |m| ior.get(m).map_or(1.0, |i| *i as f64));
        let mut path = ViewPath {
            exit_dir: dir,
            exit_point: origin,
            throughput: 1.0,
            lengths: [None; PATH_CHANNELS],
            events: 0,
            end: PathEnd::Missed,
            hit: None,
            hit_texture: u32::MAX,
        };
        let (mut p, mut d) = (origin, dir);
        let mut medium: Option<usize> = None;
        for _ in 0..MAX_PATH_STEPS {
            crossings.clear();
            // Past the interface it stands on (by far less than any modelled feature).
            let t_min = if last.is_empty() { 0.0 } else { 1e-9 * voxel };
            self.tracer.crossings(p, d, t_min, f64::INFINITY, crossings);
            let Some(t_hit) = crossings
                .iter()
                .filter(|c| !last.contains(&c.triangle))
                .map(|c| c.t)
                .min_by(f64::total_cmp)
            else {
                path.exit_dir = d;
                path.exit_point = p;
                if path.events > 0 || path.lengths[0].is_some() {
                    path.end = PathEnd::Left;
                }
                if let Some((tracer, geometry)) = self.opaque {
                    if let Some(h) = tracer.first_hit(p + d * (1e-3 * voxel), d) {
                        path.hit = Some((h.medium, h.point, h.normal));
                        path.hit_texture = srgb8_code(geometry.texture_at(&h));
                    }
                }
                return path;
            };
            // The interface: every crossing within `join` of the nearest.
            let (mut t_far, mut first) = (t_hit, None);
            std::mem::swap(last, previous);
            last.clear();
            for c in crossings.iter() {
                if previous.contains(&c.triangle) || c.t > t_hit + join {
                    continue;
                }
                t_far = t_far.max(c.t);
                if c.t == t_hit {
                    first.get_or_insert(c.triangle);
                }
                last.push(c.triangle);
            }
            let first = first.expect("the nearest crossing is in the interface");
            // The segment up to the interface lies in `medium`.
            if let Some(c) = medium.and_then(|m| self.bake.media[m].channel) {
                if !path.add(c, t_hit) {
                    return dropped(path, PathEnd::TooManyChannels);
                }
            }
            let q = p + d * t_hit;
            let beyond = self.medium_at(p + d * (t_far + probe), containment);
            p = q;
            if beyond == medium {
                continue;
            }
            path.events += 1;
            if path.events > MAX_PATH_EVENTS {
                return dropped(path, PathEnd::TooManyEvents);
            }
            let (geometric, shading) = self.normals_at(first, q);
            // Both facing the ray's side.
            let geometric = if geometric.dot(d) > 0.0 {
                -geometric
            } else {
                geometric
            };
            let shading = if shading.dot(geometric) < 0.0 {
                -shading
            } else {
                shading
            };
            let eta = ior_of(beyond) / ior_of(medium);
            match refracted(d, shading, eta).filter(|t| t.dot(geometric) < 0.0) {
                Some(t) => {
                    let cos_i = -shading.dot(d);
                    path.throughput *= fresnel_transmittance(eta as f32, cos_i as f32) as f64;
                    d = t;
                    medium = beyond;
                    if let Some(c) = beyond.and_then(|m| self.bake.media[m].channel) {
                        if !path.add(c, 0.0) {
                            return dropped(path, PathEnd::TooManyChannels);
                        }
                    }
                }
                None => {
                    // Total internal reflection (or a shading normal that would turn the ray
                    // back through the face): mirrored about the face, staying in `medium`.
                    let n = if refracted(d, geometric, eta).is_none() {
                        shading
                    } else {
                        geometric
                    };
                    let r = d - 2.0 * d.dot(n) * n;
                    d = if r.dot(geometric) > 0.0 {
                        r.normalize()
                    } else {
                        (d - 2.0 * d.dot(geometric) * geometric).normalize()
                    };
                }
            }
        }
        dropped(path, PathEnd::TooManyEvents)
    }

    /// The medium that owns `p` (the last in painter's order containing it), or `None` outside.
    fn medium_at(&self, p: DVec3, scratch: &mut Vec<vnm_bake::Crossing>) -> Option<usize> {
        self.tracer
            .containing_media(p, scratch)
            .iter()
            .rposition(|inside| *inside)
    }

    /// The unit face normal of triangle `id` and its shading normal at `q` (the vertex normals
    /// interpolated by `q`'s barycentric coordinates).
    fn normals_at(&self, id: u32, q: DVec3) -> (DVec3, DVec3) {
        let ([a, b, c], _) = self.tracer.triangle(id);
        let face = (b - a).cross(c - a);
        let area2 = face.length_squared();
        let geometric = face.normalize_or(DVec3::Y);
        if area2.is_nan() || area2 <= 0.0 {
            return (geometric, geometric);
        }
        let wa = (b - q).cross(c - q).dot(face) / area2;
        let wb = (c - q).cross(a - q).dot(face) / area2;
        let wc = 1.0 - wa - wb;
        let vertices = self.bake.mesh.triangles[id as usize];
        let n = |k: usize| self.normals[vertices[k] as usize];
        let shading = (n(0) * wa + n(1) * wb + n(2) * wc).normalize_or(geometric);
        (geometric, shading)
    }
}

/// `path` dropped for `end`: it carries no light.
fn dropped(mut path: ViewPath, end: PathEnd) -> ViewPath {
    path.throughput = 0.0;
    path.end = end;
    path
}

/// The direction refracted from unit `d` through a face of unit normal `n` (facing `d`'s side,
/// `n . d <= 0`) into a medium of relative index `eta` (beyond over before); `None` under total
/// internal reflection.
pub fn refracted(d: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    let cos_i = (-n.dot(d)).clamp(0.0, 1.0);
    let ratio = 1.0 / eta;
    let sin2_t = ratio * ratio * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((d * ratio + n * (ratio * cos_i - cos_t)).normalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refraction_follows_snell() {
        let n = DVec3::Y;
        for deg in [0.0f64, 20.0, 45.0, 80.0, 89.9] {
            let (s, c) = deg.to_radians().sin_cos();
            let d = DVec3::new(s, -c, 0.0);
            let t = refracted(d, n, 1.5).expect("air into glass never reflects totally");
            assert!((t.length() - 1.0).abs() < 1e-12);
            let sin_t = t.x;
            assert!(
                (s - 1.5 * sin_t).abs() < 1e-12,
                "{deg}°: sin {s} vs 1.5 * {sin_t}"
            );
            assert!(t.y < 0.0);
        }
        // Glass into air past the critical angle (41.8°) reflects totally.
        let (s, c) = 45f64.to_radians().sin_cos();
        assert!(refracted(DVec3::new(s, -c, 0.0), n, 1.0 / 1.5).is_none());
        let (s, c) = 40f64.to_radians().sin_cos();
        assert!(refracted(DVec3::new(s, -c, 0.0), n, 1.0 / 1.5).is_some());
        // Index matched: straight on.
        let d = DVec3::new(0.6, -0.8, 0.0);
        assert!(refracted(d, n, 1.0).unwrap().distance(d) < 1e-12);
    }

    #[test]
    fn a_path_packs_its_channels() {
        let mut path = ViewPath {
            exit_dir: DVec3::X,
            exit_point: DVec3::ZERO,
            throughput: 0.5,
            lengths: [None; PATH_CHANNELS],
            events: 2,
            end: PathEnd::Left,
            hit: None,
            hit_texture: u32::MAX,
        };
        assert!(path.add(4, 1.0) && path.add(2, 0.5) && path.add(4, 0.25));
        let gpu = path.to_gpu();
        assert_eq!(gpu.channels, 4 | (2 << 8) | (NO_CHANNEL << 16));
        assert_eq!(gpu.lengths.to_array(), [1.25, 0.5, 0.0]);
        assert!(path.add(7, 1.0));
        assert!(!path.add(9, 1.0), "a fourth channel does not fit");
    }
}
