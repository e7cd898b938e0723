//! `trace`: every gather tap's tau traced exactly through the meshes each frame. Against the
//! straight chord where it is exact (a convex homogeneous cube: `tsm`'s tau), below it where a
//! cavity takes length away, and against the reference.

use vnm_render::{cpu, Method};

use crate::common;

/// The centre taps' tau (rgb, alpha 1 where it hit) of a frame of `method`.
fn centre_taus(
    r: &mut vnm_render::Renderer,
    s: &vnm_render::RenderSettings,
    method: Method,
) -> Vec<[f32; 4]> {
    let s = vnm_render::RenderSettings {
        method,
        ..s.clone()
    };
    common::render(r, &s).centre_tau
}

#[test]
fn traced_taps_are_the_chord_in_a_convex_medium_and_shorter_past_a_cavity() {
    for cavity in [false, true] {
        let bake = common::bake(vnm_bake::scenes::cube_cavity(cavity), 12);
        let Some(mut r) = common::renderer(&bake) else {
            return;
        };
        let mut s = common::settings(&bake, 64, 256);
        s.taps = 5;
        let traced = centre_taus(&mut r, &s, Method::Trace);
        let straight = centre_taus(&mut r, &s, Method::Tsm);
        let (mut compared, mut worst, mut shorter) = (0, 0.0f32, 0);
        // Red sigma_t 2 over a voxel: the scale of a chord's tau.
        let voxel_tau = 2.0 * bake.grid.voxel_size as f32;
        for (t, c) in traced.iter().zip(&straight) {
            if t[3] < 0.5 || c[3] < 0.5 {
                continue;
            }
            compared += 1;
            // In voxels of path.
            let off = (t[0] - c[0]) / voxel_tau;
            if cavity {
                // Never longer than the chord (each path end moves 1e-4 voxel in).
                assert!(off < 3e-4, "traced {} against the chord's {}", t[0], c[0]);
                shorter += usize::from(off < -0.5);
            } else {
                worst = worst.max(off.abs());
            }
        }
        eprintln!(
            "cavity {cavity}: {compared} pixels, worst {worst:.2e} voxels, {shorter} shorter"
        );
        assert!(compared > 1000, "{compared}");
        if cavity {
            assert!(shorter > 100, "only {shorter} paths cross the cavity");
        } else {
            // Both the straight distance but for the ends, each moved 1e-4 voxel in.
            assert!(worst < 3e-4, "traced against the chord: {worst:.2e} voxels");
        }
    }
}

#[test]
fn trace_matches_its_twin_and_the_reference() {
    let bake = common::bake(vnm_bake::scenes::cube_cavity(true), 12);
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut s = common::settings(&bake, 64, 256);
    s.method = Method::Trace;
    s.reflect = false;
    let frame = common::render(&mut r, &s);
    assert_eq!(frame.traced_tau.len(), 64 * 64 * s.taps as usize);
    let twin = cpu::gather_twin(&bake, &frame);
    let (mean, p99, n) = common::relative_error(&frame.radiance, &twin);
    eprintln!("trace against its twin: {mean:.2e} mean, {p99:.2e} p99 over {n} pixels");
    assert!(mean < 1e-5 && p99 < 1e-4, "{mean:.2e} / {p99:.2e}");
    let reference = cpu::reference(&bake, &s, 256).expect("reference");
    let (trace_mean, _, _) = common::relative_error(&frame.radiance, &reference);
    s.method = Method::Tsm;
    let tsm = common::render(&mut r, &s);
    let (tsm_mean, _, _) = common::relative_error(&tsm.radiance, &reference);
    eprintln!("against the reference: trace {trace_mean:.2e}, tsm {tsm_mean:.2e}");
    // Only the kernel's quadrature is left: a tenth of tsm's error through the cavity, or less.
    assert!(
        trace_mean < 0.1 * tsm_mean,
        "trace {trace_mean:.2e}, tsm {tsm_mean:.2e}"
    );
    s.method = Method::Trace;
    s.extra_lights = vec![(s.light, s.irradiance)];
    assert!(r.render(&s).is_err(), "trace takes one light");
}
