//! Where `vnm`'s error against the CPU reference comes from (issue 12, the bottle):
//! `cargo run -p vnm-render --example lookup_error -- SCENE [RES] [SIZE] [OUT_DIR]`.
//!
//! One bake (full LUT, `exact`), one GPU frame with the default settings at SIZE² (transmission
//! term, `RenderSettings::new`: 21 taps, radius one voxel, 1024² light map) and the CPU
//! reference (1024 taps). Then, on the CPU over the GPU's own light and camera maps (the same
//! x_in, x_out, Ft and irradiance per tap), the gather with one ingredient changed at a time:
//!
//! - `lut smooth` / `lut nearest`: the CPU twin (tau from the LUT), as the GPU renders;
//! - `exact tau`: the same taps, tau from the meshes along the tap's own x_in -> x_out
//!   (`vnm_bake::ExactTracer`, ends moved just inside as the reference does): what is left is
//!   the kernel's quadrature and the light map, not the LUT;
//! - the paper's Vogel spiral (radius `sqrt(i / K)`, Gaussian weights, the centre at half
//!   weight: the pattern before the rings of `taps::tap_pattern`), and Vogel radii
//!   `sqrt((i + 1/2) / K)`, both with exact tau, the spiral with the smooth LUT too;
//! - `exact from p_in`: exact shares of the media along s_in's stored endpoint -> x_out, scaled
//!   to |x_out - x_in| (the LUT's error at the in-end alone); `exact to stencil`: exact shares
//!   along x_in -> each stencil endpoint, blended with the stencil's weights (the out-end's);
//! - 41 and 64 taps of the same pattern, exact tau and the smooth LUT;
//! - `exact tau, dense kernel`: the reference's own 1024-tap rule over the light map;
//! - `near out` / `near both`: the smooth LUT with the last (and first) 1-2 voxels of the path
//!   traced exactly along the light and the same stretches taken off the stored chords;
//!   `centre delta` / `centre ratio`: the smooth LUT shifted (scaled) per pixel by the centre
//!   light ray's exact tau; `parallel ray at the midpoint`: exact shares along the light ray
//!   through the light-space midpoint of x_in and x_out; `smooth at both ends`: the smooth
//!   stencil around x_in too; `tangent taylor`: each chord's exact lengths expanded to first
//!   order in both endpoints' tangent planes (what per-pair gradients could give);
//! - `light cells` / `light cells at exits`: the potential of a light-space cell table (what
//!   `--lookup cells` built): exact shares from the tap's in-cell x_in to the exits of the four
//!   cells around x_out, blended bilinearly (exits on x_out's tangent plane, or traced); the
//!   table's size for this light is printed first;
//! - `additive ends`: the LUT's chord tau as stored plus the surface medium's sigma_t times the
//!   difference in length at each end (instead of scaling the chord to the path);
//! - `exact from cell centre`: exact shares from the x_in at the centre of the tap's cell of a
//!   light-space grid (1, 1/2, 1/4 voxel) to x_out: the in-end's error if a table had one
//!   column per light-space cell instead of one per s_in; `cell to stencil`: the same with
//!   today's out-end (exact shares from the cell's x_in to the stencil's endpoints, blended);
//!
//! The taps of the 21-tap variants are weighted by the GPU frame's coverage map, as the renderer
//! does (`vnm_render::tap_coverage`); `LOOKUP_ERROR_POINT_TAPS=1` gives point taps instead
//! (the renderer's `--point-taps`). Kernels of other sizes take point taps (the map's blocks are
//! sized for the frame's 21).
//!
//! (`LOOKUP_ERROR_RADIUS=k` sets a radius of k voxels; `LOOKUP_ERROR_ROWS=1` adds each band of a
//! 16th of the rows' share; `LOOKUP_ERROR_ONLY=a,b` runs only the variants whose names contain
//! one of the comma-separated parts; `LOOKUP_ERROR_ADAPTIVE=1` adds 41 taps where any of the 21
//! missed the object, 21 elsewhere, with exact tau and the smooth LUT.)
//!
//! It reports each one's rel RMSE against the reference, split by region: pixels none of
//! whose taps (exact paths) cross a medium other than x_out's (`outer only`), all of whose do
//! (`inner`), and the rest (`mixed`: the inner medium's edge inside the kernel). A region's
//! share is `sqrt(sum_region |L - R|^2 / sum_all |R|^2)` (shares add in quadrature). Error maps
//! (0 to 10 % of the reference's RMS, as in docs/PERFORMANCE.md) go to OUT_DIR.

use std::path::PathBuf;

use glam::{DVec3, Vec2, Vec3, Vec4Swizzles};
use rayon::prelude::*;
use vnm_render::cpu::{self, LutLookup};
use vnm_render::tap_coverage as coverage;
use vnm_render::{FrameData, Lookup, RenderSettings, Renderer};

/// Taps as `[x, y, weight]` in units of the radius.
type Kernel = Vec<[f32; 3]>;

