//! `vnm bench`: speed against error. The sweep ([`plan`]) around each scene's baseline, its
//! measurement on the headless adapter ([`measure`], errors by [`metrics`]) into rows
//! ([`results`]), and its outputs: results.csv and results.md ([`report`]) and PNG charts
//! ([`charts`]). `vnm bench bake` is [`bake_speed`]; `vnm bench lut` (full against light bakes
//! over resolution) is [`lut_sweep`]; `vnm bench shading` (what the surface terms cost next to
//! the gather) is [`shading_cost`]; `vnm bench mitsuba` (the see-through term against Mitsuba 3)
//! is [`mitsuba`]; `vnm bench objects` (frame cost against the number of translucent objects)
//! is [`object_count`].

pub(crate) mod bake_speed;
mod charts;
pub(crate) mod lut_sweep;
mod measure;
mod metrics;
pub(crate) mod mitsuba;
pub(crate) mod object_count;
pub(crate) mod plan;
mod report;
mod results;
pub(crate) mod shading_cost;

use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

pub(crate) use plan::Axes;
pub(crate) use results::MeasureConfig;

/// A sweep to run.
#[derive(Clone, Debug)]
pub(crate) struct Sweep {
    /// Scenes and their baseline resolutions.
    pub(crate) scenes: Vec<(PathBuf, u32)>,
    /// Axis values.
    pub(crate) axes: Axes,
    /// How to measure.
    pub(crate) config: MeasureConfig,
    /// Output directory.
    pub(crate) out: PathBuf,
    /// The command line, recorded in results.md.
    pub(crate) command: String,
}

/// Runs `sweep` and writes results.csv, results.md and the charts into its output directory.
pub(crate) fn run_sweep(sweep: &Sweep) -> anyhow::Result<()> {
    std::fs::create_dir_all(&sweep.out)
        .with_context(|| format!("creating {}", sweep.out.display()))?;
    for (path, _) in &sweep.scenes {
        anyhow::ensure!(path.is_file(), "scene {} does not exist", path.display());
    }
    let (gpu, machine) = report::bench_device()?;
    let plans: Vec<(PathBuf, u32, Vec<plan::Point>)> = sweep
        .scenes
        .iter()
        .map(|(p, r)| (p.clone(), *r, plan::scene_points(&sweep.axes, *r)))
        .collect();
    let total: usize = plans.iter().map(|p| p.2.len() + 1).sum();
    let progress = ProgressBar::new(total as u64);
    progress.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {wide_msg}")
            .context("progress bar template")?
            .progress_chars("=> "),
    );
    let mut results = Vec::new();
    for (path, res, points) in &plans {
        let r = measure::measure_scene(&gpu, path, *res, points, &sweep.config, &progress)?;
        let line = format!(
            "{}: {} points, reference {:.1} s",
            r.name,
            r.rows.len(),
            r.reference_s
        );
        if progress.is_hidden() {
            eprintln!("{line}");
        } else {
            progress.println(line);
        }
        results.push(r);
    }
    progress.finish_with_message("done");
    let csv = report::csv(&results, &sweep.config, &machine);
    let md = report::markdown(&results, &sweep.config, &machine, &sweep.command);
    let csv_path = sweep.out.join("results.csv");
    let md_path = sweep.out.join("results.md");
    std::fs::write(&csv_path, csv).with_context(|| format!("writing {}", csv_path.display()))?;
    std::fs::write(&md_path, &md).with_context(|| format!("writing {}", md_path.display()))?;
    let charts = charts::write_all(&results, &sweep.out)?;
    println!("{md}");
    eprintln!("wrote {} and {}", csv_path.display(), md_path.display());
    for c in charts {
        eprintln!("wrote {}", c.display());
    }
    Ok(())
}
