//! The gather kernel: a pattern of taps over a disk of radius R in light space, a quadrature of
//! the Gaussian kernel `exp(-2 r^2)` (r in units of R, sigma = R/2) over the unit disk.
//!
//! The disk is cut into `K` cells of equal kernel mass by radius: the centre tap stands for the
//! innermost disk (1/K of the mass), then rings of four taps at right angles stand for the
//! annuli of the next 4/K each (the outermost ring takes the one to three taps left over, still
//! equally spaced), each ring turned by the golden angle from the previous one. Every tap weighs
//! the same (its cell's mass), and a ring sits at the radius whose square is the mean `r^2` of its
//! annulus, so the pattern keeps the kernel's second moment. Rings of equally spaced taps make
//! the pattern's mean offset zero and its second moments isotropic exactly, so any linear or
//! quadratic variation of the integrand across the kernel (a tilted face, an irradiance or tau
//! gradient) is integrated without bias. Any `K` is a quadrature of the same continuous kernel,
//! so a dense `K` converges to the integral that the reference computes with its own rule
//! ([`crate::cpu::reference_kernel`]). The weights are normalised at run time over the taps that
//! hit.
//!
//! Why this pattern (docs/DECISIONS.md "The gather's tap pattern"): the paper's
//! Vogel spiral (radius `sqrt(i / K)`, Gaussian weights) is off-centre by 0.017 R at 21 taps and
//! 7.5 % anisotropic in its second moments, a bias that no voxel resolution removes; with this
//! pattern the 21-tap gather is 9-22 % closer to the reference on the cube, Suzanne and Spot,
//! the same on the bunny in resin (1.54 to 1.53 %), a little further on the bottle (3.56 to
//! 3.60 %).

/// Golden angle, radians.
const GOLDEN_ANGLE: f32 = 2.399_963_2;

/// Taps per ring of the pattern.
const RING: u32 = 4;

/// `K` taps as `[x, y, weight]`, offsets in units of the radius; tap 0 is the centre.
pub fn tap_pattern(count: u32) -> Vec<[f32; 3]> {
    let count = count.max(1);
    let k = count as f64;
    // Kernel mass within radius r, as a fraction of the disk's: (1 - exp(-2 r^2)) / (1 - e^-2).
    // With c = 1 - e^-2, r(u)^2 = -ln(1 - c u) / 2, and its integral over u is
    // ((1 - c u) ln(1 - c u) / c + u) / 2.
    let c = 1.0 - (-2.0f64).exp();
    let r2_integral = |u: f64| ((1.0 - c * u) * (1.0 - c * u).ln() / c + u) / 2.0;
    let mut taps = vec![[0.0, 0.0, 1.0]];
    let mut ring = 0;
    while taps.len() < count as usize {
        let left = count - taps.len() as u32;
        // The last ring takes what a full ring would leave over.
        let size = if left < 2 * RING { left } else { RING };
        let u0 = taps.len() as f64 / k;
        let u1 = (taps.len() as f64 + size as f64) / k;
        let r = ((r2_integral(u1) - r2_integral(u0)) / (u1 - u0))
            .max(0.0)
            .sqrt() as f32;
        let turn = (ring + 1) as f32 * GOLDEN_ANGLE;
        for m in 0..size {
            let a = turn + m as f32 * std::f32::consts::TAU / size as f32;
            taps.push([r * a.cos(), r * a.sin(), 1.0]);
        }
        ring += 1;
    }
    taps
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Weighted moments of the pattern: mean offset, `(xx, yy, xy)` and `E[r^2]`.
    fn moments(taps: &[[f32; 3]]) -> ([f64; 2], [f64; 3], f64) {
        let w: f64 = taps.iter().map(|t| t[2] as f64).sum();
        let (mut m, mut c) = ([0.0; 2], [0.0; 3]);
        for t in taps {
            let (x, y, wt) = (t[0] as f64, t[1] as f64, t[2] as f64 / w);
            m[0] += wt * x;
            m[1] += wt * y;
            c[0] += wt * x * x;
            c[1] += wt * y * y;
            c[2] += wt * x * y;
        }
        (m, c, c[0] + c[1])
    }

    #[test]
    fn pattern_starts_at_the_centre_and_stays_in_the_disk() {
        for k in [1, 2, 3, 5, 8, 21, 41, 64, 1024] {
            let taps = tap_pattern(k);
            assert_eq!(taps.len(), k as usize);
            assert_eq!(taps[0], [0.0, 0.0, 1.0]);
            assert!(taps.iter().all(|t| t[0].hypot(t[1]) <= 1.0 && t[2] > 0.0));
        }
    }

    /// The pattern's mean offset is zero and its second moments isotropic (to f32 rounding) for
    /// every K whose last ring has at least three taps; the paper's Vogel spiral was off by
    /// 0.017 R and 7.5 % at 21 taps.
    #[test]
    fn pattern_is_centred_and_isotropic() {
        for k in [4, 5, 9, 12, 21, 41, 64, 1024] {
            let (m, c, _) = moments(&tap_pattern(k));
            assert!(m[0].hypot(m[1]) < 1e-6, "{k} taps: mean offset {m:?}");
            assert!(
                (c[0] - c[1]).abs() < 1e-6 && c[2].abs() < 1e-6,
                "{k} taps: second moments {c:?}"
            );
        }
    }

    /// The taps' second moment of the radius against the continuous kernel's,
    /// `(1 - 3 e^-2) / (2 (1 - e^-2))` = 0.3435 (in R²): within 1 % from 21 taps on (only the
    /// centre cell's moment is missing), within 0.1 % at 1024.
    #[test]
    fn pattern_has_the_kernels_second_moment() {
        let e2 = (-2.0f64).exp();
        let exact = (1.0 - 3.0 * e2) / (2.0 * (1.0 - e2));
        for (k, tolerance) in [(21, 0.01), (41, 0.005), (64, 0.005), (1024, 0.001)] {
            let (_, _, m2) = moments(&tap_pattern(k));
            assert!(
                (m2 - exact).abs() < tolerance * exact,
                "{k} taps: second moment {m2} against {exact}"
            );
        }
    }
}