/// How one variant gets tau.
#[derive(Clone, Copy)]
enum Tau {
    Lut(Lookup),
    /// Exact shares along the chord from s_in's stored endpoint to x_out (the in-end's error).
    ExactFromEndpoint,
    /// Exact shares along the chords from x_in to the smooth stencil's endpoints, blended
    /// (the out-end's error).
    ExactToStencil,
    Exact,
    /// The LUT's chord tau as stored, plus the surface medium's sigma_t times the difference in
    /// length at each end along the path (instead of scaling the whole chord).
    Additive(Lookup),
    /// Exact shares from the x_in at the centre of the tap's light-space cell (cells of the given
    /// side in voxels) to x_out: the in-end's error if a table had one column per light-space
    /// cell instead of one per surface voxel s_in.
    CellExact(f32),
    /// Exact shares from the cell centre's x_in to each smooth stencil endpoint, blended: what
    /// such a table would give with today's out-end.
    CellToStencil(f32),
    /// The smooth LUT with exact near ends: the last `len` voxels before x_out (and with
    /// `both`, the first after x_in), traced along the light direction, replace the same
    /// stretches at the stored chords' ends; the LUT gives only the middle. (The full LUT is
    /// exact between the stored endpoints, so an exact middle would change nothing.)
    /// The smooth LUT, corrected per pixel by the centre light ray's exact tau: every tap takes
    /// `lut_k + (exact_0 - lut_0)` (`scaled`: `lut_k * exact_0 / lut_0` per channel).
    CentreDelta {
        scaled: bool,
    },
    /// Exact shares along the light ray through the light-space midpoint of x_in and x_out
    /// (from its entry, over the path's extent along the light), scaled to the path.
    ParallelMid,
    /// A light-space table's potential: exact shares from the x_in at the centre of the tap's
    /// light-space cell (side `cell` voxels) to the exit points of the four cells around x_out's
    /// light-space position (on x_out's tangent plane), blended bilinearly; today's smooth LUT
    /// where x_out does not face away from the light.
    LightCells(f32),
    /// As `LightCells`, with the out-cells' exit points where the light ray through each cell's
    /// centre last leaves the object (traced from beyond it towards the light), as a table
    /// built from the light's exit map would have them; today's smooth LUT where one is more than
    /// `1` voxel from x_out or x_out faces the light.
    LightCellsExit(f32),
    /// The smooth stencil at both ends: the in-end's around x_in (s_in's stored normal), each of
    /// its rows blended over the out-end's stencil.
    SmoothBoth,
    /// First-order Taylor expansion of the exact per-channel lengths of each row's chord
    /// (p_in -> p_j) in both endpoints' tangent planes, the chord between the moved endpoints
    /// scaled to the path: what storing per-pair gradients (two per end and channel) could give.
    /// Gradients by central differences of step `h` voxels; `smooth`: over the smooth stencil,
    /// else from s_out's row alone.
    TaylorTangent {
        h: f32,
        smooth: bool,
    },
    NearEnds {
        len: f32,
        both: bool,
    },
}

/// One variant's image.
struct Image {
    radiance: Vec<[f32; 3]>,
}

fn light_texel(q: Vec2, size: u32) -> Option<usize> {
    vnm_render::view::light_map_texel(q, size).map(|(x, y)| y * size as usize + x)
}

/// Per pixel: (taps that hit, taps whose exact path crosses a channel other than x_out's).
type Crossings = Vec<(u32, u32)>;

struct Gatherer<'a> {
    bake: &'a vnm_bake::Bake,
    data: &'a FrameData,
    lookup: LutLookup<'a>,
    exact: vnm_bake::ExactTracer<'a>,
    /// The meshes, for the exit points of `Tau::LightCellsExit`.
    meshes: &'a vnm_bake::MeshTracer,
    /// The frame's coverage map, to weigh the taps as the renderer does by default
    /// (`RenderSettings::tap_coverage`); `None` (point taps) with `LOOKUP_ERROR_POINT_TAPS=1`.
    coverage: Option<Vec<glam::Vec4>>,
}

