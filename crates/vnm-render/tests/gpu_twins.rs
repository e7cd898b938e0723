//! Every GPU method against its CPU twin, on the headless adapter.

mod common;

use vnm_render::{cpu, Method};

#[test]
fn every_gpu_method_matches_its_cpu_twin() {
    for (name, scene, res) in [
        ("cube_cavity", vnm_render::scenes::cube_cavity(true), 16),
        ("nested_spheres", vnm_render::scenes::nested_spheres(), 16),
    ] {
        let bake = common::bake(scene, res);
        let Some(mut r) = common::renderer(&bake) else {
            return;
        };
        for method in Method::ALL {
            let mut s = common::settings(&bake, 64, 256);
            s.method = method;
            let frame = common::render(&mut r, &s);
            let twin = cpu::gather_twin(&bake, &frame);
            let (mean, p99, n) = common::relative_error(&frame.radiance, &twin);
            eprintln!("{name} {method:?}: {n} px, mean rel err {mean:.2e}, p99 {p99:.2e}");
            // Same inputs, same f32 formulas: only rounding (exp, DDA boundaries) differs.
            let ok = n > 500 && mean < 1e-3 && p99 < 1e-2;
            if !ok {
                common::write_failure(
                    &format!("twin-{name}-{method:?}"),
                    &frame.radiance,
                    &twin,
                    64,
                );
            }
            assert!(ok, "{name} {method:?}: mean {mean}, p99 {p99}, {n} px");
        }
    }
}

#[test]
fn fixed_step_raymarch_matches_its_cpu_twin() {
    let bake = common::bake(vnm_render::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut exact = common::settings(&bake, 64, 256);
    exact.method = Method::Raymarch;
    let dda = common::render(&mut r, &exact).radiance;
    for steps in [1, 7, 64] {
        let mut s = exact.clone();
        s.raymarch_steps = Some(steps);
        let frame = common::render(&mut r, &s);
        let twin = cpu::gather_twin(&bake, &frame);
        let (mean, p99, n) = common::relative_error(&frame.radiance, &twin);
        eprintln!("raymarch {steps} steps: {n} px, mean rel err {mean:.2e}, p99 {p99:.2e}");
        let ok = n > 500 && mean < 1e-3 && p99 < 1e-2;
        if !ok {
            common::write_failure(
                &format!("twin-raymarch-{steps}-steps"),
                &frame.radiance,
                &twin,
                64,
            );
        }
        assert!(ok, "raymarch {steps} steps: mean {mean}, p99 {p99}, {n} px");
        if steps == 64 {
            // Many fixed steps converge to the exact DDA.
            let (mean, _, _) = common::relative_error(&frame.radiance, &dda);
            assert!(mean < 0.05, "64 steps vs exact DDA: mean rel err {mean}");
        }
    }
    let mut bad = exact.clone();
    bad.raymarch_steps = Some(0);
    assert!(r.render(&bad).is_err(), "0 raymarch steps must be refused");
}
