//! PNG charts of a sweep, drawn with plotters into an RGB buffer and written with `image`:
//! speed against error per scene (log axes, one curve per method, the Pareto front marked),
//! bake seconds against error for `dda` and `exact`, and LUT MiB against resolution.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::Context;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use vnm_bake::LutMethod;
use vnm_render::{Lookup, Method};

use super::plan::{Axis, BASE_LOOKUP};
use super::results::{method_label, LutRow, Row, SceneResult};

const SIZE: (u32, u32) = (900, 600);
const FONT: &str = "sans-serif";

fn register_font() -> anyhow::Result<()> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        result = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .map_err(|_| anyhow::anyhow!("the bundled chart font could not be read"));
    });
    result
}

/// The legend's sample of a curve drawn with `style`.
fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// A chart on `root` in the style every chart shares: `caption` on top, axes over `x` and `y`
/// (linear or log) described by `x_desc` and `y_desc`, a light grid and short tick labels.
fn chart<'a, 'b, X, Y>(
    root: &'a Area<'b>,
    caption: &str,
    (x, y): (X, Y),
    (x_desc, y_desc): (&str, &str),
) -> anyhow::Result<Chart<'a, 'b, X::CoordDescType, Y::CoordDescType>>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(root)
        .caption(caption, (FONT, 24))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()?;
    Ok(chart)
}

/// The legend box, in the same style on every chart.
fn draw_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> anyhow::Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(|e| anyhow::anyhow!("drawing the legend: {e}"))
}

fn colour(m: Method) -> RGBColor {
    match m {
        Method::Vnm => RGBColor(0x1f, 0x77, 0xb4),
        Method::Tsm => RGBColor(0xd6, 0x27, 0x28),
        Method::Raymarch => RGBColor(0x2c, 0xa0, 0x2c),
        Method::Trace => RGBColor(0xff, 0x7f, 0x0e),
    }
}

/// `vnm` with the paper's nearest lookup.
const NEAREST_COLOUR: RGBColor = RGBColor(0x94, 0x67, 0xbd);

/// `vnm` with the light cell table.
const CELLS_COLOUR: RGBColor = RGBColor(0x17, 0xbe, 0xcf);

fn lut_colour(l: LutMethod) -> RGBColor {
    match l {
        LutMethod::Dda => RGBColor(0x1f, 0x77, 0xb4),
        LutMethod::Exact => RGBColor(0xff, 0x7f, 0x0e),
    }
}

/// Points with positive finite coordinates (the only ones a log axis can show).
fn positive(points: impl IntoIterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    points
        .into_iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite() && *x > 0.0 && *y > 0.0)
        .collect()
}

/// Log-axis bounds around `values` with a margin; a single value gets a decade around it.
fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !(lo.is_finite() && hi > 0.0) {
        return 0.1..10.0;
    }
    let (lo, hi) = if hi / lo < 1.5 {
        (lo / 2.0, hi * 2.0)
    } else {
        (lo, hi)
    };
    lo / 1.3..hi * 1.3
}

/// A tick label with at most three significant digits and no trailing zeros.
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The Pareto front (lower-left) of `points`: sorted by x, each strictly below all before it.
pub(crate) fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if front.last().is_none_or(|last| p.1 < last.1) {
            front.push(p);
        }
    }
    front
}

