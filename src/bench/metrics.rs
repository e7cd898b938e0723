//! Error of a rendered image against the reference over a fixed set of object pixels, and the
//! median of timing samples.
//!
//! Definitions (also in docs/PERFORMANCE.md). Let `M` be the object mask (pixels covered in the
//! reference *and* by the camera pass, the same set for every method of a scene), `L_p` and
//! `R_p` the linear RGB radiance of pixel `p` in the image and in the reference:
//!
//! - relative RMSE = `sqrt( sum_{p in M} |L_p - R_p|^2 / sum_{p in M} |R_p|^2 )` (Euclidean norm
//!   over RGB), i.e. the RMS error divided by the RMS of the reference;
//! - per-pixel relative error `e_p = |L_p - R_p| / max(|R_p|, f)` with the floor
//!   `f = 0.01 * mean_{p in M} |R_p|`, so that nearly black pixels do not divide by zero;
//! - p99 = the 99th percentile of `e_p` over `M` (nearest rank: the `ceil(0.99 n)`-th smallest).

/// A pixel counts as covered when its alpha exceeds this.
const COVERED: f32 = 0.5;
/// Floor of the per-pixel relative error, as a fraction of the mean reference norm.
pub(crate) const FLOOR_FRACTION: f64 = 0.01;

/// Error of one image against the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ErrorStats {
    /// RMS error over the mask divided by the RMS of the reference.
    pub(crate) rel_rmse: f64,
    /// 99th percentile of the per-pixel relative error.
    pub(crate) p99: f64,
    /// Pixels in the mask.
    pub(crate) pixels: usize,
    /// Relative RMSE over the faces lit and seen (normal towards both the camera and the light).
    pub(crate) lit_seen_rel_rmse: Option<f64>,
    /// Relative RMSE over the faces seen through the medium (lit only from behind).
    pub(crate) through_rel_rmse: Option<f64>,
}

/// Where a pixel of the object lies, for the per-region breakdown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Region {
    /// The visible face also faces the light: the light enters where the camera looks.
    LitAndSeen,
    /// The visible face is turned away from the light: only light through the medium reaches it.
    SeenThrough,
}

/// The region of every pixel from the reference's camera-facing normals and the direction
/// towards the light.
pub(crate) fn regions(normals: &[[f32; 3]], light_dir: glam::Vec3) -> Vec<Region> {
    normals
        .iter()
        .map(|n| {
            if glam::Vec3::from(*n).dot(light_dir) > 0.0 {
                Region::LitAndSeen
            } else {
                Region::SeenThrough
            }
        })
        .collect()
}

/// [`error_stats`] with the per-region breakdown over `regions`.
pub(crate) fn error_stats_by_region(
    image: &[[f32; 4]],
    reference: &[[f32; 4]],
    mask: &[bool],
    regions: &[Region],
) -> Option<ErrorStats> {
    let mut all = error_stats(image, reference, mask)?;
    let of = |region: Region| {
        let sub: Vec<bool> = mask
            .iter()
            .zip(regions)
            .map(|(m, r)| *m && *r == region)
            .collect();
        error_stats(image, reference, &sub).map(|e| e.rel_rmse)
    };
    if regions.len() == mask.len() {
        all.lit_seen_rel_rmse = of(Region::LitAndSeen);
        all.through_rel_rmse = of(Region::SeenThrough);
    }
    Some(all)
}

/// The object mask: pixels covered in `reference` and in `coverage` (alpha > 0.5 in both).
pub(crate) fn object_mask(reference: &[[f32; 4]], coverage: &[[f32; 4]]) -> Vec<bool> {
    reference
        .iter()
        .zip(coverage)
        .map(|(r, c)| r[3] > COVERED && c[3] > COVERED)
        .collect()
}

fn norm(p: &[f32; 4]) -> f64 {
    let (r, g, b) = (p[0] as f64, p[1] as f64, p[2] as f64);
    (r * r + g * g + b * b).sqrt()
}

