//! A `--lut light` bake: the light-space tau table built at run time against the full LUT, its
//! CPU twin, the fallback count, and what rebuilds it.

use crate::common;

use std::path::Path;
use std::sync::Arc;

use vnm_render::tables::{build, tau_table};
use vnm_render::{cpu, Lookup, Method, Processor, RenderSettings, TableBuildMode};

const RES: u32 = 14;
const SIZE: u32 = 64;
const LIGHT_MAP: u32 = 256;

fn bake(lut: vnm_bake::LutMode) -> Arc<vnm_bake::Bake> {
    let scene = vnm_bake::scenes::cube_cavity(true)
        .validate(Path::new("cube_cavity"))
        .expect("valid scene");
    let options = vnm_bake::BakeOptions {
        lut,
        ..common::options(RES)
    };
    common::bake_once::bake_once(&scene, &options)
}

/// How many quantization steps each entry of `a` is from the same entry of `b`.
fn entry_steps(a: &[u16], b: &[u16]) -> Vec<i32> {
    assert_eq!(a.len(), b.len(), "tables of different sizes");
    a.iter()
        .zip(b)
        .map(|(a, b)| (i32::from(*a) - i32::from(*b)).abs())
        .collect()
}

/// The table a fresh CPU pair tracer builds from `frame`'s light map (no table before it).
fn fresh_cpu_table(bake: &vnm_bake::Bake, frame: &vnm_render::FrameData) -> tau_table::TauTable {
    let tracer = vnm_bake::PairTracer::new(bake).unwrap();
    let inputs = tau_table::TableInputs::of(&frame.params, tau_table::DEFAULT_MARGIN_VOXELS);
    build::build_table(
        bake,
        (&tracer, None),
        None,
        &frame.light_vnm,
        &inputs,
        u64::MAX,
    )
    .unwrap()
}

fn settings(bake: &vnm_bake::Bake, lookup: Lookup) -> RenderSettings {
    let mut s = common::settings(bake, SIZE, LIGHT_MAP);
    s.method = Method::Vnm;
    s.lookup = lookup;
    s
}

/// The light bake renders the full LUT's picture: the table's entries are the LUT's (the same
/// tracer and quantization, endpoints read back as f32), no tap falls back on a normal frame,
/// and the CPU twin reading the same table matches the GPU.
#[test]
fn light_bake_matches_the_full_lut_and_its_twin() {
    let (full, light) = (
        bake(vnm_bake::LutMode::Full),
        bake(vnm_bake::LutMode::Light),
    );
    assert_eq!(light.lut.mode(), vnm_bake::LutMode::Light);
    assert_eq!(light.surface_voxels, full.surface_voxels);
    let (Some(mut rf), Some(mut rl), Some(mut rl_cpu)) = (
        common::renderer(&full),
        common::renderer(&light),
        common::renderer(&light),
    ) else {
        return;
    };
    // Whatever the adapter's default: one renderer traces on the GPU, the other on the CPU.
    rl.set_table_trace(Processor::Gpu);
    rl_cpu.set_table_trace(Processor::Cpu);
    for lookup in [Lookup::Smooth, Lookup::Nearest] {
        let expected = common::render(&mut rf, &settings(&full, lookup));
        let frame = common::render(&mut rl, &settings(&light, lookup));
        let (mean, p99, n) = common::relative_error(&frame.radiance, &expected.radiance);
        eprintln!("light vs full ({lookup}): {n} px, mean rel err {mean:.2e}, p99 {p99:.2e}");
        // Entries may differ by one quantization step (2.8e-6 of the diagonal) where an f32
        // endpoint moves a crossing: far below the 1e-4 asked.
        assert!(
            n > 1000 && mean < 1e-4 && p99 < 1e-3,
            "{lookup}: {mean} {p99} {n}"
        );
        assert_eq!(
            rl.tau_fallbacks().unwrap(),
            0,
            "{lookup}: a normal frame falls back"
        );
        assert_eq!(rf.tau_fallbacks().unwrap(), 0);
        let table = rl.tau_table().expect("a light bake's table");
        assert!(table.pair_count() > 0);
        // The cube is closed: the GPU tracer traced the table. The CPU pair tracer, given the
        // same light map, finds the same pairs and entries within two steps (f32 crossings).
        assert!(rl.tau_table_on_gpu());
        let on_cpu = fresh_cpu_table(&light, &frame);
        assert_eq!((&on_cpu.offsets, &on_cpu.ids), (&table.offsets, &table.ids));
        // A renderer told to trace on the CPU builds exactly the CPU's table.
        let cpu_frame = common::render(&mut rl_cpu, &settings(&light, lookup));
        assert!(!rl_cpu.tau_table_on_gpu());
        let cpu_table = rl_cpu.tau_table().expect("a light bake's table");
        assert_eq!(cpu_frame.light_vnm, frame.light_vnm);
        assert_eq!(
            (&cpu_table.offsets, &cpu_table.ids, &cpu_table.entries),
            (&on_cpu.offsets, &on_cpu.ids, &on_cpu.entries)
        );
        let steps = entry_steps(&on_cpu.entries, &table.entries);
        let off = steps.iter().filter(|d| **d > 0).count();
        eprintln!("GPU vs CPU table: {off} of {} entries differ", steps.len());
        assert!(
            steps.iter().all(|d| *d <= 2) && off * 100 <= steps.len(),
            "{off}"
        );
        let (twin, twin_fallbacks) = cpu::gather_twin_with_table(&light, &frame, Some(table));
        let twin: Vec<_> = twin.into_iter().map(|p| p.radiance).collect();
        let (mean, p99, n) = common::relative_error(&frame.radiance, &twin);
        eprintln!("light GPU vs twin ({lookup}): {n} px, mean {mean:.2e}, p99 {p99:.2e}");
        assert!(
            n > 1000 && mean < 1e-3 && p99 < 1e-2,
            "{lookup}: {mean} {p99}"
        );
        assert_eq!(twin_fallbacks, 0);
    }
    // The table is far smaller than the LUT it replaces.
    let table_bytes = rl.tau_table().unwrap().byte_len();
    assert!(table_bytes < full.lut.byte_len() as u64, "{table_bytes}");
}

