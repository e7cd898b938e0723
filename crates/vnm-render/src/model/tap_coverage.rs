//! Coverage-weighted gather taps: each tap of the kernel stands for a cell of the
//! disk ([`crate::model::taps`]), but a point tap counts its whole cell as on the object or off it, so on
//! the object's outline in light space (where part of the kernel falls off the object, or onto a
//! grazing face) the 21-tap sum misjudges how much of the kernel hits and the normalised weights
//! jump from pixel to pixel. The coverage pass (shaders/tap_coverage.wgsl) box-filters the light
//! maps once per frame into blocks of `2^level` texels, about a tap's cell: per block the share of
//! its texels on the object, the mean `Ft` over them times that share, and their mean light NDC
//! position times that share. The gather samples it bilinearly at each tap and
//!
//! - weighs the tap by its cell's mass times the share (instead of 1 or 0),
//! - takes the block's mean `Ft` (a better quadrature of the irradiance over the cell),
//! - takes tau at the tap's own texel, or at the covered part's centroid where the tap's texel
//!   misses the object (a tap just off the outline still stands for the part of its cell on it).
//!
//! A single tap stays a point tap (the delta kernel, as the reference's one-tap rule: see
//! `FrameParams::new`). Interior pixels keep their taps (share 1); as the tap count grows the cells, the blocks and
//! the difference from point taps shrink, so a dense kernel converges to the same integral the
//! reference computes. Measured on the bottle at 60³ (docs/PERFORMANCE.md): the
//! 21 taps with exact tau go from 1.82 % to 1.26 % from the reference, about what 41 point taps
//! give (1.24 %); the CPU twin ([`crate::cpu::gather_twin`]) mirrors this module.

use glam::{Vec2, Vec4};

use crate::model::limits::SENTINEL;

/// Largest block level: blocks of 64² texels (a kernel cell wider than that is rare: a light map
/// far finer than the voxels).
pub const MAX_COVERAGE_LEVEL: u32 = 6;

/// Taps whose cell has a smaller share on the object are skipped (`COVERAGE_MIN_SHARE` in WGSL).
pub const MIN_SHARE: f32 = 1e-6;

/// A tap whose own texel misses takes x_in at the texel under its covered part's centroid moved
/// by this many texels along x and y (`COVERAGE_NUDGE_TEXELS` in WGSL). The centroid of a few
/// texel centres often lies exactly on a texel edge (two covered texels side by side), where the
/// GPU's and the CPU's roundings would pick different texels (the twin test caught it). Moved by
/// 1 - 1/sqrt(2) texel, an irrational fraction, a mean of a few texel centres no longer lands on
/// an edge; a tenth of a texel's move of x_in changes nothing measurable.
pub const CENTROID_NUDGE_TEXELS: f32 = 0.292_893_2;

/// The light NDC point whose texel a tap with coverage `cover` (a sample of the coverage map)
/// takes when its own texel misses: the covered part's centroid, nudged by
/// [`CENTROID_NUDGE_TEXELS`] (mirrors `gather` in shaders/gather.wgsl).
pub fn centroid(cover: Vec4, light_map: u32) -> Vec2 {
    let nudge = CENTROID_NUDGE_TEXELS * 2.0 / light_map as f32;
    Vec2::new(cover.z, cover.w) / cover.x + Vec2::new(nudge, -nudge)
}

/// The block level for `taps` taps of radius `tap_radius_ndc` (light NDC) on a `light_map`²
/// map: the largest power of two not above the side of a tap's mean cell (`R sqrt(pi / K)` in
/// texels), 0 (single texels) below two texels, at most [`MAX_COVERAGE_LEVEL`].
pub fn coverage_level(taps: u32, tap_radius_ndc: f32, light_map: u32) -> u32 {
    let radius_texels = tap_radius_ndc * light_map as f32 / 2.0;
    let cell_side = (std::f32::consts::PI / taps.max(1) as f32).sqrt() * radius_texels;
    if cell_side.is_nan() || cell_side < 2.0 {
        return 0;
    }
    (cell_side.log2().floor() as u32).min(MAX_COVERAGE_LEVEL)
}

/// Side of the coverage map of a `light_map`² map at `level`, texels.
pub fn coverage_side(light_map: u32, level: u32) -> u32 {
    light_map.div_ceil(1 << level).max(1)
}

