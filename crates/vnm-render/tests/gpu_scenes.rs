//! The bundled scenes on the headless adapter: the bottle at 60³ renders, and every GPU method
//! against the converged CPU reference on the cube.

mod common;

use vnm_render::{cpu, Method};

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
}