impl Gatherer<'_> {
    /// The x_in (moved just inside) at the centre of the light-space cell (side `cell` voxels)
    /// holding tap position `q`, or the tap's own `x_in` where the centre's texel sees no surface
    /// or a surface more than a voxel from `x_in` (another sheet).
    fn cell_x_in(&self, q: Vec2, cell: f32, x_in: Vec3) -> Vec3 {
        let vs = self.bake.grid.voxel_size as f32;
        let side = cell * vs / self.data.params.light.half_extent;
        let centre = ((q / side).floor() + Vec2::splat(0.5)) * side;
        let inside = self.data.params.light.dir * (vs * cpu::PATH_END_INSET_VOXELS as f32);
        let Some(t) = light_texel(centre, self.data.light_map) else {
            return x_in - inside;
        };
        let x = Vec3::from_slice(&self.data.light_position[t][..3]);
        if self.data.light_vnm[t] == vnm_render::SENTINEL || x.distance(x_in) > vs {
            return x_in - inside;
        }
        x - inside
    }

    /// Per-channel lengths of a -> b from the meshes.
    fn lens(&self, a: Vec3, b: Vec3, scratch: &mut vnm_bake::TraceScratch) -> Vec<f64> {
        let mut l = vec![0.0f64; self.bake.lut.channels];
        self.exact
            .lengths(a.as_dvec3(), b.as_dvec3(), &mut l, scratch);
        l
    }

    /// First-order Taylor estimate (as tau) of x_in -> x_out's per-channel lengths from chord
    /// p_in -> p_j, with central differences of step h in the endpoints' tangent planes (normals
    /// `n_in`, `n_j`), scaled from the moved chord to the path.
    #[allow(clippy::too_many_arguments)]
    fn taylor_tangent_tau(
        &self,
        media: &vnm_render::gpu_data::MediaUniforms,
        (p_in, p_j): (Vec3, Vec3),
        (n_in, n_j): (Vec3, Vec3),
        (x_in, x_out): (Vec3, Vec3),
        h: f32,
        scratch: &mut vnm_bake::TraceScratch,
    ) -> Vec3 {
        let base = self.lens(p_in, p_j, scratch);
        let mut est = base.clone();
        let (ta, tb) = (n_in.any_orthonormal_pair(), n_j.any_orthonormal_pair());
        let (ua, ub) = (x_in - p_in, x_out - p_j);
        let (ua, ub) = (ua - n_in * ua.dot(n_in), ub - n_j * ub.dot(n_j));
        for (ea, eb) in [(ta.0, tb.0), (ta.1, tb.1)] {
            let (da, db) = (ua.dot(ea) / (2.0 * h), ub.dot(eb) / (2.0 * h));
            let ap = self.lens(p_in + ea * h, p_j, scratch);
            let am = self.lens(p_in - ea * h, p_j, scratch);
            let bp = self.lens(p_in, p_j + eb * h, scratch);
            let bm = self.lens(p_in, p_j - eb * h, scratch);
            for c in 0..est.len() {
                est[c] += (ap[c] - am[c]) * da as f64 + (bp[c] - bm[c]) * db as f64;
            }
        }
        let moved = (p_in + ua).distance(p_j + ub);
        let scale = if moved > 0.0 {
            x_in.distance(x_out) / moved
        } else {
            1.0
        };
        let mut t = Vec3::ZERO;
        for (c, l) in est.iter().enumerate() {
            t += media.channel_sigma_t[c].truncate() * l.max(0.0) as f32;
        }
        t * scale
    }

    /// `Tau::NearEnds`: the stretch of `len` voxels before x_out (and with `both` after x_in)
    /// traced exactly along the light, the same stretches taken off each stencil row's stored
    /// chord, the rest of the chords scaled to the rest of the path. `ends`: the path's ends
    /// moved inside (a, b), then x_in and x_out.
    #[allow(clippy::too_many_arguments)]
    fn near_ends_tau(
        &self,
        media: &vnm_render::gpu_data::MediaUniforms,
        st: &cpu::Stencil,
        s_in: u32,
        [a, b, x_in, x_out]: [Vec3; 4],
        (len, both): (f32, bool),
        (sigma, n): (Vec3, Vec3),
        scratch: &mut vnm_bake::TraceScratch,
    ) -> Vec3 {
        let w_l = self.data.params.light.dir;
        let inset = (self.bake.grid.voxel_size * cpu::PATH_END_INSET_VOXELS) as f32;
        let l = len * self.bake.grid.voxel_size as f32;
        let p_in = Vec3::from(self.bake.surface_points[s_in as usize]);
        let d = x_in.distance(x_out);
        let cut = if both { 2.0 * l } else { l };
        let mut stretch =
            |from: Vec3, dir: Vec3| self.shares(media, from, from + dir * l, scratch) * l;
        let m_out = stretch(b, w_l);
        let (m_in, n_in) = if both {
            (stretch(a, -w_l), stretch(p_in - w_l * inset, -w_l))
        } else {
            (Vec3::ZERO, Vec3::ZERO)
        };
        let mut t = Vec3::ZERO;
        for (s_j, p_j, w) in st.entries() {
            let c = p_in.distance(p_j);
            if d <= 1.5 * cut || c <= 1.5 * cut {
                // Too short to cut: the renderer's lookup.
                return self.lookup.tau(media, st, s_in, (x_in, x_out), sigma);
            }
            let chord = if s_j == s_in {
                sigma * c
            } else {
                let one = self.lookup.stencil(Lookup::Nearest, p_j, n, s_j);
                self.lookup.tau(media, &one, s_in, (p_in, p_j), sigma)
            };
            let n_j = stretch(p_j + w_l * inset, w_l);
            t += w * (chord - n_j - n_in) / (c - cut);
        }
        (m_out + m_in + t.max(Vec3::ZERO) * (d - cut)).max(Vec3::ZERO)
    }

    /// The four light-space cells (side `cell` voxels) around light NDC `p`: each one's bilinear
    /// weight and the world offset, across the light, from `p` to its centre.
    fn out_cells(&self, p: Vec2, cell: f32) -> [(f32, Vec3); 4] {
        let vs = self.bake.grid.voxel_size as f32;
        let side = cell * vs / self.data.params.light.half_extent;
        let g = p / side - Vec2::splat(0.5);
        let (base, f) = (g.floor(), g - g.floor());
        let lf = self.data.params.frame.light_from_world;
        let (r0, r1) = (lf.row(0).truncate(), lf.row(1).truncate());
        [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].map(|(dx, dy)| {
            let wx = if dx > 0.0 { f.x } else { 1.0 - f.x };
            let wy = if dy > 0.0 { f.y } else { 1.0 - f.y };
            let d = (base + Vec2::new(dx, dy) + Vec2::splat(0.5)) * side - p;
            let lateral = r0 * (d.x / r0.length_squared()) + r1 * (d.y / r1.length_squared());
            (wx * wy, lateral)
        })
    }

    /// Mean extinction along a -> b from the meshes.
    fn shares(
        &self,
        media: &vnm_render::gpu_data::MediaUniforms,
        a: Vec3,
        b: Vec3,
        scratch: &mut vnm_bake::TraceScratch,
    ) -> Vec3 {
        let len = a.distance(b);
        if len.is_nan() || len <= 0.0 {
            return Vec3::ZERO;
        }
        let mut lengths = vec![0.0f64; self.bake.lut.channels];
        self.exact
            .lengths(a.as_dvec3(), b.as_dvec3(), &mut lengths, scratch);
        let mut t = DVec3::ZERO;
        for (c, l) in lengths.iter().enumerate() {
            t += media.channel_sigma_t[c].truncate().as_dvec3() * *l;
        }
        t.as_vec3() / len
    }

    fn gather(&self, kernel: &Kernel, tau_of: Tau) -> (Image, Crossings) {
        let data = self.data;
        let frame = &data.params.frame;
        let media = &data.params.media;
        let size = data.light_map;
        let channels = self.bake.lut.channels;
        let inset = (self.bake.grid.voxel_size * cpu::PATH_END_INSET_VOXELS) as f32;
        let w_l = data.params.light.dir;
        // The coverage map is sized for the frame's taps: other kernels take point taps.
        let coverage_map = self
            .coverage
            .as_ref()
            .filter(|_| kernel.len() == frame.tap_count as usize);
        let out: Vec<([f32; 3], (u32, u32))> = (0..data.camera_position.len())
            .into_par_iter()
            .map_init(
                || (vec![0.0f64; channels], vnm_bake::TraceScratch::default()),
                |(lengths, scratch), i| {
                    let pos = data.camera_position[i];
                    if pos[3] <= 0.5 {
                        return ([0.0; 3], (0, 0));
                    }
                    let x_out = Vec3::from_slice(&pos[..3]);
                    let medium = (pos[3] + 0.5) as usize - 1;
                    let own_channel = self.bake.media[medium].channel;
                    let n = Vec3::from_slice(&data.camera_normal[i][..3]).normalize_or(Vec3::Y);
                    let s_out = data.camera_id[i];
                    let view = (x_out - frame.camera_position).normalize_or(Vec3::Y);
                    let w_out = -view;
                    let m = media.medium[medium];
                    let ft_out = vnm_render::optics::fresnel_transmittance(m.ior, n.dot(w_out));
                    let p = (frame.light_from_world * x_out.extend(1.0)).xy();
                    let stencil = match tau_of {
                        Tau::Lut(l) | Tau::Additive(l) if s_out != vnm_render::SENTINEL => {
                            Some(self.lookup.stencil(l, x_out, n, s_out))
                        }
                        Tau::TaylorTangent { smooth: false, .. }
                            if s_out != vnm_render::SENTINEL =>
                        {
                            Some(self.lookup.stencil(Lookup::Nearest, x_out, n, s_out))
                        }
                        Tau::ExactToStencil
                        | Tau::TaylorTangent { .. }
                        | Tau::SmoothBoth
                        | Tau::LightCells(_)
                        | Tau::LightCellsExit(_)
                        | Tau::CellToStencil(_)
                        | Tau::NearEnds { .. }
                        | Tau::CentreDelta { .. }
                            if s_out != vnm_render::SENTINEL =>
                        {
                            Some(self.lookup.stencil(Lookup::Smooth, x_out, n, s_out))
                        }
                        _ => None,
                    };
                    // The centre light ray's exact and LUT tau (CentreDelta).
                    let centre = match (tau_of, &stencil) {
                        (Tau::CentreDelta { .. }, Some(st)) => light_texel(p, size)
                            .filter(|t| data.light_vnm[*t] != vnm_render::SENTINEL)
                            .map(|t| {
                                let x_in = Vec3::from_slice(&data.light_position[t][..3]);
                                let a = (x_in - w_l * inset).as_dvec3();
                                let b = (x_out + view * inset).as_dvec3();
                                lengths.iter_mut().for_each(|l| *l = 0.0);
                                self.exact.lengths(a, b, lengths, scratch);
                                let mut e = DVec3::ZERO;
                                for (c, l) in lengths.iter().enumerate() {
                                    e += media.channel_sigma_t[c].truncate().as_dvec3() * *l;
                                }
                                let lut = self.lookup.tau(
                                    media,
                                    st,
                                    data.light_vnm[t],
                                    (x_in, x_out),
                                    m.sigma_t,
                                );
                                (e.as_vec3(), lut)
                            }),
                        _ => None,
                    };
                    let (mut sum, mut wsum) = (Vec3::ZERO, 0.0f32);
                    let (mut hits, mut inner) = (0u32, 0u32);
                    for tap in kernel {
                        let q = p + frame.tap_radius_ndc * Vec2::new(tap[0], tap[1]);
                        let mut at = light_texel(q, size);
                        let (mut weight, mut ft_mean) = (tap[2], None);
                        if let Some(map) = coverage_map {
                            // The renderer's coverage-weighted tap (vnm_render::tap_coverage).
                            let cover = coverage::sample(map, size, frame.coverage_level, q);
                            if cover.x.is_nan() || cover.x <= coverage::MIN_SHARE {
                                continue;
                            }
                            weight *= cover.x;
                            ft_mean = Some(cover.y / cover.x);
                            if at.is_none_or(|t| data.light_vnm[t] == vnm_render::SENTINEL) {
                                at = light_texel(coverage::centroid(cover, size), size);
                            }
                        }
                        let Some(texel) = at else {
                            continue;
                        };
                        let s_in = data.light_vnm[texel];
                        if s_in == vnm_render::SENTINEL {
                            continue;
                        }
                        let ft_in = ft_mean.unwrap_or(data.light_irradiance[texel][3]);
                        let x_in = Vec3::from_slice(&data.light_position[texel][..3]);
                        // Exact lengths: always (they classify the pixel).
                        lengths.iter_mut().for_each(|l| *l = 0.0);
                        let a = (x_in - w_l * inset).as_dvec3();
                        let b = (x_out + view * inset).as_dvec3();
                        self.exact.lengths(a, b, lengths, scratch);
                        hits += 1;
                        let crosses = lengths.iter().enumerate().any(|(c, l)| {
                            Some(c as u32) != own_channel && *l > 1e-3 * self.bake.grid.voxel_size
                        });
                        inner += crosses as u32;
                        let tau = match (tau_of, &stencil) {
                            (Tau::Lut(_), Some(st)) => {
                                self.lookup.tau(media, st, s_in, (x_in, x_out), m.sigma_t)
                            }
                            (Tau::ExactFromEndpoint, _) => {
                                let p_in = Vec3::from(self.bake.surface_points[s_in as usize]);
                                self.shares(media, p_in, b.as_vec3(), scratch)
                                    * x_in.distance(x_out)
                            }
                            (Tau::ExactToStencil, Some(st)) => {
                                let mut share = Vec3::ZERO;
                                for (_, p_j, w) in st.entries() {
                                    share += w * self.shares(media, a.as_vec3(), p_j, scratch);
                                }
                                share * x_in.distance(x_out)
                            }
                            (Tau::Additive(_), Some(st)) => {
                                let p_in = Vec3::from(self.bake.surface_points[s_in as usize]);
                                let u = (x_out - x_in).normalize_or_zero();
                                let mut t = Vec3::ZERO;
                                for (s_j, p_j, w) in st.entries() {
                                    // s_j's row alone (the nearest lookup's stencil of s_j)
                                    // over its own chord: the LUT's tau as stored.
                                    let one = self.lookup.stencil(Lookup::Nearest, p_j, n, s_j);
                                    let chord =
                                        self.lookup.tau(media, &one, s_in, (p_in, p_j), m.sigma_t);
                                    let extra = (p_in - x_in).dot(u) + (x_out - p_j).dot(u);
                                    t += w * (chord + m.sigma_t * extra);
                                }
                                t.max(Vec3::ZERO)
                            }
                            (Tau::CellExact(c), _) => {
                                let x_cell = self.cell_x_in(q, c, x_in);
                                self.shares(media, x_cell, b.as_vec3(), scratch)
                                    * x_in.distance(x_out)
                            }
                            (Tau::CellToStencil(c), Some(st)) => {
                                let x_cell = self.cell_x_in(q, c, x_in);
                                let mut share = Vec3::ZERO;
                                for (_, p_j, w) in st.entries() {
                                    share += w * self.shares(media, x_cell, p_j, scratch);
                                }
                                share * x_in.distance(x_out)
                            }
                            (Tau::NearEnds { len, both }, Some(st)) => self.near_ends_tau(
                                media,
                                st,
                                s_in,
                                [a.as_vec3(), b.as_vec3(), x_in, x_out],
                                (len, both),
                                (m.sigma_t, n),
                                scratch,
                            ),
                            (Tau::TaylorTangent { h, .. }, Some(st)) => {
                                let vs = self.bake.grid.voxel_size as f32;
                                let p_in = Vec3::from(self.bake.surface_points[s_in as usize]);
                                let n_in = Vec3::from(self.bake.surface_normals[s_in as usize]);
                                let mut t = Vec3::ZERO;
                                for (s_j, p_j, w) in st.entries() {
                                    let n_j = Vec3::from(self.bake.surface_normals[s_j as usize]);
                                    t += w * self.taylor_tangent_tau(
                                        media,
                                        (p_in, p_j),
                                        (n_in, n_j),
                                        (x_in, x_out),
                                        h * vs,
                                        scratch,
                                    );
                                }
                                t.max(Vec3::ZERO)
                            }
                            (Tau::LightCells(cell), Some(st)) => {
                                let x_cell = self.cell_x_in(q, cell, x_in);
                                let facing = n.dot(w_l);
                                if facing > -0.1 {
                                    self.lookup.tau(media, st, s_in, (x_in, x_out), m.sigma_t)
                                } else {
                                    let mut t = Vec3::ZERO;
                                    for (w, lateral) in self.out_cells(p, cell) {
                                        // The exit on x_out's tangent plane.
                                        let along = -n.dot(lateral) / facing;
                                        let x_c = b.as_vec3() + lateral + w_l * along;
                                        t += w * self.shares(media, x_cell, x_c, scratch);
                                    }
                                    t * x_in.distance(x_out)
                                }
                            }
                            (Tau::LightCellsExit(cell), Some(st)) => {
                                let x_cell = self.cell_x_in(q, cell, x_in);
                                let vs = self.bake.grid.voxel_size as f32;
                                let far = 4.0 * self.data.params.light.half_extent;
                                let mut t = Some(Vec3::ZERO).filter(|_| n.dot(w_l) < 0.0);
                                for (w, lateral) in self.out_cells(p, cell) {
                                    let origin = x_out + lateral - w_l * far;
                                    let hit = self
                                        .meshes
                                        .first_hit(origin.as_dvec3(), w_l.as_dvec3())
                                        .map(|h| h.point.as_vec3())
                                        .filter(|x| x.distance(x_out) < vs);
                                    t = t.zip(hit).map(|(t, x)| {
                                        t + w * self.shares(media, x_cell, x + w_l * inset, scratch)
                                    });
                                }
                                match t {
                                    Some(t) => t * x_in.distance(x_out),
                                    None => {
                                        self.lookup.tau(media, st, s_in, (x_in, x_out), m.sigma_t)
                                    }
                                }
                            }
                            (Tau::SmoothBoth, Some(st)) => {
                                let n_in = Vec3::from(self.bake.surface_normals[s_in as usize]);
                                let ins = self.lookup.stencil(Lookup::Smooth, x_in, n_in, s_in);
                                let mut t = Vec3::ZERO;
                                for (s_i, _, u) in ins.entries() {
                                    t += u * self.lookup.tau(
                                        media,
                                        st,
                                        s_i,
                                        (x_in, x_out),
                                        m.sigma_t,
                                    );
                                }
                                t.max(Vec3::ZERO)
                            }
                            (Tau::ParallelMid, _) => {
                                let mid = (x_in + x_out) * 0.5;
                                let qm = (frame.light_from_world * mid.extend(1.0)).xy();
                                let depth = (x_in - x_out).dot(w_l);
                                match light_texel(qm, size)
                                    .filter(|t| data.light_vnm[*t] != vnm_render::SENTINEL)
                                {
                                    Some(t) if depth > 0.0 => {
                                        let e = Vec3::from_slice(&data.light_position[t][..3])
                                            - w_l * inset;
                                        self.shares(media, e, e - w_l * depth, scratch)
                                            * x_in.distance(x_out)
                                    }
                                    _ => {
                                        self.shares(media, a.as_vec3(), b.as_vec3(), scratch)
                                            * x_in.distance(x_out)
                                    }
                                }
                            }
                            (Tau::CentreDelta { scaled }, Some(st)) => {
                                let lut =
                                    self.lookup.tau(media, st, s_in, (x_in, x_out), m.sigma_t);
                                match centre {
                                    Some((e, l0)) if scaled => Vec3::select(
                                        l0.cmpgt(Vec3::splat(1e-4)),
                                        lut * e / l0,
                                        lut + e - l0,
                                    ),
                                    Some((e, l0)) => (lut + e - l0).max(Vec3::ZERO),
                                    None => lut,
                                }
                            }
                            (
                                Tau::Lut(_)
                                | Tau::TaylorTangent { .. }
                                | Tau::SmoothBoth
                                | Tau::LightCells(_)
                                | Tau::LightCellsExit(_)
                                | Tau::CentreDelta { .. }
                                | Tau::NearEnds { .. }
                                | Tau::ExactToStencil
                                | Tau::Additive(_)
                                | Tau::CellToStencil(_),
                                None,
                            ) => m.sigma_t * x_in.distance(x_out),
                            (Tau::Exact, _) => {
                                let mut t = DVec3::ZERO;
                                for (c, l) in lengths.iter().enumerate() {
                                    t += media.channel_sigma_t[c].truncate().as_dvec3() * *l;
                                }
                                t.as_vec3()
                            }
                        };
                        sum += weight * ft_in * (-tau).exp();
                        wsum += weight;
                    }
                    if wsum.is_nan() || wsum <= 0.0 {
                        return ([0.0; 3], (hits, inner));
                    }
                    let l = frame.irradiance * (ft_out / std::f32::consts::PI) * sum / wsum;
                    (l.to_array(), (hits, inner))
                },
            )
            .collect();
        let (radiance, crossings) = out.into_iter().unzip();
        (Image { radiance }, crossings)
    }
}

