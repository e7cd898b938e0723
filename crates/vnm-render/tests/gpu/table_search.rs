//! The light-space table's pair search on the GPU (crates/vnm-render/src/tables/gpu_search.rs)
//! against its CPU twin `candidate_rows`, bit for bit: the bundled cube and bottle, a light,
//! light-map size and radius that overflow the rows' bound (those rows go to the CPU), and the
//! renderer's table built through the GPU path against the one built from the read-back light
//! map.

use crate::common;

use std::sync::Arc;

use vnm_render::tables::{build, cpu_search, tau_table};
use vnm_render::{Method, Processor, RenderSettings, Renderer, TableBuildMode};

const SIZE: u32 = 48;

fn light_bake(name: &str, res: u32) -> Arc<vnm_bake::Bake> {
    let options = vnm_bake::BakeOptions {
        lut: vnm_bake::LutMode::Light,
        ..common::options(res)
    };
    common::bake_bundled(name, &options)
}

fn settings(bake: &vnm_bake::Bake, light_map: u32) -> RenderSettings {
    let mut s = common::settings(bake, SIZE, light_map);
    s.method = Method::Vnm;
    s
}

/// Renders `s` and compares the GPU search of its light map, with at most `bound` distinct ids
/// a row on the GPU, against `candidate_rows` of the read-back light map: equal bit for bit.
/// Returns (rows, pairs, rows the CPU did).
fn search_matches(r: &mut Renderer, s: &RenderSettings, bound: u32) -> (usize, usize, usize) {
    let frame = common::render(r, s);
    let bake = r.bake().clone();
    let inputs = tau_table::TableInputs::of(&frame.params, tau_table::DEFAULT_MARGIN_VOXELS);
    let (offsets, ids) =
        cpu_search::candidate_rows(&bake, &frame.light_vnm, &inputs).expect("CPU search");
    let texture = r.light_vnm_texture().expect("a light map");
    let (gpu_offsets, gpu_ids, flagged) =
        build::gpu_candidate_rows((r.device(), r.queue()), &bake, texture, &inputs, bound)
            .expect("GPU search");
    assert_eq!(gpu_offsets, offsets, "offsets (bound {bound})");
    assert_eq!(gpu_ids, ids, "ids (bound {bound})");
    (offsets.len() - 1, ids.len(), flagged)
}

/// The cube and the bottle at the default bound (no row overflows it), then the cube with a
/// wide kernel on a fine light map from another side and a bound of 64 ids a row: many rows go
/// to the CPU, the others stay on the GPU, and the result is still the twin's.
#[test]
fn gpu_search_equals_candidate_rows() {
    let cube = light_bake("cube_cavity.glb", 20);
    let bottle = light_bake("bottle_wine.glb", 24);
    let (Some(mut rc), Some(mut rb)) = (common::renderer(&cube), common::renderer(&bottle)) else {
        return;
    };
    let bound = vnm_render::model::gpu_data::TABLE_ROW_IDS;
    for (name, r, bake) in [("cube", &mut rc, &cube), ("bottle", &mut rb, &bottle)] {
        let (rows, pairs, flagged) = search_matches(r, &settings(bake, 256), bound);
        eprintln!("{name}: {rows} rows, {pairs} pairs, {flagged} rows on the CPU");
        assert!(rows > 100 && pairs > 10 * rows, "{name}: {rows} {pairs}");
        assert_eq!(flagged, 0, "{name}: no row overflows {bound} ids");
    }
    // A fine light map: footprints of ~30 k texels a row, past what one invocation may loop
    // over on llvmpipe (65535 iterations of a loop), shared by the row's workgroup.
    let (rows, pairs, flagged) = search_matches(&mut rc, &settings(&cube, 1024), bound);
    eprintln!("cube at 1024: {rows} rows, {pairs} pairs, {flagged} rows on the CPU");
    assert_eq!(flagged, 0);
    let mut s = settings(&cube, 384);
    s.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(150.0, -25.0));
    s.radius *= 1.5;
    let (rows, pairs, flagged) = search_matches(&mut rc, &s, 64);
    eprintln!("cube, bound 64: {rows} rows, {pairs} pairs, {flagged} rows on the CPU");
    assert!(
        flagged > rows / 4 && flagged < rows,
        "both paths taken: {flagged} of {rows}"
    );
    // A bound of one id: every row with two or more ids goes to the CPU.
    let (_, _, all) = search_matches(&mut rc, &s, 1);
    assert!(all >= flagged, "{all} {flagged}");
}