fn speed_error(row: &Row) -> Option<(f64, f64)> {
    Some((row.ms?.frame, row.error?.rel_rmse))
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type Chart<'a, 'b, X, Y> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>;

fn save(path: &Path, draw: impl FnOnce(&Area) -> anyhow::Result<()>) -> anyhow::Result<()> {
    let mut buf = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    let img = image::RgbImage::from_raw(SIZE.0, SIZE.1, buf).context("chart buffer size")?;
    img.save(path)
        .with_context(|| format!("writing {}", path.display()))
}

/// ms per frame against relative RMSE, every point of `scene`, one curve per method (its own
/// Pareto front) and the overall Pareto front ringed.
fn speed_error_chart(scene: &SceneResult, path: &Path) -> anyhow::Result<()> {
    let all = positive(scene.rows.iter().filter_map(speed_error));
    save(path, |root| {
        let mut chart = chart(
            root,
            &format!("{}: time per frame against error", scene.name),
            (
                log_range(all.iter().map(|p| p.0)).log_scale(),
                log_range(all.iter().map(|p| p.1)).log_scale(),
            ),
            (
                "ms per frame (light + camera + gather)",
                "relative RMSE vs reference",
            ),
        )?;
        let front = pareto_front(&all);
        let grey = RGBColor(170, 170, 170).stroke_width(6);
        chart
            .draw_series(LineSeries::new(front.iter().copied(), grey))?
            .label("Pareto front (all methods)")
            .legend(legend_line(grey));
        chart.draw_series(
            front
                .iter()
                .map(|p| Circle::new(*p, 9, ShapeStyle::from(&BLACK).stroke_width(2))),
        )?;
        // One curve per method with the default lookup, and one for each other vnm lookup.
        let curves = Method::ALL
            .map(|m| (m, BASE_LOOKUP))
            .into_iter()
            .chain([(Method::Vnm, Lookup::Nearest), (Method::Vnm, Lookup::Cells)]);
        for (m, lookup) in curves {
            let pts = positive(
                scene
                    .rows
                    .iter()
                    .filter(|r| r.point.method == m && r.point.lookup == lookup)
                    .filter_map(speed_error),
            );
            if pts.is_empty() {
                continue;
            }
            let c = match lookup {
                BASE_LOOKUP => colour(m),
                Lookup::Cells => CELLS_COLOUR,
                _ => NEAREST_COLOUR,
            };
            let label = method_label(m, lookup);
            chart
                .draw_series(LineSeries::new(pareto_front(&pts), c.stroke_width(2)))?
                .label(label)
                .legend(legend_line(c.stroke_width(2)));
            chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

/// Bake seconds against relative RMSE of `vnm` for each LUT method over the resolutions.
fn bake_error_chart(scene: &SceneResult, path: &Path) -> anyhow::Result<()> {
    let series = |lut: LutMethod| -> Vec<(f64, f64, u32)> {
        let mut v: Vec<(f64, f64, u32)> = scene
            .rows
            .iter()
            .filter(|r| {
                r.point.method == Method::Vnm
                    && r.point.lookup == BASE_LOOKUP
                    && r.point.bake.lut == lut
                    && matches!(r.point.axis, Axis::Res | Axis::Baseline)
            })
            .filter_map(|r| Some((r.bake.bake_s, r.error?.rel_rmse, r.point.bake.res)))
            .filter(|(x, y, _)| x.is_finite() && y.is_finite() && *x > 0.0 && *y > 0.0)
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let dda = series(LutMethod::Dda);
    let exact = series(LutMethod::Exact);
    let xs = dda.iter().chain(&exact).map(|p| p.0);
    let ys = dda.iter().chain(&exact).map(|p| p.1);
    let (xr, yr) = (log_range(xs), log_range(ys));
    save(path, |root| {
        let mut chart = chart(
            root,
            &format!("{}: vnm bake time against error", scene.name),
            (xr.log_scale(), yr.log_scale()),
            (
                "bake seconds (labels + surface + LUT)",
                "relative RMSE of vnm vs reference",
            ),
        )?;
        for (lut, pts) in [(LutMethod::Dda, &dda), (LutMethod::Exact, &exact)] {
            if pts.is_empty() {
                continue;
            }
            let c = lut_colour(lut);
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.0, p.1)),
                    c.stroke_width(2),
                ))?
                .label(lut.to_string())
                .legend(legend_line(c.stroke_width(2)));
            chart.draw_series(pts.iter().map(|p| {
                EmptyElement::at((p.0, p.1))
                    + Circle::new((0, 0), 4, c.filled())
                    + Text::new(format!("{}³", p.2), (6, -16), (FONT, 14))
            }))?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

/// LUT MiB against voxel resolution, one curve per scene.
fn lut_chart(scenes: &[SceneResult], path: &Path) -> anyhow::Result<()> {
    let series: Vec<(String, Vec<(f64, f64)>)> = scenes
        .iter()
        .map(|s| {
            let mut v: Vec<(f64, f64)> = s
                .rows
                .iter()
                .filter(|r| r.point.method == Method::Vnm && r.bake.lut_bytes > 0)
                .map(|r| (r.point.bake.res as f64, r.bake.lut_mib()))
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v.dedup_by(|a, b| a.0 == b.0);
            (s.name.clone(), v)
        })
        .collect();
    let xs: Vec<f64> = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.0))
        .collect();
    let x_hi = xs.iter().copied().fold(1.0f64, f64::max) * 1.1;
    let yr = log_range(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
    let palette = [
        RGBColor(0x1f, 0x77, 0xb4),
        RGBColor(0xff, 0x7f, 0x0e),
        RGBColor(0x2c, 0xa0, 0x2c),
        RGBColor(0x94, 0x67, 0xbd),
    ];
    save(path, |root| {
        let mut chart = chart(
            root,
            "LUT size against voxel resolution",
            (0f64..x_hi, yr.log_scale()),
            ("voxels along the longest axis", "LUT MiB (u16 entries)"),
        )?;
        for (i, (name, pts)) in series.iter().enumerate() {
            if pts.is_empty() {
                continue;
            }
            let c = palette[i % palette.len()];
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
                .label(name.as_str())
                .legend(legend_line(c.stroke_width(2)));
            chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        Ok(())
    })
}

/// A file-name stem for a scene name (`bottle_wine.glb` -> `bottle_wine`).
fn stem(name: &str) -> String {
    let base = Path::new(name)
        .file_stem()
        .map_or(name.to_string(), |s| s.to_string_lossy().into_owned());
    base.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Writes every chart into `dir`; returns the paths written.
pub(crate) fn write_all(scenes: &[SceneResult], dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    register_font()?;
    let mut written = Vec::new();
    for s in scenes {
        let p = dir.join(format!("speed_error_{}.png", stem(&s.name)));
        speed_error_chart(s, &p)?;
        written.push(p);
        let p = dir.join(format!("bake_error_{}.png", stem(&s.name)));
        bake_error_chart(s, &p)?;
        written.push(p);
    }
    let p = dir.join("lut_mib.png");
    lut_chart(scenes, &p)?;
    written.push(p);
    Ok(written)
}

/// `vnm bench lut`'s chart of one scene: memory (file and GPU MiB) and relative RMSE against
/// voxel resolution, `--lut full` and `--lut light`.
pub(crate) fn lut_mode_chart(name: &str, rows: &[LutRow], path: &Path) -> anyhow::Result<()> {
    use vnm_bake::LutMode;
    register_font()?;
    let full = RGBColor(0xff, 0x7f, 0x0e);
    let light = RGBColor(0x1f, 0x77, 0xb4);
    let series = |mode: LutMode, value: &dyn Fn(&LutRow) -> Option<f64>| {
        positive(
            rows.iter()
                .filter(|r| r.mode == mode && r.note.is_empty())
                .filter_map(|r| Some((r.res as f64, value(r)?))),
        )
    };
    let file = |r: &LutRow| Some(r.file_mib);
    let gpu = |r: &LutRow| Some(r.gpu_mib);
    let error = |r: &LutRow| r.rel_rmse;
    let memory = [
        ("full: file", series(LutMode::Full, &file), full, true),
        ("full: GPU", series(LutMode::Full, &gpu), full, false),
        ("light: file", series(LutMode::Light, &file), light, true),
        ("light: GPU", series(LutMode::Light, &gpu), light, false),
    ];
    let errors = [
        ("full", series(LutMode::Full, &error), full),
        ("light", series(LutMode::Light, &error), light),
    ];
    let x_hi = rows.iter().map(|r| r.res as f64).fold(1.0f64, f64::max) * 1.1;
    let size_range = log_range(memory.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
    let error_range = log_range(errors.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
    save(path, |root| {
        let (left, right) = root.split_horizontally(SIZE.0 / 2);
        let mut chart = chart(
            &left,
            &format!("{name}: memory"),
            (0f64..x_hi, size_range.log_scale()),
            ("voxels along the longest axis", "MiB"),
        )?;
        for (label, pts, c, solid) in &memory {
            if pts.is_empty() {
                continue;
            }
            let style = if *solid {
                c.stroke_width(2)
            } else {
                c.mix(0.5).stroke_width(2)
            };
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), style))?
                .label(*label)
                .legend(legend_line(style));
            chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, style.filled())))?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        let mut chart = chart_right(&right, name, x_hi, error_range)?;
        for (label, pts, c) in &errors {
            if pts.is_empty() {
                continue;
            }
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
                .label(*label)
                .legend(legend_line(c.stroke_width(2)));
            chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

/// The error panel of [`lut_mode_chart`].
fn chart_right<'a, 'b>(
    area: &'a Area<'b>,
    name: &str,
    x_hi: f64,
    error_range: std::ops::Range<f64>,
) -> anyhow::Result<
    Chart<
        'a,
        'b,
        plotters::coord::types::RangedCoordf64,
        plotters::coord::combinators::LogCoord<f64>,
    >,
> {
    chart(
        area,
        &format!("{name}: error"),
        (0f64..x_hi, error_range.log_scale()),
        ("voxels along the longest axis", "rel RMSE vs reference"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let pts = [(1.0, 5.0), (2.0, 3.0), (3.0, 4.0), (4.0, 1.0), (2.0, 6.0)];
        assert_eq!(pareto_front(&pts), vec![(1.0, 5.0), (2.0, 3.0), (4.0, 1.0)]);
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.30000000000000004), "0.3");
        assert_eq!(tick(0.0123456), "0.0123");
        assert_eq!(tick(250.0), "250");
        assert_eq!(tick(1.5), "1.5");
    }

    #[test]
    fn stems_are_file_safe() {
        assert_eq!(stem("bottle_wine.glb"), "bottle_wine");
        assert_eq!(stem("my scene.toml"), "my_scene");
    }
}