/// Rows cut to the kernel radius (no margin) miss pairs the smooth stencil reads: those taps
/// are counted, take the ray-march's tau, and the CPU twin counts the same.
#[test]
fn missing_pairs_fall_back_and_are_counted() {
    let light = bake(vnm_bake::LutMode::Light);
    let Some(mut r) = common::renderer(&light) else {
        return;
    };
    r.set_tau_table_margin(0.0);
    let mut s = settings(&light, Lookup::Smooth);
    s.radius *= 0.5;
    let frame = common::render(&mut r, &s);
    let gpu = r.tau_fallbacks().unwrap();
    let (twin, twin_fallbacks) = cpu::gather_twin_with_table(&light, &frame, r.tau_table());
    eprintln!("fallbacks: GPU {gpu}, twin {twin_fallbacks}");
    assert!(gpu > 0, "the crafted table should miss pairs");
    // Rounding may move a tap across a texel edge on one side only: within 1 %.
    let diff = (gpu as f64 - twin_fallbacks as f64).abs();
    assert!(
        diff <= 0.01 * gpu as f64 + 2.0,
        "GPU {gpu} vs twin {twin_fallbacks}"
    );
    let twin: Vec<_> = twin.into_iter().map(|p| p.radiance).collect();
    let (mean, p99, _) = common::relative_error(&frame.radiance, &twin);
    assert!(mean < 1e-3 && p99 < 1e-2, "{mean} {p99}");
    assert!(frame.radiance.iter().flatten().all(|v| v.is_finite()));
}

/// The table follows the light, the light-map size and the kernel radius, and nothing else.
#[test]
fn only_light_map_and_kernel_changes_rebuild_the_table() {
    let light = bake(vnm_bake::LutMode::Light);
    let Some(mut r) = common::renderer(&light) else {
        return;
    };
    let base = settings(&light, Lookup::Smooth);
    let rebuilt = |r: &mut vnm_render::Renderer, s: &RenderSettings| {
        r.render(s).expect("render").tau_table_build.is_some()
    };
    assert!(rebuilt(&mut r, &base), "the first frame builds the table");
    assert!(!rebuilt(&mut r, &base));
    let mut s = base.clone();
    s.sigma_t = s.sigma_t.iter().map(|v| v.map(|c| c * 2.0)).collect();
    assert!(!rebuilt(&mut r, &s), "sigma_t");
    s.ior = s.ior.iter().map(|v| v * 1.1).collect();
    assert!(!rebuilt(&mut r, &s), "ior");
    s.camera_dir = vnm_render::direction_from_az_el(80.0, 10.0);
    assert!(!rebuilt(&mut r, &s), "camera");
    s.lookup = Lookup::Nearest;
    assert!(!rebuilt(&mut r, &s), "lookup");
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(120.0, 40.0));
    assert!(rebuilt(&mut r, &s), "light direction");
    s.light_map = 128;
    assert!(rebuilt(&mut r, &s), "light-map size");
    s.radius *= 2.0;
    assert!(rebuilt(&mut r, &s), "kernel radius");
    assert!(!rebuilt(&mut r, &s));
    // A method without the LUT builds nothing; back to vnm with the same light, nothing either.
    s.method = Method::Raymarch;
    assert!(!rebuilt(&mut r, &s));
    s.method = Method::Vnm;
    assert!(!rebuilt(&mut r, &s));
}

