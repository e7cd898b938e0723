//! The light cell table of `Lookup::Cells` on the bottle: its CPU twin, its error against the
//! CPU reference next to the smooth lookup's, and what rebuilds it.

use crate::common;

use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::{Vec3, Vec4Swizzles};
use vnm_render::{cpu, Lookup, RenderSettings};

const RES: u32 = 30;
const SIZE: u32 = 64;
const LIGHT_MAP: u32 = 512;

fn bottle() -> Arc<vnm_bake::Bake> {
    common::bake_bundled("bottle_wine.glb", &common::options(RES))
}

fn settings(bake: &vnm_bake::Bake, lookup: Lookup) -> RenderSettings {
    let mut s = common::settings(bake, SIZE, LIGHT_MAP);
    s.lookup = lookup;
    s
}

/// The GPU and the twin read the same table alike (the twins' usual tolerance); the table places
/// most of the pixels lit through the bottle (the test would pass vacuously otherwise), and the
/// picture is not the smooth lookup's.
#[test]
fn cells_match_their_twin_and_place_the_back_lit_pixels() {
    let bake = bottle();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let frame = common::render(&mut r, &settings(&bake, Lookup::Cells));
    let table = r.cell_table().expect("a cells frame builds the table");
    common::assert_cells_match_twin(&bake, &frame, table, "cells");

    let voxel = bake.grid.voxel_size as f32;
    let light_from_world = frame.params.frame.light_from_world;
    let (mut covered, mut placed) = (0usize, 0usize);
    for pos in &frame.camera_position {
        if pos[3] <= 0.5 {
            continue;
        }
        covered += 1;
        let x_out = Vec3::from_slice(&pos[..3]);
        let p = (light_from_world * x_out.extend(1.0)).xy();
        placed += table.pixel(p, x_out, voxel).is_some() as usize;
    }
    eprintln!("cells place {placed} of {covered} covered pixels");
    // The default view sees the bottle from the side away from the light: most of it.
    assert!(placed * 2 > covered, "{placed} of {covered}");

    let smooth = common::render(&mut r, &settings(&bake, Lookup::Smooth)).radiance;
    let (differ, _, _) = common::relative_error(&frame.radiance, &smooth);
    assert!(differ > 1e-3, "cells and smooth agree to {differ}");
}

/// Against the CPU reference (256 taps) on the bottle, the cell table's picture is closer than
/// the smooth lookup's: the wine's edge inside the kernel is placed to a quarter voxel at both
/// path ends instead of a voxel's endpoint (at 256² and 60³: 1.47 % against 3.37 % rel RMSE,
/// docs/PERFORMANCE.md). Bound: at most 80 % of the smooth lookup's mean relative error.
#[test]
fn cells_beat_the_smooth_lookup_against_the_reference() {
    let bake = bottle();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let reference =
        cpu::reference(&bake, &settings(&bake, Lookup::Smooth), 256).expect("reference");
    let mut error = |lookup| {
        let img = common::render(&mut r, &settings(&bake, lookup)).radiance;
        let (mean, p99, n) = common::relative_error(&img, &reference);
        eprintln!("bottle {RES}³ {lookup} vs reference: {n} px, mean {mean:.4}, p99 {p99:.4}");
        mean
    };
    let (smooth, cells) = (error(Lookup::Smooth), error(Lookup::Cells));
    assert!(cells < 0.8 * smooth, "cells {cells} vs smooth {smooth}");
}

/// The table follows the light and the kernel radius; sigma_t (a slider) and the camera leave
/// it as it is.
#[test]
fn only_the_light_and_the_radius_rebuild_the_cells() {
    let bake = bottle();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let base = settings(&bake, Lookup::Cells);
    let rebuilt = |r: &mut vnm_render::Renderer, s: &RenderSettings| {
        r.render(s).expect("render").cell_table_build.is_some()
    };
    assert!(
        rebuilt(&mut r, &base),
        "the first cells frame builds the table"
    );
    assert!(!rebuilt(&mut r, &base));
    let mut s = base.clone();
    s.sigma_t[0] = [1.0, 2.0, 3.0];
    s.camera_dir = Vec3::new(0.3, 0.2, 1.0).normalize();
    assert!(
        !rebuilt(&mut r, &s),
        "sigma_t and the camera keep the table"
    );
    let mut s = base.clone();
    s.light = vnm_render::Light::Directional(Vec3::new(-0.4, 0.5, -1.0).normalize());
    assert!(rebuilt(&mut r, &s), "a new light rebuilds it");
    let mut s = base.clone();
    s.radius *= 1.5;
    assert!(rebuilt(&mut r, &s), "a new radius rebuilds it");
    // The smooth lookup neither builds nor needs it.
    assert!(!rebuilt(&mut r, &settings(&bake, Lookup::Smooth)));
}