/// The renderer builds its table through the GPU search (and, for the closed cube, the GPU
/// tracer fed on the GPU): the same table, entry for entry, as `build_table` from the read-back
/// light map with the same tracer, and as the renderer with the CPU search.
#[test]
fn the_gpu_built_table_equals_the_read_back_one() {
    let cube = light_bake("cube_cavity.glb", 20);
    let bottle = light_bake("bottle_wine.glb", 24);
    for (name, bake) in [("cube", &cube), ("bottle", &bottle)] {
        let (Some(mut r), Some(mut cpu)) = (common::renderer(bake), common::renderer(bake)) else {
            return;
        };
        // Forced both ways (the default follows the adapter); both trace on the GPU where it
        // supports the scene, so that the GPU search's pairs go to the GPU tracer directly.
        r.set_table_search(Processor::Gpu);
        cpu.set_table_search(Processor::Cpu);
        r.set_table_trace(Processor::Gpu);
        cpu.set_table_trace(Processor::Gpu);
        let s = settings(bake, 256);
        let frame = common::render(&mut r, &s);
        common::render(&mut cpu, &s);
        let table = r.tau_table().expect("a light bake's table");
        let read_back = cpu.tau_table().expect("a light bake's table");
        assert!(table.build.gpu_search && !read_back.build.gpu_search);
        assert_eq!(table.build.gpu_trace, read_back.build.gpu_trace, "{name}");
        assert_eq!(table.build.flagged_rows, 0, "{name}");
        let inputs = tau_table::TableInputs::of(&frame.params, tau_table::DEFAULT_MARGIN_VOXELS);
        let tracer = vnm_bake::PairTracer::new(bake).unwrap();
        let gpu_tracer = vnm_render::GpuPairTracer::new(r.device(), r.queue(), bake).unwrap();
        let gpu = gpu_tracer
            .supports_scene()
            .then_some((&gpu_tracer, r.queue()));
        assert_eq!(gpu.is_some(), table.build.gpu_trace, "{name}");
        let expected = build::build_table(
            bake,
            (&tracer, None),
            gpu,
            &frame.light_vnm,
            &inputs,
            u64::MAX,
        )
        .unwrap();
        eprintln!(
            "{name}: {} pairs, traced on the {}",
            table.pair_count(),
            if table.build.gpu_trace { "GPU" } else { "CPU" }
        );
        for (what, t) in [("build_table", &expected), ("CPU search", read_back)] {
            assert_eq!(t.offsets, table.offsets, "{name} vs {what}");
            assert_eq!(t.ids, table.ids, "{name} vs {what}");
            assert_eq!(t.entries, table.entries, "{name} vs {what}");
            assert_eq!((t.channels, t.scale), (table.channels, table.scale));
        }
    }
}