fn diff_norm(a: &[f32; 4], b: &[f32; 4]) -> f64 {
    (0..3)
        .map(|c| {
            let d = a[c] as f64 - b[c] as f64;
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// Error of `image` against `reference` over `mask` (all three the same length). A pixel of the
/// image that is NaN or infinite counts as an infinite error. Returns `None` for an empty mask or
/// mismatched lengths.
pub(crate) fn error_stats(
    image: &[[f32; 4]],
    reference: &[[f32; 4]],
    mask: &[bool],
) -> Option<ErrorStats> {
    if image.len() != reference.len() || mask.len() != reference.len() {
        return None;
    }
    let pixels: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
    if pixels.is_empty() {
        return None;
    }
    let n = pixels.len() as f64;
    let mean_ref = pixels.iter().map(|&i| norm(&reference[i])).sum::<f64>() / n;
    let floor = (FLOOR_FRACTION * mean_ref).max(f64::MIN_POSITIVE);
    let mut num = 0.0;
    let mut den = 0.0;
    let mut rel: Vec<f64> = Vec::with_capacity(pixels.len());
    for &i in &pixels {
        let d = diff_norm(&image[i], &reference[i]);
        let d = if d.is_finite() { d } else { f64::INFINITY };
        let r = norm(&reference[i]);
        num += d * d;
        den += r * r;
        rel.push(d / r.max(floor));
    }
    rel.sort_by(f64::total_cmp);
    let rank = ((0.99 * n).ceil() as usize).clamp(1, rel.len());
    let rel_rmse = if den > 0.0 {
        (num / den).sqrt()
    } else if num == 0.0 {
        0.0
    } else {
        f64::INFINITY
    };
    Some(ErrorStats {
        rel_rmse,
        p99: rel[rank - 1],
        pixels: pixels.len(),
        lit_seen_rel_rmse: None,
        through_rel_rmse: None,
    })
}

/// Median of `samples` (mean of the middle two for an even count); `None` when empty.
pub(crate) fn median(samples: &[f64]) -> Option<f64> {
    if samples.is_empty() {
        return None;
    }
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    Some(if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_split_the_error() {
        let up = glam::Vec3::Y;
        let regions = regions(&[[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]], up);
        assert_eq!(
            regions,
            [Region::LitAndSeen, Region::SeenThrough, Region::SeenThrough]
        );
        let reference = [[1.0, 0.0, 0.0, 1.0]; 3];
        // Exact on the lit face, 10 % off on the two seen through.
        let image = [
            [1.0, 0.0, 0.0, 1.0],
            [1.1, 0.0, 0.0, 1.0],
            [0.9, 0.0, 0.0, 1.0],
        ];
        let e = error_stats_by_region(&image, &reference, &[true; 3], &regions).unwrap();
        assert_eq!(e.lit_seen_rel_rmse, Some(0.0));
        assert!((e.through_rel_rmse.unwrap() - 0.1).abs() < 1e-6);
        assert!((e.rel_rmse - (0.02f64 / 3.0).sqrt()).abs() < 1e-6);
    }

    fn grey(v: f32) -> [f32; 4] {
        [v, v, v, 1.0]
    }

    #[test]
    fn exact_image_has_zero_error() {
        let r: Vec<_> = (1..=10).map(|i| grey(i as f32)).collect();
        let mask = object_mask(&r, &r);
        let e = error_stats(&r, &r, &mask).unwrap();
        assert_eq!((e.rel_rmse, e.p99, e.pixels), (0.0, 0.0, 10));
    }

    #[test]
    fn known_input_gives_known_rmse_and_p99() {
        // 100 object pixels of radiance 1 (grey); the image is 10% too bright on 99 of them and
        // twice as bright on one. A background pixel (alpha 0) is wildly wrong but not in the mask.
        let mut reference: Vec<_> = (0..100).map(|_| grey(1.0)).collect();
        let mut image: Vec<_> = (0..100).map(|_| grey(1.1)).collect();
        image[42] = grey(2.0);
        reference.push([0.0; 4]);
        image.push([9.0, 9.0, 9.0, 1.0]);
        let mask = object_mask(&reference, &image);
        assert_eq!(mask.iter().filter(|m| **m).count(), 100);
        let e = error_stats(&image, &reference, &mask).unwrap();
        // Per pixel |L - R| / |R| = 0.1 (99 pixels) and 1.0 (one); RGB norms cancel.
        let expected_rmse = ((99.0 * 0.01 + 1.0) / 100.0f64).sqrt();
        assert!((e.rel_rmse - expected_rmse).abs() < 1e-6, "{e:?}");
        // ceil(0.99 * 100) = 99th smallest of [0.1 x 99, 1.0] is 0.1; the outlier is the 100th.
        assert!((e.p99 - 0.1).abs() < 1e-6, "{e:?}");
        assert_eq!(e.pixels, 100);
    }

    #[test]
    fn p99_sees_the_worst_percent() {
        // 50 pixels, 2 of them bad: ceil(0.99 * 50) = 50th smallest = the worst.
        let reference: Vec<_> = (0..50).map(|_| grey(2.0)).collect();
        let mut image = reference.clone();
        image[0] = grey(3.0);
        image[1] = grey(5.0);
        let mask = vec![true; 50];
        let e = error_stats(&image, &reference, &mask).unwrap();
        assert!((e.p99 - 1.5).abs() < 1e-6, "{e:?}");
    }

    #[test]
    fn dark_pixels_use_the_floor_and_nan_is_infinite() {
        // Mean reference norm = (sqrt(3) * 1 + 0) / 2; floor = 1% of that.
        let reference = vec![grey(1.0), grey(0.0)];
        let image = vec![grey(1.0), grey(0.01)];
        let e = error_stats(&image, &reference, &[true, true]).unwrap();
        let floor = 0.01 * 3f64.sqrt() / 2.0;
        let expected = 0.01 * 3f64.sqrt() / floor;
        assert!((e.p99 - expected).abs() < 1e-4, "{e:?}");
        let nan = vec![grey(1.0), [f32::NAN, 0.0, 0.0, 1.0]];
        let e = error_stats(&nan, &reference, &[true, true]).unwrap();
        assert!(e.rel_rmse.is_infinite() && e.p99.is_infinite());
    }

    #[test]
    fn empty_mask_and_bad_lengths_are_none() {
        let r = vec![grey(1.0)];
        assert!(error_stats(&r, &r, &[false]).is_none());
        assert!(error_stats(&r, &[], &[true]).is_none());
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }
}