/// Two renderers of `bake`: one building its tables within the frame, one on worker threads
/// (the viewer's mode); `None` without an adapter.
fn synchronous_and_background(
    bake: &vnm_bake::Bake,
) -> Option<(vnm_render::Renderer, vnm_render::Renderer)> {
    let (sync, mut r) = (common::renderer(bake)?, common::renderer(bake)?);
    r.set_table_build(vnm_render::TableBuildMode::Background)
        .unwrap();
    Some((sync, r))
}

/// Built on a worker thread (the viewer's mode), the cell table arrives a few frames late:
/// frames meanwhile take the smooth lookup (bit for bit), and once it is in, the frame is the
/// synchronous renderer's bit for bit; a new light starts a new build, its frames smooth until
/// that one is in.
#[test]
fn a_background_cell_table_arrives_late_and_then_matches() {
    let bake = bottle();
    let Some((mut sync, mut r)) = synchronous_and_background(&bake) else {
        return;
    };
    let cells = settings(&bake, Lookup::Cells);
    let smooth = settings(&bake, Lookup::Smooth);
    // The first cells frame starts the build and takes the smooth lookup (a build that is
    // already done is only installed by the next frame).
    let first = common::render(&mut r, &cells);
    assert!(r.cell_table_building());
    assert_eq!(first.radiance, common::render(&mut sync, &smooth).radiance);
    assert!(r.wait_cell_table().unwrap().is_some());
    assert!(!r.cell_table_building() && r.cell_table().is_some());
    let frame = common::render(&mut r, &cells);
    assert_eq!(frame.radiance, common::render(&mut sync, &cells).radiance);

    let mut moved = cells.clone();
    moved.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(140.0, 35.0));
    let mut moved_smooth = moved.clone();
    moved_smooth.lookup = Lookup::Smooth;
    let during = common::render(&mut r, &moved);
    assert!(r.cell_table_building());
    assert_eq!(
        during.radiance,
        common::render(&mut sync, &moved_smooth).radiance
    );
    // A smooth frame installs a finished build too (nothing is left waiting for a cells frame).
    let started = Instant::now();
    while !r.table_job_finished() && started.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    common::render(&mut r, &moved_smooth);
    assert!(!r.table_job_finished() && !r.cell_table_building());
    // Turning the worker off (nothing to wait for now); the next cells frame uses the table.
    r.set_table_build(vnm_render::TableBuildMode::InFrame)
        .unwrap();
    assert!(!r.cell_table_building());
    let frame = common::render(&mut r, &moved);
    assert_eq!(frame.radiance, common::render(&mut sync, &moved).radiance);
}

/// A light that moves while its cell table is built on the worker stops that build and starts
/// the one for the new light: the table waited for is the new light's, and its frame is the
/// synchronous renderer's bit for bit (a finished build for the old light would leave the
/// frame on the smooth lookup).
#[test]
fn a_moved_light_stops_the_running_cell_build() {
    let bake = bottle();
    let Some((mut sync, mut r)) = synchronous_and_background(&bake) else {
        return;
    };
    let cells = settings(&bake, Lookup::Cells);
    common::render(&mut r, &cells);
    assert!(r.cell_table_building());
    let mut moved = cells.clone();
    moved.light = vnm_render::Light::Directional(vnm_render::direction_from_az_el(140.0, 35.0));
    common::render(&mut r, &moved);
    assert!(r.cell_table_building());
    assert!(r.wait_cell_table().unwrap().is_some());
    let frame = common::render(&mut r, &moved);
    assert_eq!(frame.radiance, common::render(&mut sync, &moved).radiance);
}

/// A cell table over its size limit (here a kernel of 30 voxels) is refused with the sizes and
/// the smooth lookup named as the remedy; with the fallback on (where the lookup is the CLI's
/// default, and in the viewer) the frame takes the smooth lookup instead, bit for bit, and says
/// so.
#[test]
fn a_cell_table_too_large_is_refused_or_falls_back_to_smooth() {
    let bake = bottle();
    let Some(mut r) = common::renderer(&bake) else {
        return;
    };
    let mut s = settings(&bake, Lookup::Cells);
    s.radius = 30.0 * bake.grid.voxel_size as f32;
    let err = r.render(&s).expect_err("the table is too large");
    assert!(
        matches!(&err, vnm_render::RenderError::TooLarge { remedies, .. }
            if remedies.contains(&vnm_render::Remedy::SmoothLookup)),
        "{err}"
    );
    r.set_cell_fallback(true);
    let frame = common::render(&mut r, &s);
    assert!(r.cells_refused());
    let mut smooth = s.clone();
    smooth.lookup = Lookup::Smooth;
    assert_eq!(frame.radiance, common::render(&mut r, &smooth).radiance);
}
