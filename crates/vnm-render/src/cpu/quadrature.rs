//! The reference's own kernel quadrature, independent of the gather's Vogel taps
//! ([`crate::model::taps::tap_pattern`]): a polar product rule over the unit disk for the same kernel,
//! weight `exp(-2 r^2)` (radius in units of R), so the reference checks the gather's quadrature
//! instead of sharing it.
//!
//! `n_r` Gauss–Legendre nodes in the radius on [0, 1] (weight `r exp(-2 r^2)` folded into the
//! node weights) times `n_theta` equally spaced angles, each ring turned by the golden angle so no
//! two rings line up.

/// Golden angle, radians.
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// Gauss–Legendre nodes and weights on [-1, 1] (Newton iteration on `P_n`).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            // Initial guess: the Chebyshev-like approximation of the i-th root.
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut derivative = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                let pn = if n == 0 { 1.0 } else { p1 };
                let pn_1 = if n == 0 { 0.0 } else { p0 };
                derivative = n as f64 * (x * pn - pn_1) / (x * x - 1.0);
                let dx = pn / derivative;
                x -= dx;
                if dx.abs() < 1e-15 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * derivative * derivative))
        })
        .collect()
}

/// Rings and angles of the rule with about `taps` nodes: `n_r = round(sqrt(taps / 4))`,
/// `n_theta = taps / n_r` (so 1024 taps are 16 rings of 64).
pub fn rule_shape(taps: u32) -> (u32, u32) {
    let rings = ((taps as f64 / 4.0).sqrt().round() as u32).max(1);
    (rings, (taps / rings).max(1))
}

/// The kernel as `[x, y, weight]` (offsets in units of the radius); weights sum to the kernel's
/// integral over the disk, `pi (1 - e^-2) / 2`. One tap (`taps <= 1`) is the centre alone.
pub fn reference_kernel(taps: u32) -> Vec<[f64; 3]> {
    if taps <= 1 {
        return vec![[0.0, 0.0, 1.0]];
    }
    let (rings, angles) = rule_shape(taps);
    let mut out = Vec::with_capacity((rings * angles) as usize);
    for (ring, (x, w)) in gauss_legendre(rings as usize).into_iter().enumerate() {
        let r = 0.5 * (x + 1.0);
        let ring_weight =
            0.5 * w * r * (-2.0 * r * r).exp() * std::f64::consts::TAU / angles as f64;
        for a in 0..angles {
            let theta =
                std::f64::consts::TAU * a as f64 / angles as f64 + GOLDEN_ANGLE * ring as f64;
            out.push([r * theta.cos(), r * theta.sin(), ring_weight]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        for n in 1..12 {
            let rule = gauss_legendre(n);
            // Exact for degree 2n - 1: integral of x^k over [-1, 1].
            for k in 0..2 * n {
                let exact = if k % 2 == 1 {
                    0.0
                } else {
                    2.0 / (k as f64 + 1.0)
                };
                let q: f64 = rule.iter().map(|(x, w)| w * x.powi(k as i32)).sum();
                assert!((q - exact).abs() < 1e-12, "n {n} k {k}: {q} vs {exact}");
            }
        }
    }

    #[test]
    fn kernel_weights_integrate_the_gaussian_over_the_disk() {
        let exact = std::f64::consts::PI * (1.0 - (-2.0f64).exp()) / 2.0;
        // Gauss–Legendre converges fast in the number of rings (4, 8, 16, 32 here).
        for (taps, tolerance) in [(64, 1e-4), (256, 1e-9), (1024, 1e-9), (4096, 1e-9)] {
            let k = reference_kernel(taps);
            assert_eq!(k.len() as u32, rule_shape(taps).0 * rule_shape(taps).1);
            let sum: f64 = k.iter().map(|t| t[2]).sum();
            assert!(
                (sum - exact).abs() < tolerance * exact,
                "{taps}: {sum} vs {exact}"
            );
            // A smooth integrand: the second moment x^2 + y^2 against its analytic value,
            // integral of 2 pi r^3 exp(-2 r^2) over [0, 1] = pi (1 - 3 e^-2) / 4.
            let m2: f64 = k.iter().map(|t| (t[0] * t[0] + t[1] * t[1]) * t[2]).sum();
            let exact_m2 = std::f64::consts::PI * (1.0 - 3.0 * (-2.0f64).exp()) / 4.0;
            assert!(
                (m2 - exact_m2).abs() < tolerance * exact_m2,
                "{taps}: {m2} vs {exact_m2}"
            );
            assert!(k.iter().all(|t| t[0].hypot(t[1]) < 1.0));
        }
        assert_eq!(reference_kernel(1), vec![[0.0, 0.0, 1.0]]);
    }
}
