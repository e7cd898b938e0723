//! Every GPU method against its CPU twin, on the headless adapter.

use crate::common;

use vnm_render::{cpu, Lookup, Method};

#[test]
fn every_gpu_method_matches_its_cpu_twin() {
    for (name, scene, res) in [
        ("cube_cavity", vnm_bake::scenes::cube_cavity(true), 16),
        ("nested_spheres", vnm_bake::scenes::nested_spheres(), 16),
    ] {
        let bake = common::bake(scene, res);
        let Some(mut r) = common::renderer(&bake) else {
            return;
        };
        // Coverage-weighted taps (the default) for every method, point taps for vnm.
        let variants = Method::ALL
            .map(|m| (m, Lookup::Smooth, true))
            .into_iter()
            .chain([
                (Method::Vnm, Lookup::Nearest, true),
                (Method::Vnm, Lookup::Smooth, false),
            ]);
        for (method, lookup, coverage) in variants {
            let mut s = common::settings(&bake, 64, 256);
            s.method = method;
            s.lookup = lookup;
            s.tap_coverage = coverage;
            let lookup = format!(
                "{lookup}, {}",
                if coverage { "coverage" } else { "point taps" }
            );
            let frame = common::render(&mut r, &s);
            let twin = cpu::gather_twin(&bake, &frame);
            let (mean, p99, n) = common::relative_error(&frame.radiance, &twin);
            eprintln!(
                "{name} {method:?} ({lookup}): {n} px, mean rel err {mean:.2e}, p99 {p99:.2e}"
            );
            // Same inputs, same f32 formulas: only rounding (exp, DDA boundaries) differs.
            let ok = n > 500 && mean < 1e-3 && p99 < 1e-2;
            if !ok {
                common::write_failure(
                    &format!("twin-{name}-{method:?}-{lookup}"),
                    &frame.radiance,
                    &twin,
                    64,
                );
            }
            assert!(
                ok,
                "{name} {method:?} ({lookup}): mean {mean}, p99 {p99}, {n} px"
            );
        }
    }
}

/// The coverage pass against `tap_coverage::coverage_map` over the same read-back light maps:
/// the same sums in the same order, so equal up to f32 rounding (1e-6); and its level follows
/// the kernel (blocks of 4 texels for 21 taps of radius one voxel on a 256 map at res 16).
#[test]
fn coverage_map_matches_its_cpu_twin() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    for light_map in [256, 250] {
        let s = common::settings(&bake, 32, light_map);
        let frame = common::render(&mut r, &s);
        let level = frame.params.frame.coverage_level;
        let cpu = vnm_render::model::tap_coverage::coverage_map(
            &frame.light_vnm,
            &frame.light_irradiance,
            light_map,
            level,
        );
        assert_eq!(frame.light_coverage.len(), cpu.len(), "map {light_map}");
        let worst = frame
            .light_coverage
            .iter()
            .zip(&cpu)
            .map(|(g, c)| (glam::Vec4::from(*g) - *c).abs().max_element())
            .fold(0.0f32, f32::max);
        let covered = cpu.iter().filter(|c| c.x > 0.0).count();
        eprintln!("coverage map {light_map}: level {level}, {covered} blocks on the object, worst {worst:.1e}");
        assert!(covered > 50, "map {light_map}: {covered} covered blocks");
        assert!(worst <= 1e-6, "map {light_map}: worst difference {worst}");
    }
    // A single tap is the delta kernel: a point tap even with coverage on.
    let mut one = common::settings(&bake, 32, 256);
    one.taps = 1;
    assert_eq!(r.params(&one).expect("params").frame.tap_coverage, 0);
    let s = common::settings(&bake, 32, 256);
    let params = r.params(&s).expect("params");
    assert_eq!(params.frame.tap_coverage, 1);
    let radius_texels = params.frame.tap_radius_ndc * 128.0;
    let level = params.frame.coverage_level;
    let cell = (std::f32::consts::PI / 21.0).sqrt() * radius_texels;
    assert!(
        (1u32 << level) as f32 <= cell && cell < (2u32 << level) as f32,
        "level {level} for cells of {cell} texels"
    );
}

