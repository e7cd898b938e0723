//! `vnm bench objects`: frame cost against object count. For each count N, N copies of the
//! bundled bottle's bake (one `Arc`, placed without re-baking on a square-ish grid in x/z) on
//! an opaque floor, one [`ObjectsRenderer`] through the default orbit camera framing them all,
//! every frame whole (no light map reused); the median frame and per-pass times, the pixels the
//! objects cover and the pixels their frames' windows hold. The per-pixel passes should follow
//! the pixels covered, not objects × screen; the per-object light-map passes grow with N by
//! design. Writes objects.md and objects.csv.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use glam::Vec3;
use vnm_bake::BakeOptions;
use vnm_render::{ObjectsRenderer, RenderSettings};

use super::metrics;
use super::report::Machine;

/// What `vnm bench objects` measures.
#[derive(Clone, Debug, clap::Args)]
pub(crate) struct ObjectsArgs {
    /// Object counts, 1 to `MAX_OBJECTS` (32; each a scene of that many bottles).
    #[arg(long, value_delimiter = ',', default_value = "1,4,16,32")]
    pub(crate) counts: Vec<usize>,
    /// Voxels along the bottle's longest axis. The default, 32, keeps 32 uploads of the bake
    /// in memory on a software adapter (each object uploads its own copy).
    #[arg(long, default_value_t = 32)]
    pub(crate) res: u32,
    /// Side of the square image, pixels.
    #[arg(long, default_value_t = 256)]
    pub(crate) size: u32,
    /// Light-map side, texels (each object has its own light maps).
    #[arg(long, default_value_t = 512)]
    pub(crate) light_map: u32,
    /// Timed frames per count (the median is reported), after one untimed.
    #[arg(long, default_value_t = 5)]
    pub(crate) frames: u32,
    /// Taps of the CPU reference each object's transmission term is measured against
    /// (`cpu::reference_objects`, the light through the other objects traced exactly); 0 skips
    /// it.
    #[arg(long, default_value_t = 128)]
    pub(crate) reference_taps: u32,
    /// Output directory for objects.md and objects.csv.
    #[arg(long, default_value = "bench-objects")]
    pub(crate) out: PathBuf,
}

/// The bundled scene the bench copies.
const BOTTLE: &str = "bottle_wine.glb";

/// Distance between neighbouring copies, in the bottle's bounding diameters.
const SPACING_DIAMETERS: f32 = 1.6;

/// The passes that run per object at the light map's (or shadow map's) size, whatever the
/// pixels the object covers; the others run over the object's frame (its window).
const LIGHT_MAP_PASSES: [&str; 6] = [
    "shadow",
    "light",
    "tap coverage",
    "light exit",
    "caster",
    "tint",
];

/// What the outputs say of the machine: the adapter and how passes were timed.
#[derive(Clone, Debug)]
struct Platform {
    /// The adapter's name, driver, backend and device type.
    label: String,
    /// The adapter's name alone.
    adapter: String,
    /// Its backend (Vulkan, GL, ...).
    backend: String,
    /// The CPU model and the cores available.
    cpu: String,
    /// How pass times are measured.
    clock: &'static str,
}

impl Platform {
    /// The platform of `machine`.
    fn of(machine: &Machine) -> Self {
        Self {
            label: machine.adapter_label(""),
            adapter: machine.adapter.name.clone(),
            backend: machine.backend(),
            cpu: format!("{} cores of {}", machine.cores, machine.cpu),
            clock: machine.clock(),
        }
    }
}

/// One measured object count.
#[derive(Clone, Debug, PartialEq)]
struct CountRow {
    /// Translucent objects in the scene.
    objects: usize,
    /// Pixels of the image showing a translucent object (AOV mask > 0.5).
    covered_px: u64,
    /// The objects showing on at least one pixel.
    seen: usize,
    /// Pixels of the objects' frames: the whole image for the first, its window for each other.
    window_px: u64,
    /// Median wall-clock ms around `ObjectsRenderer::render`.
    frame_ms: f64,
    /// The smallest and largest of the objects' light-map sides (each sized to its window).
    light_maps: (u32, u32),
    /// Rel RMSE of the transmission term against the reference: (worst object, all objects);
    /// `None` without the reference.
    error: Option<(f64, f64)>,
    /// Median ms of every pass reported in the frames' timings, summed over the objects, in the
    /// order they first ran.
    passes: Vec<(&'static str, f64)>,
}

impl CountRow {
    /// The median ms of `pass` (`None`: it did not run).
    fn pass_ms(&self, pass: &str) -> Option<f64> {
        self.passes
            .iter()
            .find(|(n, _)| *n == pass)
            .map(|(_, ms)| *ms)
    }

