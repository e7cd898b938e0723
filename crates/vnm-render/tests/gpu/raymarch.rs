//! The `raymarch` baseline converges to the reference as its steps grow.

use crate::common;

use vnm_render::{cpu, Method};

/// Relative RMSE of `actual` against `expected` over the pixels both cover (the bench's
/// metric): `sqrt(sum |L - R|^2 / sum |R|^2)`.
fn rel_rmse(actual: &[[f32; 4]], expected: &[[f32; 4]]) -> f64 {
    let (mut err, mut norm) = (0.0f64, 0.0f64);
    for (a, e) in actual.iter().zip(expected) {
        if a[3] > 0.5 && e[3] > 0.5 {
            for c in 0..3 {
                err += f64::from(a[c] - e[c]).powi(2);
                norm += f64::from(e[c]).powi(2);
            }
        }
    }
    (err / norm.max(f64::MIN_POSITIVE)).sqrt()
}

/// The cube with its spherical cavity at res 16, 80² pixels, the default 21 coverage taps and a
/// 1024² light map against the reference with 256 taps: the ray-march's rel RMSE falls
/// strictly from 4 to 16 to 64 steps (3.9, 2.44, 2.36 % when written), 64 steps end under 3 %
/// (the floor is the 21-tap kernel's and the 16³ fields'; the label ray-march this one
/// replaced stayed at 11 % from 4 to 64 steps on the bundled cube, its first and last voxels
/// being whole voxels), and the DDA (`raymarch_steps` None) is within 10 % of the 64 steps'
/// error.
#[test]
fn raymarch_error_falls_as_its_steps_grow() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut s = common::settings(&bake, 80, 1024);
    s.method = Method::Raymarch;
    let reference = cpu::reference(&bake, &s, 256).expect("reference");
    let mut errors = Vec::new();
    for steps in [Some(4), Some(16), Some(64), None] {
        s.raymarch_steps = steps;
        let frame = common::render(&mut r, &s);
        let e = rel_rmse(&frame.radiance, &reference);
        eprintln!("raymarch {steps:?} steps: rel RMSE {:.3} %", e * 100.0);
        errors.push(e);
    }
    assert!(
        errors[0] > errors[1] && errors[1] > errors[2],
        "rel RMSE at 4, 16, 64 steps: {errors:?}"
    );
    assert!(errors[2] < 0.03, "64 steps: rel RMSE {}", errors[2]);
    assert!(
        errors[3] < 1.1 * errors[2],
        "DDA {} against 64 steps {}",
        errors[3],
        errors[2]
    );
}