/// How many rows the smooth stencil reads per tap over the GPU frame's covered pixels: the mean,
/// and the mean over runs of eight pixels along a row of their largest (a SIMD group of eight
/// lanes runs the stencil loop as often as its longest stencil).
fn print_stencil_sizes(g: &Gatherer, size: u32) {
    let data = g.data;
    let count = |i: usize| -> Option<usize> {
        let pos = data.camera_position[i];
        let s_out = data.camera_id[i];
        if pos[3] <= 0.5 || s_out == vnm_render::SENTINEL {
            return None;
        }
        let n = Vec3::from_slice(&data.camera_normal[i][..3]).normalize_or(Vec3::Y);
        let x_out = Vec3::from_slice(&pos[..3]);
        Some(g.lookup.stencil(Lookup::Smooth, x_out, n, s_out).count)
    };
    let counts: Vec<Option<usize>> = (0..data.camera_position.len()).map(count).collect();
    let rows: Vec<usize> = counts.iter().flatten().copied().collect();
    let groups: Vec<usize> = counts
        .chunks(8)
        .take((size as usize * size as usize) / 8)
        .filter_map(|c| c.iter().flatten().max().copied())
        .collect();
    let mean = |v: &[usize]| v.iter().sum::<usize>() as f64 / v.len().max(1) as f64;
    println!(
        "smooth stencil: {:.2} rows per tap on average over {} pixels, {:.2} as the largest of \
         eight pixels along a row",
        mean(&rows),
        rows.len(),
        mean(&groups)
    );
}

