//! The gather kernel: a TSM-style pattern of taps over a disk of radius R in light space.
//!
//! Tap `i` of `K` sits on a Vogel (golden-angle) spiral at radius `sqrt(i / K)` (in units of R)
//! and angle `i * 137.5°`, so tap 0 is the centre and the taps cover the disk with uniform
//! density; its weight is a Gaussian `exp(-2 r^2)` (sigma = R/2). Any `K` is a quadrature of the
//! same continuous kernel, so a dense `K` (the reference) converges to the integral that the 21
//! default taps approximate. The weights are normalised at run time over the taps that hit.

/// Golden angle, radians.
const GOLDEN_ANGLE: f32 = 2.399_963_2;

/// `K` taps as `[x, y, weight]`, offsets in units of the radius.
pub fn tap_pattern(count: u32) -> Vec<[f32; 3]> {
    let k = count.max(1) as f32;
    (0..count.max(1))
        .map(|i| {
            let r = (i as f32 / k).sqrt();
            let a = i as f32 * GOLDEN_ANGLE;
            [r * a.cos(), r * a.sin(), (-2.0 * r * r).exp()]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_starts_at_the_centre_and_stays_in_the_disk() {
        for k in [1, 21, 64, 1024] {
            let taps = tap_pattern(k);
            assert_eq!(taps.len(), k as usize);
            assert_eq!(taps[0], [0.0, 0.0, 1.0]);
            assert!(taps.iter().all(|t| t[0].hypot(t[1]) <= 1.0 && t[2] > 0.0));
        }
    }
}