    /// The ms of the passes the frames report, together.
    fn timed_ms(&self) -> f64 {
        self.passes.iter().map(|(_, ms)| ms).sum()
    }

    /// The frame's ms outside the reported passes: work the timings do not list (each object's
    /// caster-map passes in a scene of several, which run untimed; uploads and CPU work).
    fn other_ms(&self) -> f64 {
        (self.frame_ms - self.timed_ms()).max(0.0)
    }

    /// The ms of the reported passes that run at the light map's size ([`LIGHT_MAP_PASSES`]).
    fn light_map_ms(&self) -> f64 {
        self.passes
            .iter()
            .filter(|(n, _)| LIGHT_MAP_PASSES.contains(n))
            .map(|(_, ms)| ms)
            .sum()
    }

    /// The gather's ms per 1000 covered pixels.
    fn gather_per_kpx(&self) -> Option<f64> {
        let gather = self.pass_ms("gather")?;
        (self.covered_px > 0).then(|| gather / (self.covered_px as f64 / 1e3))
    }
}

/// `count` offsets on a square-ish grid in x/z (`ceil(sqrt(count))` columns), `spacing` apart,
/// centred on the origin, row by row.
fn grid_offsets(count: usize, spacing: f32) -> Vec<Vec3> {
    let columns = (count as f64).sqrt().ceil().max(1.0) as usize;
    let rows = count.div_ceil(columns);
    let centre = |i: usize, n: usize| (i as f32 - (n as f32 - 1.0) * 0.5) * spacing;
    (0..count)
        .map(|k| Vec3::new(centre(k % columns, columns), 0.0, centre(k / columns, rows)))
        .collect()
}

/// Runs the measurement and writes its outputs.
pub(crate) fn bench_objects(args: &ObjectsArgs) -> anyhow::Result<()> {
    let max = vnm_render::model::limits::MAX_OBJECTS;
    anyhow::ensure!(!args.counts.is_empty(), "--counts needs at least one count");
    if let Some(bad) = args.counts.iter().find(|n| !(1..=max).contains(*n)) {
        anyhow::bail!("--counts {bad} is out of range 1..={max}");
    }
    anyhow::ensure!(
        (16..=4096).contains(&args.size),
        "--size {} is out of range 16..=4096",
        args.size
    );
    anyhow::ensure!(
        (2..=1024).contains(&args.res),
        "--res {} is out of range 2..=1024",
        args.res
    );
    anyhow::ensure!(
        (1..=vnm_render::MAX_SIZE).contains(&args.light_map),
        "--light-map {} is out of range 1..={}",
        args.light_map,
        vnm_render::MAX_SIZE
    );
    anyhow::ensure!(args.frames > 0, "--frames must be positive");
    let scene = crate::scene_cache::BUNDLED_SCENES
        .iter()
        .find(|s| s.file.ends_with(BOTTLE))
        .context("the bundled bottle is missing from BUNDLED_SCENES")?
        .path();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let (gpu, machine) = super::report::bench_device()?;
    eprintln!("{BOTTLE}: baking at {}", args.res);
    let options = BakeOptions {
        res: args.res,
        ..BakeOptions::default()
    };
    let bake = Arc::new(crate::scene_cache::load_bake(&scene, &options)?);
    let mut rows = Vec::new();
    for &count in &args.counts {
        eprintln!("{count} objects");
        let row =
            measure_count(&gpu, &bake, count, args).with_context(|| format!("{count} objects"))?;
        eprintln!(
            "  {:.1} ms, {} of {count} objects seen on {} px, {} px of frames",
            row.frame_ms, row.seen, row.covered_px, row.window_px
        );
        rows.push(row);
    }
    let command = std::iter::once("vnm".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let platform = Platform::of(&machine);
    let md = markdown(&rows, &platform, args, &command);
    let csv = csv(&rows, &platform);
    for (file, text) in [("objects.md", &md), ("objects.csv", &csv)] {
        let p = args.out.join(file);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
        eprintln!("wrote {}", p.display());
    }
    println!("{md}");
    Ok(())
}

/// Renders `count` copies of `bake` on a grid over a floor and times `args.frames` frames.
fn measure_count(
    gpu: &vnm_render::HeadlessDevice,
    bake: &Arc<vnm_bake::Bake>,
    count: usize,
    args: &ObjectsArgs,
) -> anyhow::Result<CountRow> {
    let (_, radius) = vnm_render::model::view::bounding_sphere(&bake.mesh.positions);
    let offsets = grid_offsets(count, SPACING_DIAMETERS * 2.0 * radius);
    let objects = (0..count)
        .map(|k| (format!("bottle {k}"), Arc::clone(bake)))
        .collect();
    let mut renderer = ObjectsRenderer::new(gpu.device.clone(), gpu.queue.clone(), objects)?;
    // The floor under every placed vertex (no yaw: a placed vertex is the bake's moved).
    let points: Vec<[f32; 3]> = offsets
        .iter()
        .flat_map(|o| {
            bake.mesh
                .positions
                .iter()
                .map(move |p| (Vec3::from(*p) + *o).to_array())
        })
        .collect();
    let floor = vnm_render::model::ground::ground_surface(&points);
    renderer.set_opaque(std::slice::from_ref(&floor))?;
    for r in renderer.renderers_mut() {
        // Every frame whole: each object's light maps drawn in every frame.
        r.reuse_light_maps(false);
    }
    let mut base = RenderSettings::new(bake);
    base.width = args.size;
    base.height = args.size;
    base.light_map = args.light_map;
    base.timed = true;
    let settings: Vec<RenderSettings> = offsets
        .iter()
        .map(|o| RenderSettings {
            object_offset: *o,
            ..base.clone()
        })
        .collect();
    // The first frame builds pipelines, targets, tables and the see-through paths.
    renderer.render(&settings)?;
    let mut order: Vec<&'static str> = Vec::new();
    let mut samples: HashMap<&'static str, Vec<f64>> = HashMap::new();
    let mut frames = Vec::new();
    for _ in 0..args.frames {
        let clock = Instant::now();
        let timings = renderer.render(&settings)?;
        frames.push(clock.elapsed().as_secs_f64() * 1e3);
        let mut this: Vec<(&'static str, f64)> = Vec::new();
        for (name, d) in &timings.passes {
            let ms = d.as_secs_f64() * 1e3;
            match this.iter_mut().find(|(n, _)| n == name) {
                Some((_, sum)) => *sum += ms,
                None => this.push((name, ms)),
            }
        }
        for (name, ms) in this {
            if !order.contains(&name) {
                order.push(name);
            }
            samples.entry(name).or_default().push(ms);
        }
    }
    let image = renderer.read_image()?;
    let covered: Vec<&vnm_render::AovPixel> =
        image.aovs.pixels.iter().filter(|p| p.mask > 0.5).collect();
    let mut seen: Vec<bool> = vec![false; count];
    for p in &covered {
        if let Some(s) = seen.get_mut(p.object_id.round().max(0.0) as usize) {
            *s = true;
        }
    }
    let frames_of: Vec<&RenderSettings> = (0..count)
        .filter_map(|k| renderer.renderer(k)?.last_frame())
        .map(|(s, _)| s)
        .collect();
    let window_px = frames_of
        .iter()
        .map(|s| u64::from(s.width) * u64::from(s.height))
        .sum();
    let sides = frames_of.iter().map(|s| s.light_map);
    let light_maps = (sides.clone().min().unwrap_or(0), sides.max().unwrap_or(0));
    let passes = order
        .iter()
        .map(|n| (*n, metrics::median(&samples[n]).unwrap_or(0.0)))
        .collect();
    Ok(CountRow {
        objects: count,
        covered_px: covered.len() as u64,
        seen: seen.iter().filter(|s| **s).count(),
        window_px,
        frame_ms: metrics::median(&frames).unwrap_or(0.0),
        light_maps,
        error: reference_error(
            &mut renderer,
            (bake, &floor),
            &settings,
            args.reference_taps,
        )?,
        passes,
    })
}

/// The rel RMSE of each object's transmission term against the CPU reference of the scene
/// (`taps` taps; `None` for 0), in a frame without the see-through term (which the reference
/// does not hold): the worst object's and all objects' together.
fn reference_error(
    renderer: &mut ObjectsRenderer,
    (bake, floor): (&Arc<vnm_bake::Bake>, &vnm_bake::OpaqueSurface),
    settings: &[RenderSettings],
    taps: u32,
) -> anyhow::Result<Option<(f64, f64)>> {
    if taps == 0 {
        return Ok(None);
    }
    let plain: Vec<RenderSettings> = settings
        .iter()
        .map(|s| RenderSettings {
            see_through: false,
            timed: false,
            ..s.clone()
        })
        .collect();
    renderer.render(&plain)?;
    let gpu = renderer.read_image()?.aovs.pixels;
    let pose = renderer
        .renderer(0)
        .and_then(|r| r.last_frame())
        .and_then(|(s, _)| s.camera_pose)
        .context("the frame has no camera pose")?;
    let posed: Vec<RenderSettings> = plain
        .iter()
        .map(|s| RenderSettings {
            camera_pose: Some(pose),
            ..s.clone()
        })
        .collect();
    let pairs: Vec<(&vnm_bake::Bake, &RenderSettings)> =
        posed.iter().map(|s| (bake.as_ref(), s)).collect();
    let clock = Instant::now();
    let reference =
        vnm_render::cpu::reference_objects(&pairs, std::slice::from_ref(floor), taps)?.pixels;
    eprintln!(
        "  reference ({taps} taps): {:.1} s",
        clock.elapsed().as_secs_f64()
    );
    // Per object: sum |gpu - ref|², sum |ref|².
    let mut sums = vec![(0.0f64, 0.0f64); settings.len()];
    for (g, r) in gpu.iter().zip(&reference) {
        if g.mask < 0.5 || r.mask < 0.5 || g.object_id != r.object_id {
            continue;
        }
        let Some(sum) = sums.get_mut(g.object_id.round().max(0.0) as usize) else {
            continue;
        };
        for c in 0..3 {
            sum.0 += (f64::from(g.transmit[c]) - f64::from(r.transmit[c])).powi(2);
            sum.1 += f64::from(r.transmit[c]).powi(2);
        }
    }
    let rel = |(d, n): (f64, f64)| if n > 0.0 { (d / n).sqrt() } else { 0.0 };
    let worst = sums.iter().map(|s| rel(*s)).fold(0.0, f64::max);
    let all = rel(sums.iter().fold((0.0, 0.0), |a, s| (a.0 + s.0, a.1 + s.1)));
    Ok(Some((worst, all)))
}

/// Every pass name in the order the rows first show them.
fn pass_columns(rows: &[CountRow]) -> Vec<&'static str> {
    let mut columns = Vec::new();
    for r in rows {
        for (name, _) in &r.passes {
            if !columns.contains(name) {
                columns.push(*name);
            }
        }
    }
    columns
}

/// `b / a` as "×r" (empty when `a` is not positive).
fn ratio(a: f64, b: f64) -> String {
    if a > 0.0 {
        format!("×{:.1}", b / a)
    } else {
        "×–".into()
    }
}

/// "1 object", "N objects".
fn objects(n: usize) -> String {
    if n == 1 {
        "1 object".into()
    } else {
        format!("{n} objects")
    }
}

/// What the rows show, from the fewest objects to the most: how the covered pixels, the
/// frames' pixels, the per-pixel passes and the light-map passes grow against the object count.
fn findings(rows: &[CountRow]) -> String {
    let (Some(a), Some(b)) = (
        rows.iter().min_by_key(|r| r.objects),
        rows.iter().max_by_key(|r| r.objects),
    ) else {
        return String::new();
    };
    if a.objects == b.objects {
        return format!(
            "One count only ({}): no growth to read.",
            objects(a.objects)
        );
    }
    let px = |r: &CountRow| r.window_px as f64;
    let pixel_ms = |r: &CountRow| r.timed_ms() - r.light_map_ms();
    let gather = |r: &CountRow| r.pass_ms("gather").unwrap_or(0.0);
    let per_kpx = |ms: f64, px: u64| {
        if px > 0 {
            format!("{:.3}", ms / (px as f64 / 1e3))
        } else {
            "–".into()
        }
    };
    let share = |r: &CountRow| 100.0 * r.light_map_ms() / r.frame_ms.max(1e-9);
    let (n0, n1) = (a.objects as f64, b.objects as f64);
    let growth = pixel_ms(b) / pixel_ms(a).max(1e-9);
    let verdict = if growth <= 1.25 * px(b) / px(a).max(1.0) {
        "they follow the frames' pixels".to_string()
    } else if growth < 0.5 * n1 / n0 {
        let extra = (b.objects - a.objects) as f64;
        format!(
            "faster than the frames' pixels ({}) yet far slower than objects × screen ({}): \
             {:.2} ms per added object for {:.0} more frame pixels each, a fixed cost per \
             object's frame (a dispatch per pass, whatever its size) on top of the pixels",
            ratio(px(a), px(b)),
            ratio(n0, n1),
            (pixel_ms(b) - pixel_ms(a)) / extra,
            (px(b) - px(a)) / extra,
        )
    } else {
        format!("nearly as objects × screen ({})", ratio(n0, n1))
    };
    let mut text = format!(
        "From {} to {} ({}): the covered pixels go {} ({} → {}; the camera frames them \
         all, so each copy is smaller) and the frames' pixels (the whole image plus the \
         windows) {} ({} → {}).",
        objects(a.objects),
        objects(b.objects),
        ratio(n0, n1),
        ratio(a.covered_px as f64, b.covered_px as f64),
        a.covered_px,
        b.covered_px,
        ratio(px(a), px(b)),
        a.window_px,
        b.window_px,
    );
    text += &format!(
        " The per-pixel passes (all but the light-map ones) grow {} ({:.1} → {:.1} ms): \
         {verdict}.",
        ratio(pixel_ms(a), pixel_ms(b)),
        pixel_ms(a),
        pixel_ms(b),
    );
    text += &format!(
        " The gather alone grows {} ({:.1} → {:.1} ms): {} → {} ms per 1000 covered pixels, {} → \
         {} ms per 1000 frame pixels (it runs over its frame's pixels, covered or not).",
        ratio(gather(a), gather(b)),
        gather(a),
        gather(b),
        per_kpx(gather(a), a.covered_px),
        per_kpx(gather(b), b.covered_px),
        per_kpx(gather(a), a.window_px),
        per_kpx(gather(b), b.window_px),
    );
    text += &format!(
 " The light-map passes ({}) run per object at its light map's size (sized to its \
         window and grid, not to the pixels it covers): they grow {} ({:.1} → {:.1} ms, {:.1} → {:.1} ms per object) and take {:.0} % → \
         {:.0} % of the frame.",
        LIGHT_MAP_PASSES.join(", "),
        ratio(a.light_map_ms(), b.light_map_ms()),
        a.light_map_ms(),
        b.light_map_ms(),
        a.light_map_ms() / n0,
        b.light_map_ms() / n1,
        share(a),
        share(b),
    );
    let added: Vec<String> = b
        .passes
        .iter()
        .filter(|(n, _)| LIGHT_MAP_PASSES.contains(n) && a.pass_ms(n).is_none())
        .map(|(n, ms)| format!("{n} {:.1} ms", ms / n1))
        .collect();
    if !added.is_empty() {
        text += &format!(
            " Per object at {}, the light-map passes that run only with other objects to \
             shade: {}.",
            objects(b.objects),
            added.join(", ")
        );
    }
    text += &format!(
        " Outside the listed passes the frame spends {:.1} ms at {} and {:.1} ms at {} \
         ({:.1} ms per object)",
        a.other_ms(),
        objects(a.objects),
        b.other_ms(),
        objects(b.objects),
        b.other_ms() / n1,
    );
    text += &format!(
        ". The frame as a whole grows {} ({:.1} → {:.1} ms).",
        ratio(a.frame_ms, b.frame_ms),
        a.frame_ms,
        b.frame_ms,
    );
    let hidden: Vec<String> = rows
        .iter()
        .filter(|r| r.seen < r.objects)
        .map(|r| format!("{} of {}", r.objects - r.seen, r.objects))
        .collect();
    if !hidden.is_empty() {
        text += &format!(
            " Objects on no pixel (hidden behind others): {}.",
            hidden.join(", ")
        );
    }
    text
}

/// objects.md: what was measured, on which adapter and by which command, the table and what
/// it shows.
fn markdown(rows: &[CountRow], platform: &Platform, args: &ObjectsArgs, command: &str) -> String {
    let columns = pass_columns(rows);
    let mut md = format!(
        "# Frame cost against object count\n\n\
         Adapter: {} ({}); pass times: {}. Command: `{command}`.\n\n\
         Each row is N copies of the bundled bottle ({BOTTLE}, baked once at {}, one bake \
         shared by the N objects, each uploading its own copy), {SPACING_DIAMETERS} bounding \
         diameters apart on a square-ish grid in x/z, on an opaque floor under them all, seen \
         by the default orbit camera framing them all: {}x{} px, light maps of at most {}² \
         (one set per object, each sized to its window and grid: `objects::object_light_map`; \
         *light maps*: their sides; *rel RMSE*: each object's transmission term against the CPU \
         reference of the scene, `cpu::reference_objects` with {} taps, the light through the \
         other objects traced exactly, in a frame without the see-through term: the worst \
         object's and all objects' together), every frame whole (no light map reused); median of {} after one \
         untimed. *seen*: the objects showing on some pixel; *covered px*: pixels showing a \
         translucent object; *frame px*: the pixels of \
         the objects' frames (the first over the whole image, each other over the window its \
         bounds project into); *frame ms*: wall clock around `ObjectsRenderer::render`; the \
         pass columns: each pass summed over the objects' frames; *other ms*: frame ms less \
         the listed passes; *gather ms / 1000 px*: over the covered pixels.\n\n\
         | objects | seen | covered px | frame px | light maps | rel RMSE worst / all | frame ms |",
        platform.label,
        platform.cpu,
        platform.clock,
        args.res,
        args.size,
        args.size,
        args.light_map,
        args.reference_taps,
        if args.frames == 1 {
            "1 frame".to_string()
        } else {
            format!("{} frames", args.frames)
        },
    );
    for c in &columns {
        md.push_str(&format!(" {c} ms |"));
    }
    md.push_str(" other ms | gather ms / 1000 px |\n|---|---|---|---|---|---|---|");
    md.push_str(&"---|".repeat(columns.len() + 2));
    md.push('\n');
    for r in rows {
        let (lo, hi) = r.light_maps;
        let sides = if lo == hi {
            format!("{lo}²")
        } else {
            format!("{lo}²–{hi}²")
        };
        let error = r.error.map_or(String::new(), |(worst, all)| {
            format!("{:.2} % / {:.2} %", 100.0 * worst, 100.0 * all)
        });
        md.push_str(&format!(
            "| {} | {} | {} | {} | {sides} | {error} | {:.1} |",
            r.objects, r.seen, r.covered_px, r.window_px, r.frame_ms
        ));
        for c in &columns {
            match r.pass_ms(c) {
                Some(ms) => md.push_str(&format!(" {ms:.2} |")),
                None => md.push_str(" |"),
            }
        }
        let kpx = r
            .gather_per_kpx()
            .map_or(String::new(), |v| format!("{v:.3}"));
        md.push_str(&format!(" {:.1} | {kpx} |\n", r.other_ms()));
    }
    md.push('\n');
    md.push_str(&findings(rows));
    md.push('\n');
    md
}

/// Quotes a CSV field when it needs it (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// objects.csv: one row per object count, a column per pass (`<pass>_ms`, spaces as `_`;
/// empty where it did not run), the adapter on every row.
fn csv(rows: &[CountRow], platform: &Platform) -> String {
    let columns = pass_columns(rows);
    let mut csv = String::from(
        "objects,seen,covered_px,frame_px,rel_rmse_worst,rel_rmse_all,frame_ms,other_ms,light_map_ms",
    );
    for c in &columns {
        csv.push_str(&format!(",{}_ms", c.replace(' ', "_")));
    }
    csv.push_str(",gather_ms_per_1000_px,adapter,backend\n");
    let adapter = csv_field(&platform.adapter);
    let backend = csv_field(&platform.backend);
    for r in rows {
        let (worst, all) = r.error.map_or((String::new(), String::new()), |(w, a)| {
            (format!("{w:.5}"), format!("{a:.5}"))
        });
        csv.push_str(&format!(
            "{},{},{},{},{worst},{all},{:.3},{:.3},{:.3}",
            r.objects,
            r.seen,
            r.covered_px,
            r.window_px,
            r.frame_ms,
            r.other_ms(),
            r.light_map_ms()
        ));
        for c in &columns {
            csv.push(',');
            if let Some(ms) = r.pass_ms(c) {
                csv.push_str(&format!("{ms:.3}"));
            }
        }
        let kpx = r
            .gather_per_kpx()
            .map_or(String::new(), |v| format!("{v:.4}"));
        csv.push_str(&format!(",{kpx},{adapter},{backend}\n"));
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_square_centred_and_spaced() {
        for count in [1, 2, 4, 5, 16] {
            let offsets = grid_offsets(count, 2.0);
            assert_eq!(offsets.len(), count);
            let mean = offsets.iter().sum::<Vec3>() / count as f32;
            assert!(mean.y == 0.0 && mean.x.abs() < 1.01, "{count}: {mean}");
            for (i, a) in offsets.iter().enumerate() {
                for b in &offsets[i + 1..] {
                    assert!(a.distance(*b) >= 2.0 - 1e-5, "{count}: {a} {b}");
                }
            }
        }
        assert_eq!(grid_offsets(1, 3.0), [Vec3::ZERO]);
        let four = grid_offsets(4, 2.0);
        assert_eq!(four[0], Vec3::new(-1.0, 0.0, -1.0));
        assert_eq!(four[3], Vec3::new(1.0, 0.0, 1.0));
    }

    fn row(objects: usize, covered_px: u64, passes: Vec<(&'static str, f64)>) -> CountRow {
        CountRow {
            light_maps: (128, 512),
            error: None,
            objects,
            covered_px,
            seen: objects,
            window_px: 4096 + 100 * objects as u64,
            frame_ms: 100.0 * objects as f64,
            passes,
        }
    }

    #[test]
    fn rows_split_light_map_passes_from_pixel_passes() {
        let r = row(
            4,
            2000,
            vec![("light", 40.0), ("gather", 10.0), ("tint", 2.0)],
        );
        assert_eq!(r.light_map_ms(), 42.0);
        assert_eq!(r.timed_ms(), 52.0);
        assert_eq!(r.other_ms(), 348.0);
        assert_eq!(r.gather_per_kpx(), Some(5.0));
        assert_eq!(row(1, 0, vec![("gather", 1.0)]).gather_per_kpx(), None);
    }

    #[test]
    fn csv_has_a_row_per_count_and_a_column_per_pass() {
        let rows = [
            row(1, 500, vec![("light", 10.0), ("gather", 5.0)]),
            row(
                2,
                900,
                vec![("light", 20.0), ("tint", 1.0), ("gather", 8.0)],
            ),
        ];
        let gpu_less = Platform {
            label: "soft (Vulkan, Cpu)".into(),
            adapter: "soft, 256 bits".into(),
            backend: "Vulkan".into(),
            cpu: "2 cores of cpu".into(),
            clock: "wall clock",
        };
        let csv = csv(&rows, &gpu_less);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3, "{csv}");
        assert_eq!(
            lines[0],
            "objects,seen,covered_px,frame_px,rel_rmse_worst,rel_rmse_all,frame_ms,other_ms,light_map_ms,light_ms,gather_ms,\
             tint_ms,gather_ms_per_1000_px,adapter,backend"
        );
        assert!(lines[1].starts_with("1,1,500,4196,,,100.000,85.000,10.000,10.000,5.000,,10.0000,"));
        assert!(lines[2].ends_with(",\"soft, 256 bits\",Vulkan"), "{csv}");
        let args = ObjectsArgs {
            counts: vec![1, 2],
            res: 12,
            size: 64,
            light_map: 64,
            frames: 1,
            reference_taps: 0,
            out: PathBuf::from("x"),
        };
        let md = markdown(&rows, &gpu_less, &args, "vnm bench objects");
        assert!(
            md.contains("| 2 | 2 | 900 | 4296 | 128²–512² |  | 200.0 | 20.00 | 8.00 | 1.00 |"),
            "{md}"
        );
        assert!(md.contains("From 1 object to 2 objects (×2.0)"), "{md}");
    }
}