/// What a light-space cell table (`Tau::LightCellsExit`) would hold for this light: rows (the
/// cells of side 1/4, 1/3, 1/2 voxel over the light map's covered texels) and pairs (each row's
/// in-cells within the kernel radius plus one and a half cells, a square of offsets).
fn print_cell_table_sizes(g: &Gatherer) {
    let data = g.data;
    let covered = data
        .light_vnm
        .iter()
        .filter(|id| **id != vnm_render::SENTINEL)
        .count() as f64;
    let texel = 2.0 / data.light_map as f64;
    let vs = g.bake.grid.voxel_size;
    let half = data.params.light.half_extent as f64;
    let radius = data.params.frame.tap_radius_ndc as f64;
    for cell in [0.25, 1.0 / 3.0, 0.5] {
        let side = cell * vs / half;
        let rows = covered * (texel / side).powi(2);
        let reach = (radius / side + 1.5).ceil();
        let pairs = rows * (2.0 * reach + 1.0).powi(2);
        println!(
            "light cells of {cell:.3} voxel: about {rows:.0} rows, offsets within {reach} cells, \
             {:.2} M pairs, {:.1} MiB at {} u16 channels",
            pairs / 1e6,
            pairs * 2.0 * g.bake.lut.channels as f64 / (1 << 20) as f64,
            g.bake.lut.channels
        );
    }
}