/// A table over the device's budget is refused by the GPU search with `build_table`'s message
/// (naming the settings to lower), before any pair is traced.
#[test]
fn an_oversized_table_is_refused_by_the_gpu_search() {
    let cube = light_bake("cube_cavity.glb", 20);
    let Some(mut r) = common::renderer(&cube) else {
        return;
    };
    let s = settings(&cube, 128);
    let frame = common::render(&mut r, &s);
    let inputs = tau_table::TableInputs::of(&frame.params, tau_table::DEFAULT_MARGIN_VOXELS);
    let tracer = vnm_bake::PairTracer::new(&cube).unwrap();
    let search = vnm_render::tables::gpu_search::TableSearch::new(
        r.device(),
        &(0..tracer.surface_count() as u32)
            .map(|i| tracer.segment(i, i).0.as_vec3())
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let texture = r.light_vnm_texture().unwrap();
    let expected = build::build_table(
        &cube,
        (&tracer, None),
        None,
        &frame.light_vnm,
        &inputs,
        1024,
    )
    .expect_err("refused on the CPU")
    .to_string();
    let gpu = build::build_table_on_gpu(
        &cube,
        (&tracer, None),
        &search,
        None,
        (r.device(), r.queue()),
        texture,
        &inputs,
        1024,
    )
    .expect_err("refused on the GPU")
    .to_string();
    assert_eq!(gpu, expected);
    assert!(
        gpu.contains("try a smaller light map or a smaller kernel radius"),
        "{gpu}"
    );
}

/// The search's integer f32 sum (what keeps the footprint test free of fma contraction) is the
/// CPU's f32 addition bit for bit: squares of texel distances, ties of round-to-nearest-even,
/// carries into the next exponent, far-apart exponents, subnormals and zeros.
#[test]
fn the_search_sum_is_f32_addition() {
    let Some(d) = common::device() else {
        return;
    };
    let mut pairs = vec![
        (0.0f32, 0.0f32),
        (0.0, 1.5),
        (1.0, f32::EPSILON / 2.0),
        (1.0, f32::EPSILON / 2.0 + f32::EPSILON / 4.0),
        (1.0 + f32::EPSILON, f32::EPSILON / 2.0),
        (1.0, 1.0),
        (f32::from_bits(0x3fff_ffff), f32::from_bits(0x3fff_ffff)),
        (1.0e-40, 1.0e-40),
        (f32::from_bits(0x007f_ffff), f32::from_bits(0x0000_0001)),
        (3.0e38, 3.0e38),
        (1.0e20, 1.0),
        (100.0, 0.01),
    ];
    // A fixed xorshift stream: texel-like squares and arbitrary bit patterns.
    let mut x = 0x9e37_79b9_u32;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x
    };
    for _ in 0..20_000 {
        let (a, b) = (
            next() as f32 / u32::MAX as f32,
            next() as f32 / u32::MAX as f32,
        );
        let (a, b) = (a * 40.0, b * 40.0);
        pairs.push((a * a, b * b));
        let bits = |w: u32| f32::from_bits(w & 0x7f7f_ffff);
        pairs.push((bits(next()), bits(next())));
        let e = next() & 0x0fff_ffff;
        pairs.push((
            bits(0x3f00_0000 + e),
            bits(0x3f00_0000 + (e ^ (next() & 0xff))),
        ));
    }
    let gpu =
        vnm_render::tables::gpu_search::check_add_positive(&d.device, &d.queue, &pairs).unwrap();
    let wrong: Vec<_> = pairs
        .iter()
        .zip(&gpu)
        .filter(|((a, b), g)| (a + b).to_bits() != **g)
        .take(5)
        .collect();
    assert!(wrong.is_empty(), "{wrong:?}");
}

/// Built on a worker thread, the GPU search reads its own copy of the light map: a frame with
/// another light that redraws the light map while the build runs does not change the table,
/// which equals the synchronous renderer's for the light it was started for.
#[test]
fn an_asynchronous_gpu_search_reads_its_own_light_map() {
    let cube = light_bake("cube_cavity.glb", 20);
    let (Some(mut r), Some(mut sync)) = (common::renderer(&cube), common::renderer(&cube)) else {
        return;
    };
    r.set_table_search(Processor::Gpu);
    sync.set_table_search(Processor::Gpu);
    r.set_table_build(TableBuildMode::Background).unwrap();
    let base = settings(&cube, 256);
    let mut moved = base.clone();
    moved.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(120.0, 40.0));
    r.render(&base).unwrap();
    assert!(r.tau_table_building());
    // This frame redraws the light map for another light, normally while the first build
    // (which also builds the tracers) runs; if that build was already in, the frame installs
    // it and starts the build for `moved` instead.
    let second = r.render(&moved).unwrap();
    let built_for = if second.tau_table_build.is_none() {
        &base
    } else {
        eprintln!("the first build was in before the light map was redrawn");
        &moved
    };
    assert!(r.wait_tau_table().unwrap().is_some());
    let table = r.tau_table().expect("a table").clone();
    sync.render(built_for).unwrap();
    let expected = sync.tau_table().unwrap();
    assert!(table.build.gpu_search);
    assert!(table.offsets == expected.offsets, "offsets differ");
    assert!(table.ids == expected.ids, "ids differ");
    assert!(table.entries == expected.entries, "entries differ");
}
