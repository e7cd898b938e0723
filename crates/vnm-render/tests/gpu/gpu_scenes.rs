//! The bundled scenes on the headless adapter: the bottle at 60³ renders, and every GPU method
//! against the converged CPU reference on the cube.

use crate::common;

use vnm_render::{cpu, Lookup, Method};

#[test]
fn bottle_at_res_60_renders_and_matches_its_twin() {
    let bake = common::bake_bundled("bottle_wine.glb", &common::options(60));
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let s = common::settings(&bake, 96, 512);
    let frame = common::render(&mut r, &s);
    let (mean, p99, n) = common::relative_error(&frame.radiance, &cpu::gather_twin(&bake, &frame));
    eprintln!(
        "bottle 60: LUT {} B in {} binding(s); {n} px, mean {mean:.2e}, p99 {p99:.2e}",
        bake.lut.byte_len(),
        r.lut_bindings()
    );
    assert!(
        n > 300 && mean < 1e-3 && p99 < 1e-2,
        "mean {mean} p99 {p99} n {n}"
    );
}

#[test]
fn gpu_methods_against_the_reference_on_the_cube() {
    let bake = common::bake_bundled("cube_cavity.glb", &common::options(25));
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut s = common::settings(&bake, 48, 512);
    let reference = cpu::reference(&bake, &s, 256).expect("reference");
    let mut errors = vec![];
    for method in Method::ALL {
        s.method = method;
        let img = common::render(&mut r, &s).radiance;
        let (mean, p99, n) = common::relative_error(&img, &reference);
        eprintln!(
            "cube_cavity {method:?} vs reference: {n} px, mean rel err {mean:.3}, p99 {p99:.3}"
        );
        errors.push(mean);
        // Loose bound: the methods approximate the reference (voxel endpoints, 21 taps, texel
        // snapping); a mean relative error above 50% means a broken formula, not an approximation.
        assert!(n > 300 && mean < 0.5, "{method:?}: mean {mean}");
    }
    // The point of the paper: with a cavity, the LUT beats the straight-distance thickness.
    assert!(
        errors[0] < errors[1],
        "vnm {} vs tsm {}",
        errors[0],
        errors[1]
    );
    // The smooth lookup (the default, measured above) beats the paper's nearest one.
    s.method = Method::Vnm;
    s.lookup = Lookup::Nearest;
    let img = common::render(&mut r, &s).radiance;
    let (nearest, _, _) = common::relative_error(&img, &reference);
    eprintln!(
        "cube_cavity Vnm (nearest) vs reference: mean rel err {nearest:.4} (smooth {:.4})",
        errors[0]
    );
    assert!(
        errors[0] < nearest,
        "smooth {} vs nearest {nearest}",
        errors[0]
    );
    // Coverage-weighted taps (the default, measured above) beat point taps: on the outline
    // in light space a point tap counts its whole cell as on the object or off it.
    s.lookup = Lookup::Smooth;
    s.tap_coverage = false;
    let img = common::render(&mut r, &s).radiance;
    let (point, _, _) = common::relative_error(&img, &reference);
    eprintln!(
        "cube_cavity Vnm (point taps) vs reference: mean rel err {point:.4} (coverage {:.4})",
        errors[0]
    );
    assert!(
        errors[0] < point,
        "coverage {} vs point taps {point}",
        errors[0]
    );
}

/// Mean radiance over pixels covered in both images.
fn mean_radiance(img: &[[f32; 4]], mask_of: &[[f32; 4]]) -> f64 {
    let (sum, n) = img
        .iter()
        .zip(mask_of)
        .filter(|(a, b)| a[3] > 0.5 && b[3] > 0.5)
        .fold((0.0f64, 0usize), |(s, n), (a, _)| {
            (s + (a[0] + a[1] + a[2]) as f64, n + 1)
        });
    sum / n.max(1) as f64
}

/// Pixel-to-pixel roughness: mean |4-neighbour Laplacian| over interior covered pixels, relative
/// to the mean (speckle reads high, a smooth gradient low).
fn roughness(img: &[[f32; 4]], size: usize) -> f64 {
    let l = |x: usize, y: usize| {
        let p = img[y * size + x];
        (p[3] > 0.5).then(|| (p[0] + p[1] + p[2]) as f64)
    };
    let (mut sum, mut n) = (0.0, 0usize);
    for y in 1..size - 1 {
        for x in 1..size - 1 {
            if let (Some(c), Some(a), Some(b), Some(d), Some(e)) =
                (l(x, y), l(x - 1, y), l(x + 1, y), l(x, y - 1), l(x, y + 1))
            {
                sum += (4.0 * c - a - b - d - e).abs();
                n += 1;
            }
        }
    }
    sum / n.max(1) as f64 / mean_radiance(img, img)
}

/// A face lit and seen from the same side: every tap's path lies in the face plane. The
/// reference puts both path ends just inside the medium, so tau = sigma_t |x_in - x_out| there,
/// as tsm computes it exactly: they agree within 1 % (the kernel and texel snapping differ), and
/// the reference is no rougher than tsm (before the fix it read 5.5 % bright and speckled).
#[test]
fn lit_and_seen_faces_reference_agrees_with_tsm() {
    let bake = common::bake_bundled("cube_cavity.glb", &common::options(25));
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let size = 64;
    let mut s = common::settings(&bake, size, 512);
    s.camera_dir = vnm_render::direction_from_az_el(30.0, 20.0);
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(30.0, 20.0));
    let (reference, convergence) =
        cpu::reference_with_convergence(&bake, &s, 256).expect("reference");
    let reference = reference.radiance_rgba();
    s.method = Method::Tsm;
    let tsm = common::render(&mut r, &s).radiance;
    let ratio = mean_radiance(&reference, &tsm) / mean_radiance(&tsm, &reference);
    let (rough_ref, rough_tsm) = (
        roughness(&reference, size as usize),
        roughness(&tsm, size as usize),
    );
    let c = convergence.expect("convergence");
    eprintln!(
        "lit faces: reference/tsm {ratio:.4}, roughness {rough_ref:.4} vs {rough_tsm:.4}, \
         convergence {:.2e}",
        c.rel_rms_difference
    );
    assert!((ratio - 1.0).abs() < 0.01, "reference/tsm = {ratio}");
    assert!(
        rough_ref <= 1.1 * rough_tsm,
        "{rough_ref} vs tsm {rough_tsm}"
    );
    assert!(c.rel_rms_difference < 0.01, "{c:?}");
}