/// Pixel classes by the exact paths of the 21-tap kernel.
#[derive(Clone, Copy, PartialEq)]
enum Region {
    Outer,
    Mixed,
    Inner,
}

const REGIONS: [(Region, &str); 3] = [
    (Region::Outer, "outer only"),
    (Region::Mixed, "mixed"),
    (Region::Inner, "inner"),
];

fn region((hits, inner): (u32, u32)) -> Region {
    if inner == 0 {
        Region::Outer
    } else if inner == hits {
        Region::Inner
    } else {
        Region::Mixed
    }
}

fn sq(a: [f32; 3], b: [f32; 3]) -> f64 {
    a.iter()
        .zip(&b)
        .map(|(x, y)| (*x as f64 - *y as f64).powi(2))
        .sum()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: lookup_error SCENE [RES] [SIZE] [OUT_DIR]";
    let path = PathBuf::from(args.first().ok_or(usage)?);
    let res: u32 = args.get(1).map_or(Ok(60), |s| s.parse())?;
    let size: u32 = args.get(2).map_or(Ok(128), |s| s.parse())?;
    let out_dir = args.get(3).map(PathBuf::from);
    let clock = std::time::Instant::now();
    let scene = vnm_bake::load_scene(&path)?;
    let bake = std::sync::Arc::new(vnm_bake::bake(
        &scene,
        &vnm_bake::BakeOptions {
            res,
            max_lut_bytes: 1 << 30,
            ..Default::default()
        },
    )?);
    println!(
        "{}: res {res}, S {}, {size}² px; bake {:.1} s",
        path.display(),
        bake.surface_voxels.len(),
        clock.elapsed().as_secs_f64()
    );
    let mut settings = RenderSettings::new(&bake);
    settings.width = size;
    settings.height = size;
    settings.reflect = false;
    settings.timed = false;
    // LOOKUP_ERROR_RADIUS=k: a kernel radius of k voxels (default 1, `RenderSettings::new`).
    if let Some(k) = std::env::var("LOOKUP_ERROR_RADIUS")
        .ok()
        .and_then(|s| s.parse::<f32>().ok())
    {
        settings.radius *= k;
        println!("kernel radius {k} voxels");
    }

    let clock = std::time::Instant::now();
    let (aovs, convergence) = cpu::reference_with_convergence(&bake, &settings, 1024)?;
    let reference: Vec<[f32; 3]> = aovs.pixels.iter().map(|p| p.radiance).collect();
    let ref_mask: Vec<bool> = aovs.pixels.iter().map(|p| p.mask > 0.5).collect();
    println!(
        "reference: {:.1} s, 1024 taps against 256: {:.2e} rel RMS",
        clock.elapsed().as_secs_f64(),
        convergence.map_or(0.0, |c| c.rel_rms_difference)
    );

    let gpu = vnm_render::headless_device()?;
    let mut renderer = Renderer::new(gpu.device.clone(), gpu.queue.clone(), bake.clone())?;
    renderer.render(&settings)?;
    let data = renderer.read_frame()?;
    let gpu_image: Vec<[f32; 3]> = data.radiance.iter().map(|p| [p[0], p[1], p[2]]).collect();
    let mask: Vec<bool> = ref_mask
        .iter()
        .zip(&data.radiance)
        .map(|(r, g)| *r && g[3] > 0.5)
        .collect();

    let meshes = vnm_bake::MeshTracer::from_bake(&bake)?;
    let channel_of_medium = bake.channel_of_medium();
    let exact = vnm_bake::ExactTracer::bake_rule(&meshes, &channel_of_medium, &bake.grid);
    let g = Gatherer {
        meshes: &meshes,
        bake: &bake,
        data: &data,
        lookup: LutLookup::new(&bake),
        exact,
        coverage: std::env::var_os("LOOKUP_ERROR_POINT_TAPS")
            .is_none()
            .then(|| {
                data.light_coverage
                    .iter()
                    .copied()
                    .map(glam::Vec4::from)
                    .collect()
            }),
    };
    print_stencil_sizes(&g, size);
    print_cell_table_sizes(&g);
    let taps = data.params.frame.tap_count as usize;
    let gather_taps: Kernel = data.params.frame.taps[..taps]
        .iter()
        .map(|t| [t.x, t.y, t.z])
        .collect();
    let spiral = |offset: f32, centre_weight: f32| -> Kernel {
        (0..taps)
            .map(|i| {
                let r = ((i as f32 + offset) / taps as f32).sqrt();
                let a = i as f32 * 2.399_963_2;
                let w = if i == 0 { centre_weight } else { 1.0 };
                [r * a.cos(), r * a.sin(), w * (-2.0 * r * r).exp()]
            })
            .collect()
    };
    let (vogel, half) = (spiral(0.0, 0.5), spiral(0.5, 1.0));
    let pattern = |k: u32| -> Kernel { vnm_render::taps::tap_pattern(k) };
    let (taps41, taps64) = (pattern(41), pattern(64));
    let dense: Kernel = cpu::reference_kernel(1024)
        .iter()
        .map(|t| [t[0] as f32, t[1] as f32, t[2] as f32])
        .collect();

    let (_, classes) = g.gather(&gather_taps, Tau::Exact);
    let classes: Vec<Region> = classes.into_iter().map(region).collect();
    let norm: f64 = (0..mask.len())
        .filter(|i| mask[*i])
        .map(|i| sq(reference[i], [0.0; 3]))
        .sum();
    let counts: Vec<usize> = REGIONS
        .iter()
        .map(|(r, _)| {
            (0..mask.len())
                .filter(|i| mask[*i] && classes[*i] == *r)
                .count()
        })
        .collect();
    println!(
        "object pixels {} ({}); rel RMSE against the reference, and each region's share:",
        mask.iter().filter(|m| **m).count(),
        REGIONS
            .iter()
            .zip(&counts)
            .map(|((_, n), c)| format!("{n} {c}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!("| variant | rel RMSE | outer only | mixed | inner |\n|---|---|---|---|---|");
    let mut variants: Vec<(String, Vec<[f32; 3]>)> = vec![("GPU (smooth LUT)".into(), gpu_image)];
    for (name, kernel, tau) in [
        (
            "lut smooth (CPU twin)",
            &gather_taps,
            Tau::Lut(Lookup::Smooth),
        ),
        (
            "lut nearest (CPU twin)",
            &gather_taps,
            Tau::Lut(Lookup::Nearest),
        ),
        ("lut smooth, Vogel spiral", &vogel, Tau::Lut(Lookup::Smooth)),
        ("exact tau, the gather's taps", &gather_taps, Tau::Exact),
        ("exact tau, Vogel spiral", &vogel, Tau::Exact),
        ("exact tau, radii sqrt((i + 1/2) / K)", &half, Tau::Exact),
        ("exact tau, 41 taps", &taps41, Tau::Exact),
        ("exact tau, 64 taps", &taps64, Tau::Exact),
        ("lut smooth, 41 taps", &taps41, Tau::Lut(Lookup::Smooth)),
        ("lut smooth, 64 taps", &taps64, Tau::Lut(Lookup::Smooth)),
        (
            "exact from p_in (in-end error)",
            &gather_taps,
            Tau::ExactFromEndpoint,
        ),
        (
            "exact to stencil (out-end error)",
            &gather_taps,
            Tau::ExactToStencil,
        ),
        ("exact tau, dense kernel", &dense, Tau::Exact),
        (
            "exact from cell centre (1 voxel)",
            &gather_taps,
            Tau::CellExact(1.0),
        ),
        (
            "exact from cell centre (1/2 voxel)",
            &gather_taps,
            Tau::CellExact(0.5),
        ),
        (
            "exact from cell centre (1/4 voxel)",
            &gather_taps,
            Tau::CellExact(0.25),
        ),
        (
            "cell (1/2 voxel) to stencil",
            &gather_taps,
            Tau::CellToStencil(0.5),
        ),
        (
            "cell (1/4 voxel) to stencil",
            &gather_taps,
            Tau::CellToStencil(0.25),
        ),
        (
            "parallel ray at the midpoint",
            &gather_taps,
            Tau::ParallelMid,
        ),
        ("smooth at both ends", &gather_taps, Tau::SmoothBoth),
        ("light cells 1/4 voxel", &gather_taps, Tau::LightCells(0.25)),
        ("light cells 1/2 voxel", &gather_taps, Tau::LightCells(0.5)),
        ("light cells 1 voxel", &gather_taps, Tau::LightCells(1.0)),
        (
            "light cells at exits 1/4 voxel",
            &gather_taps,
            Tau::LightCellsExit(0.25),
        ),
        (
            "light cells at exits 1/3 voxel",
            &gather_taps,
            Tau::LightCellsExit(1.0 / 3.0),
        ),
        (
            "light cells at exits 1/2 voxel",
            &gather_taps,
            Tau::LightCellsExit(0.5),
        ),
        (
            "tangent taylor nearest h 0.3",
            &gather_taps,
            Tau::TaylorTangent {
                h: 0.3,
                smooth: false,
            },
        ),
        (
            "tangent taylor smooth h 0.1",
            &gather_taps,
            Tau::TaylorTangent {
                h: 0.1,
                smooth: true,
            },
        ),
        (
            "tangent taylor smooth h 0.3",
            &gather_taps,
            Tau::TaylorTangent {
                h: 0.3,
                smooth: true,
            },
        ),
        (
            "centre delta",
            &gather_taps,
            Tau::CentreDelta { scaled: false },
        ),
        (
            "centre ratio",
            &gather_taps,
            Tau::CentreDelta { scaled: true },
        ),
        (
            "near out 1 voxel",
            &gather_taps,
            Tau::NearEnds {
                len: 1.0,
                both: false,
            },
        ),
        (
            "near out 2 voxels",
            &gather_taps,
            Tau::NearEnds {
                len: 2.0,
                both: false,
            },
        ),
        (
            "near both 1 voxel",
            &gather_taps,
            Tau::NearEnds {
                len: 1.0,
                both: true,
            },
        ),
        (
            "near both 2 voxels",
            &gather_taps,
            Tau::NearEnds {
                len: 2.0,
                both: true,
            },
        ),
        (
            "additive ends, smooth",
            &gather_taps,
            Tau::Additive(Lookup::Smooth),
        ),
        (
            "additive ends, nearest",
            &gather_taps,
            Tau::Additive(Lookup::Nearest),
        ),
    ] {
        if let Ok(only) = std::env::var("LOOKUP_ERROR_ONLY") {
            if !only.split(',').any(|o| name.contains(o)) {
                continue;
            }
        }
        let clock = std::time::Instant::now();
        let (img, _) = g.gather(kernel, tau);
        eprintln!("{name}: {:.1} s", clock.elapsed().as_secs_f64());
        variants.push((name.into(), img.radiance));
    }
    // LOOKUP_ERROR_ADAPTIVE=1: 41 taps where any of the 21 missed the object (its outline in the
    // light's view), 21 elsewhere; exact tau and the smooth LUT.
    if std::env::var_os("LOOKUP_ERROR_ADAPTIVE").is_some() {
        for (label, tau) in [
            ("exact tau", Tau::Exact),
            ("lut smooth", Tau::Lut(Lookup::Smooth)),
        ] {
            let (coarse, hits) = g.gather(&gather_taps, tau);
            let (fine, _) = g.gather(&taps41, tau);
            let refine: Vec<bool> = hits
                .iter()
                .map(|(h, _)| *h > 0 && (*h as usize) < gather_taps.len())
                .collect();
            let refined = (0..mask.len()).filter(|i| mask[*i] && refine[*i]).count();
            let image = (0..coarse.radiance.len())
                .map(|i| {
                    if refine[i] {
                        fine.radiance[i]
                    } else {
                        coarse.radiance[i]
                    }
                })
                .collect();
            variants.push((
                format!(
                    "{label}, 41 taps where a tap of 21 missed ({:.1} % of the pixels)",
                    100.0 * refined as f64 / mask.iter().filter(|m| **m).count().max(1) as f64
                ),
                image,
            ));
        }
    }
    let rms_ref = (norm / mask.iter().filter(|m| **m).count().max(1) as f64).sqrt();
    for (name, img) in &variants {
        let err: f64 = (0..mask.len())
            .filter(|i| mask[*i])
            .map(|i| sq(img[i], reference[i]))
            .sum();
        let share = |r: Region| {
            let e: f64 = (0..mask.len())
                .filter(|i| mask[*i] && classes[*i] == r)
                .map(|i| sq(img[i], reference[i]))
                .sum();
            (e / norm).sqrt()
        };
        println!(
            "| {name} | {:.4} | {:.4} | {:.4} | {:.4} |",
            (err / norm).sqrt(),
            share(Region::Outer),
            share(Region::Mixed),
            share(Region::Inner)
        );
        if std::env::var_os("LOOKUP_ERROR_ROWS").is_some() {
            // Each band of 1/16 of the rows: its share of the error.
            let bands: Vec<String> = (0..16)
                .map(|b| {
                    let e: f64 = (0..mask.len())
                        .filter(|i| mask[*i] && (*i / size as usize) * 16 / size as usize == b)
                        .map(|i| sq(img[i], reference[i]))
                        .sum();
                    format!("{:.4}", (e / norm).sqrt())
                })
                .collect();
            println!("  rows by 16ths: {}", bands.join(" "));
        }
        if let Some(dir) = &out_dir {
            std::fs::create_dir_all(dir)?;
            let file = dir.join(format!(
                "error_{}.png",
                name.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
            ));
            let pixels: Vec<u8> = (0..mask.len())
                .flat_map(|i| {
                    let e = if mask[i] {
                        (sq(img[i], reference[i]).sqrt() / (0.1 * rms_ref)).min(1.0)
                    } else {
                        0.0
                    };
                    let v = (e * 255.0) as u8;
                    [v, v, v]
                })
                .collect();
            image::save_buffer(&file, &pixels, size, size, image::ColorType::Rgb8)?;
        }
    }
    Ok(())
}