#[test]
fn fixed_step_raymarch_matches_its_cpu_twin() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut exact = common::settings(&bake, 64, 256);
    exact.method = Method::Raymarch;
    let dda_frame = common::render(&mut r, &exact);
    // The DDA (`raymarch_steps` None) against its twin too.
    let twin = cpu::gather_twin(&bake, &dda_frame);
    let (mean, p99, n) = common::relative_error(&dda_frame.radiance, &twin);
    eprintln!("raymarch DDA: {n} px, mean rel err {mean:.2e}, p99 {p99:.2e}");
    assert!(
        n > 500 && mean < 1e-3 && p99 < 1e-2,
        "DDA: mean {mean}, p99 {p99}"
    );
    let dda = dda_frame.radiance;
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
            // Many fixed steps converge to the DDA (exact in the voxels no surface crosses).
            let (mean, _, _) = common::relative_error(&frame.radiance, &dda);
            assert!(mean < 0.01, "64 steps vs the DDA: mean rel err {mean}");
        }
    }
    let mut bad = exact.clone();
    bad.raymarch_steps = Some(0);
    assert!(r.render(&bad).is_err(), "0 raymarch steps must be refused");
}

/// The AOV outputs of the gather (centre-tap tau, kernel transmittance) match the CPU twin, and
/// with one tap `T = exp(-tau)` and `L = (1/pi) Ft_out Ft_in I T` hold per pixel.
#[test]
fn gather_aovs_match_the_twin_and_one_tap_is_exact() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 16);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    for method in Method::ALL {
        for taps in [21, 1] {
            let mut s = common::settings(&bake, 64, 256);
            s.method = method;
            s.taps = taps;
            let frame = common::render(&mut r, &s);
            let twin = cpu::gather_twin_pixels(&bake, &frame);
            let mut compared = 0;
            for (i, t) in twin.iter().enumerate() {
                if frame.camera_position[i][3] <= 0.5 {
                    assert_eq!(
                        frame.transmittance[i], [0.0; 4],
                        "background pixel {i} has AOVs"
                    );
                    continue;
                }
                compared += 1;
                for c in 0..4 {
                    let (g, e) = (frame.centre_tau[i][c], t.centre_tau[c]);
                    assert!(
                        (g - e).abs() <= 1e-4 * (1.0 + e.abs()),
                        "{method:?} tau px {i}: {g} vs {e}"
                    );
                    let (g, e) = (frame.transmittance[i][c], t.transmittance[c]);
                    assert!((g - e).abs() <= 1e-4, "{method:?} T px {i}: {g} vs {e}");
                }
                if taps == 1 && frame.centre_tau[i][3] > 0.0 {
                    // One tap: T is exp(-tau) of the centre tap, and L = (1/pi) Ft_out Ft_in I T,
                    // i.e. L / T is the same for all three colour channels when I is grey.
                    for c in 0..3 {
                        let expected = (-frame.centre_tau[i][c]).exp();
                        let got = frame.transmittance[i][c];
                        assert!(
                            (got - expected).abs() <= 1e-6 + 1e-5 * expected,
                            "{method:?} px {i}: T {got} vs exp(-tau) {expected}"
                        );
                    }
                    let ratio: Vec<f32> = (0..3)
                        .filter(|c| frame.transmittance[i][*c] > 1e-6)
                        .map(|c| frame.radiance[i][c] / frame.transmittance[i][c])
                        .collect();
                    for w in ratio.windows(2) {
                        assert!(
                            (w[0] - w[1]).abs() <= 1e-4 * w[0].abs(),
                            "{method:?} px {i}: L/T {ratio:?}"
                        );
                    }
                }
            }
            assert!(compared > 500, "{method:?}: only {compared} object pixels");
        }
    }
}