/// The coverage map on the CPU, row-major, top row first (mirrors `cs_coverage` in
/// shaders/tap_coverage.wgsl, in the same order of f32 sums): per block of `2^level` texels of
/// the light map (`vnm`, `irradiance` of side `light_map`), `(share, share * mean Ft, share *
/// mean NDC x, share * mean NDC y)`. Texels past the map's edge count as off the object.
pub fn coverage_map(vnm: &[u32], irradiance: &[[f32; 4]], light_map: u32, level: u32) -> Vec<Vec4> {
    let side = coverage_side(light_map, level) as usize;
    let block = 1usize << level;
    let n = light_map as usize;
    let texels = (block * block) as f32;
    let mut out = vec![Vec4::ZERO; side * side];
    for by in 0..side {
        for bx in 0..side {
            let mut acc = Vec4::ZERO;
            for dy in 0..block {
                for dx in 0..block {
                    let (x, y) = (bx * block + dx, by * block + dy);
                    if x >= n || y >= n || vnm[y * n + x] == SENTINEL {
                        continue;
                    }
                    let centre = crate::model::view::light_texel_centre(x, y, light_map);
                    acc += Vec4::new(1.0, irradiance[y * n + x][3], centre.x, centre.y);
                }
            }
            out[by * side + bx] = acc / texels;
        }
    }
    out
}

/// Bilinear sample of a coverage map (`map`, side `coverage_side(light_map, level)`) at light NDC
/// `q`, edges clamped (mirrors `coverage_at` in shaders/gather.wgsl).
pub fn sample(map: &[Vec4], light_map: u32, level: u32, q: Vec2) -> Vec4 {
    let side = coverage_side(light_map, level) as i32;
    let block = (1u32 << level) as f32;
    let t = crate::model::view::light_map_coords(q, light_map) / block - 0.5;
    let i0 = t.floor();
    let f = t - i0;
    let at = |dx: i32, dy: i32| {
        let x = (i0.x as i32 + dx).clamp(0, side - 1);
        let y = (i0.y as i32 + dy).clamp(0, side - 1);
        map[(y * side + x) as usize]
    };
    let top = at(0, 0) * (1.0 - f.x) + at(1, 0) * f.x;
    let bottom = at(0, 1) * (1.0 - f.x) + at(1, 1) * f.x;
    top * (1.0 - f.y) + bottom * f.y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_follows_the_cell_side() {
        // 21 taps of radius 16 texels: cells of sqrt(pi / 21) * 16 = 6.2 texels -> blocks of 4.
        let ndc = 16.0 * 2.0 / 1024.0;
        assert_eq!(coverage_level(21, ndc, 1024), 2);
        // Four times the map: cells of 24.8 texels -> blocks of 16.
        assert_eq!(coverage_level(21, ndc, 4096), 4);
        // Cells under two texels: single texels.
        assert_eq!(coverage_level(64, ndc, 256), 0);
        assert_eq!(coverage_level(21, f32::NAN, 1024), 0);
        assert_eq!(coverage_level(1, 2.0, 16384), MAX_COVERAGE_LEVEL);
    }

    /// A map whose left half is on the object (Ft 0.5): the blocks' shares, Ft and centroids,
    /// and a bilinear sample across the edge.
    #[test]
    fn blocks_and_samples_of_a_straight_edge() {
        let n = 16u32;
        let vnm: Vec<u32> = (0..n * n)
            .map(|i| if i % n < 6 { 7 } else { SENTINEL })
            .collect();
        let irradiance = vec![[0.0, 0.0, 0.0, 0.5]; (n * n) as usize];
        let map = coverage_map(&vnm, &irradiance, n, 2);
        assert_eq!(map.len(), 16);
        // Blocks of four columns: 0..4 on, 4..8 half on (columns 4 and 5), 8.. off.
        let (full, half, off) = (map[0], map[1], map[2]);
        assert_eq!(full.x, 1.0);
        assert_eq!(full.y / full.x, 0.5);
        assert_eq!(half.x, 0.5);
        assert_eq!(off, Vec4::ZERO);
        // The half block's centroid: columns 4 and 5, NDC x = (5 + 0.5) / 16 * 2 - 1 on average.
        let centroid_x = half.z / half.x;
        assert!(
            (centroid_x - (5.0 / 16.0 * 2.0 - 1.0)).abs() < 1e-6,
            "{centroid_x}"
        );
        // At the texel edge x = 6 (NDC -0.25), the sample blends the blocks centred on texels 6
        // (block 1, share 0.5) and 10 (block 2, share 0): t = 6/4 - 0.5 = 1, so block 1 alone.
        let s = sample(&map, n, 2, Vec2::new(6.0 / 16.0 * 2.0 - 1.0, 0.0));
        assert!((s.x - 0.5).abs() < 1e-6, "{s}");
        // Halfway between the centres of blocks 0 and 1 (texel 4): shares 1 and 0.5 -> 0.75.
        let s = sample(&map, n, 2, Vec2::new(4.0 / 16.0 * 2.0 - 1.0, 0.0));
        assert!((s.x - 0.75).abs() < 1e-6, "{s}");
    }
}