/// Built on a worker thread (the viewer's mode), the table arrives a few frames late: frames
/// meanwhile use the latest table and the ray-march for the taps it lacks (counted), a
/// light that moves during a build starts the next build only when that one is in, and once in,
/// the frame is the synchronous renderer's bit for bit.
#[test]
fn an_asynchronous_table_arrives_late_and_then_matches() {
    let light = bake(vnm_bake::LutMode::Light);
    let (Some(mut sync), Some(mut r)) = (common::renderer(&light), common::renderer(&light)) else {
        return;
    };
    r.set_table_build(TableBuildMode::Background).unwrap();
    let base = settings(&light, Lookup::Smooth);
    let first = r.render(&base).unwrap();
    assert!(first.tau_table_build.is_none() && r.tau_table_building());
    assert!(r.tau_table().is_none());
    assert!(
        r.tau_fallbacks().unwrap() > 1000,
        "without a table every tap takes the ray-march"
    );
    assert!(r.wait_tau_table().unwrap().is_some());
    assert!(!r.tau_table_building());
    let expected = common::render(&mut sync, &base);
    let frame = common::render(&mut r, &base);
    assert_eq!(frame.radiance, expected.radiance);
    assert_eq!(r.tau_fallbacks().unwrap(), 0);

    // The light moves twice while the first of its builds runs.
    let mut moved = base.clone();
    moved.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(120.0, 40.0));
    let mut again = base.clone();
    again.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(140.0, 30.0));
    assert!(r.render(&moved).unwrap().tau_table_build.is_none());
    assert!(r.tau_table_building());
    let during = common::render(&mut r, &again);
    assert!(r.tau_table_building(), "one build at a time");
    assert!(during.radiance.iter().flatten().all(|v| v.is_finite()));
    // Unless the build for `moved` was already in when `again` rendered (then that frame
    // started the one for `again`), the next frame starts the build for `again`.
    assert!(r.wait_tau_table().unwrap().is_some());
    r.render(&again).unwrap();
    r.set_table_build(TableBuildMode::InFrame).unwrap();
    assert!(
        !r.tau_table_building(),
        "turning it off waits for the build"
    );
    let expected = common::render(&mut sync, &again);
    let frame = common::render(&mut r, &again);
    assert_eq!(frame.radiance, expected.radiance);
    assert_eq!(r.tau_fallbacks().unwrap(), 0);
}

/// The Stanford bunny (open at its base): the table of a light bake is traced on the GPU, open
/// mesh included (on the CPU's winding lattices; the pairs it cannot decide as the CPU does go
/// to the CPU), and equals the table the CPU pair tracer builds from the same light map: the
/// same pairs, every entry within one quantization step.
#[test]
fn the_bunnys_table_traced_on_the_gpu_equals_the_cpus() {
    let options = vnm_bake::BakeOptions {
        lut: vnm_bake::LutMode::Light,
        ..common::options(16)
    };
    let light = common::bake_bundled("bunny_in_resin/stanford-bunny.obj", &options);
    let Some(mut r) = common::renderer(&light) else {
        return;
    };
    r.set_table_trace(Processor::Gpu);
    let frame = common::render(&mut r, &settings(&light, Lookup::Smooth));
    assert!(
        r.tau_table_on_gpu(),
        "the bunny's table should be traced on the GPU"
    );
    let table = r.tau_table().expect("a light bake's table");
    let on_cpu = fresh_cpu_table(&light, &frame);
    assert_eq!((&on_cpu.offsets, &on_cpu.ids), (&table.offsets, &table.ids));
    assert!(table.pair_count() > 1000, "{}", table.pair_count());
    let steps = entry_steps(&on_cpu.entries, &table.entries);
    let off = steps.iter().filter(|d| **d > 0).count();
    eprintln!(
        "bunny: GPU vs CPU table: {off} of {} entries differ, by at most {} steps",
        steps.len(),
        steps.iter().max().unwrap()
    );
    // f32 crossings move an entry across a rounding boundary now and then (2.8e-6 of the
    // diagonal in the cube test's words): never by more than a step.
    assert!(
        steps.iter().all(|d| *d <= 1) && off * 100 <= steps.len(),
        "{off}"
    );
}

/// A moved light's table, traced on the CPU, copies the pairs the table before it holds and the
/// pairs whose reverse it holds instead of tracing them (`tables::reuse`), and equals the table
/// built from scratch for that light entry for entry.
#[test]
fn a_moved_lights_table_carries_pairs_over_and_equals_a_fresh_one() {
    let light = bake(vnm_bake::LutMode::Light);
    let Some(mut r) = common::renderer(&light) else {
        return;
    };
    r.set_table_trace(Processor::Cpu);
    let mut s = settings(&light, Lookup::Smooth);
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(30.0, 45.0));
    common::render(&mut r, &s);
    let first = r.tau_table().expect("a light bake's table").clone();
    assert_eq!(first.build.carried_pairs, 0, "nothing to carry over yet");
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(42.0, 45.0));
    let frame = common::render(&mut r, &s);
    let moved = r.tau_table().expect("a light bake's table");
    let fresh = fresh_cpu_table(&light, &frame);
    let b = &moved.build;
    eprintln!(
        "moved light: {} pairs, {} carried over, {} mirrored (fresh: {} mirrored)",
        moved.pair_count(),
        b.carried_pairs,
        b.mirrored_pairs,
        fresh.build.mirrored_pairs
    );
    assert_ne!(moved.ids, first.ids, "the light moved: other pairs");
    assert!(b.carried_pairs > 0 && b.carried_pairs < moved.pair_count());
    assert!(fresh.build.mirrored_pairs > 0);
    assert_eq!(
        (&moved.offsets, &moved.ids, &moved.entries),
        (&fresh.offsets, &fresh.ids, &fresh.entries)
    );
}
