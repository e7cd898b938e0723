//! The .vnm bake file (DESIGN §3, docs/FORMAT.md): safetensors with named tensors and metadata.
//! Writes are atomic; reads validate every shape, type and cross-reference.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};

use crate::bake::{Bake, BakeTimings, BakedMesh, MediumInfo};
use crate::error::{BakeError, Result};
use crate::grid::Grid;
use crate::table::{pair_count, Lut, LutData, LutMethod, LutMode};

/// `format` metadata value.
pub const FORMAT: &str = "vnm-bake";
/// `version` metadata value this build writes and reads.
pub const VERSION: &str = "1";
/// The LUT layout of a full bake (`lut.mode` "full").
pub const LAYOUT: &str = "upper-triangular-pairs";
/// The `lut.layout` of a light bake (`lut.mode` "light"): no `lut` tensor.
pub const LIGHT_LAYOUT: &str = "none";

/// The `scene` metadata JSON.
#[derive(Debug, Serialize, Deserialize)]
struct SceneJson {
    grid: GridJson,
    media: Vec<MediumInfo>,
    lut: LutJson,
}

#[derive(Debug, Serialize, Deserialize)]
struct GridJson {
    origin: [f64; 3],
    voxel_size: f64,
    dims: [u32; 3],
}

#[derive(Debug, Serialize, Deserialize)]
struct LutJson {
    scale: f32,
    layout: String,
    /// Absent in files written before light bakes existed: those are full.
    #[serde(default = "full_mode")]
    mode: LutMode,
}

fn full_mode() -> LutMode {
    LutMode::Full
}

/// The `bake` metadata JSON: how the file was made.
#[derive(Debug, Serialize, Deserialize)]
struct BakeJson {
    method: LutMethod,
    res: u32,
    surface_count: usize,
    channels: usize,
    generator: String,
}

/// Writes `bake` to `path` atomically (a temporary file in the same directory, then a rename):
/// on any error nothing is left at `path`. A bake of no translucent object ([`Bake::empty`]) is
/// refused.
pub fn write_bake(bake: &Bake, path: &Path) -> Result<()> {
    if bake.is_empty() {
        return Err(BakeError::InvalidOptions(format!(
            "{}: not written: a bake of no translucent object has nothing to store",
            path.display()
        )));
    }
    let scene = SceneJson {
        grid: GridJson {
            origin: bake.grid.origin,
            voxel_size: bake.grid.voxel_size,
            dims: bake.grid.dims,
        },
        media: bake.media.clone(),
        lut: LutJson {
            scale: bake.lut.scale,
            layout: match bake.lut.mode() {
                LutMode::Full => LAYOUT.into(),
                LutMode::Light => LIGHT_LAYOUT.into(),
            },
            mode: bake.lut.mode(),
        },
    };
    let info = BakeJson {
        method: bake.method,
        res: bake.res,
        surface_count: bake.surface_voxels.len(),
        channels: bake.lut.channels,
        generator: concat!("vnm ", env!("CARGO_PKG_VERSION")).into(),
    };
    let metadata: HashMap<String, String> = [
        ("format", FORMAT.to_string()),
        ("version", VERSION.to_string()),
        ("scene", to_json(&scene)),
        ("bake", to_json(&info)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();

    let [nx, ny, nz] = bake.grid.dims.map(|d| d as usize);
    let s = bake.surface_voxels.len();
    let t = bake.mesh.triangles.len();
    let v = bake.mesh.positions.len();
    let lut_shape = vec![pair_count(s), bake.lut.channels];
    let lut = match &bake.lut.data {
        LutData::U16(lut) => Some(entry("lut", lut_shape, lut)),
        LutData::U8(lut) => Some(entry("lut", lut_shape, lut)),
        LutData::Light => None,
    };
    let tensors = [
        entry("labels", vec![nz, ny, nx], &bake.labels),
        entry("surface_voxels", vec![s], &bake.surface_voxels),
        entry("surface_points", vec![s, 3], &bake.surface_points),
        entry("surface_normals", vec![s, 3], &bake.surface_normals),
        entry("surface_medium", vec![s], &bake.surface_medium),
    ]
    .into_iter()
    .chain(lut)
    .chain([
        entry("mesh_positions", vec![v, 3], &bake.mesh.positions),
        entry("mesh_normals", vec![v, 3], &bake.mesh.normals),
        entry("mesh_triangles", vec![t, 3], &bake.mesh.triangles),
        entry("triangle_medium", vec![t], &bake.mesh.triangle_medium),
        entry("triangle_exterior", vec![t], &bake.mesh.triangle_exterior),
    ]);
    let views = tensors
        .into_iter()
        .map(|(name, dtype, shape, data)| {
            TensorView::new(dtype, shape, data)
                .map(|view| (name, view))
                .map_err(|e| BakeError::bake_file(path, format!("tensor {name}: {e}")))
        })
        .collect::<Result<Vec<_>>>()?;
    let bytes = safetensors::serialize(views, Some(metadata))
        .map_err(|e| BakeError::bake_file(path, format!("cannot serialize: {e}")))?;

    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".vnm-bake-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| BakeError::io(path, e))?;
    tmp.write_all(&bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(|e| BakeError::io(path, e))?;
    tmp.persist(path)
        .map_err(|e| BakeError::io(path, e.error))?;
    Ok(())
}

/// A tensor element type and its safetensors dtype: what the writer stores and the reader
/// expects, declared once.
trait Element: bytemuck::Pod {
    const DTYPE: Dtype;
}

impl Element for u8 {
    const DTYPE: Dtype = Dtype::U8;
}

impl Element for u16 {
    const DTYPE: Dtype = Dtype::U16;
}

impl Element for u32 {
    const DTYPE: Dtype = Dtype::U32;
}

impl Element for f32 {
    const DTYPE: Dtype = Dtype::F32;
}

/// Rows of a 2D tensor (its last dimension is the row length).
impl<T: Element> Element for [T; 3]
where
    [T; 3]: bytemuck::Pod,
{
    const DTYPE: Dtype = T::DTYPE;
}

/// One tensor to write: name, dtype, shape and its data as (little-endian) bytes.
type Entry<'a> = (&'static str, Dtype, Vec<usize>, &'a [u8]);

fn entry<'a, T: Element>(name: &'static str, shape: Vec<usize>, data: &'a [T]) -> Entry<'a> {
    (name, T::DTYPE, shape, bytemuck::cast_slice(data))
}

fn to_json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

/// Reads and validates a .vnm file.
pub fn read_bake(path: &Path) -> Result<Bake> {
    let buffer = std::fs::read(path).map_err(|e| BakeError::io(path, e))?;
    parse_bake(&buffer).map_err(|message| BakeError::bake_file(path, message))
}

/// Parses a .vnm file held in memory; the error says what is wrong.
pub fn parse_bake(buffer: &[u8]) -> std::result::Result<Bake, String> {
    if buffer.len() < 8 {
        return Err(format!(
            "{} bytes is too short for a safetensors header",
            buffer.len()
        ));
    }
    let file = SafeTensors::deserialize(buffer).map_err(|e| {
        format!("not a readable safetensors file ({e}); the file may be truncated or foreign")
    })?;
    let (_, header) = SafeTensors::read_metadata(buffer).map_err(|e| e.to_string())?;
    let metadata = header
        .metadata()
        .as_ref()
        .ok_or("no metadata: this safetensors file is not a vnm bake")?;
    match metadata.get("format").map(String::as_str) {
        Some(FORMAT) => {}
        Some(other) => return Err(format!("format is \"{other}\", expected \"{FORMAT}\"")),
        None => {
            return Err("no \"format\" metadata: this safetensors file is not a vnm bake".into())
        }
    }
    match metadata.get("version").map(String::as_str) {
        Some(VERSION) => {}
        Some(other) => {
            return Err(format!(
                "version \"{other}\" is not supported (this build reads version {VERSION})"
            ))
        }
        None => return Err("no \"version\" metadata".into()),
    }
    let scene: SceneJson =
        serde_json::from_str(metadata.get("scene").ok_or("no \"scene\" metadata")?)
            .map_err(|e| format!("\"scene\" metadata: {e}"))?;
    let info: Option<BakeJson> = metadata
        .get("bake")
        .map(|b| serde_json::from_str(b).map_err(|e| format!("\"bake\" metadata: {e}")))
        .transpose()?;

    let g = &scene.grid;
    if g.dims.iter().any(|d| *d == 0 || *d > 4096) {
        return Err(format!("grid dims {:?} out of range", g.dims));
    }
    if !(g.voxel_size > 0.0 && g.voxel_size.is_finite()) || g.origin.iter().any(|o| !o.is_finite())
    {
        return Err("grid origin or voxel_size is not finite and positive".into());
    }
    let layout = match scene.lut.mode {
        LutMode::Full => LAYOUT,
        LutMode::Light => LIGHT_LAYOUT,
    };
    if scene.lut.layout != layout {
        return Err(format!(
            "lut layout \"{}\" is not \"{layout}\" (lut mode \"{}\")",
            scene.lut.layout, scene.lut.mode
        ));
    }
    if !(scene.lut.scale > 0.0 && scene.lut.scale.is_finite()) {
        return Err(format!(
            "lut scale {} must be finite and > 0",
            scene.lut.scale
        ));
    }
    if scene.media.is_empty() || scene.media.len() > 254 {
        return Err(format!("{} media (expected 1 to 254)", scene.media.len()));
    }
    let channels: Vec<u32> = scene.media.iter().filter_map(|m| m.channel).collect();
    let c = channels.len();
    if channels.iter().enumerate().any(|(i, ch)| *ch as usize != i) {
        return Err(format!(
            "media channels {channels:?} are not 0..{c} in order"
        ));
    }
    let grid = Grid {
        origin: g.origin,
        voxel_size: g.voxel_size,
        dims: g.dims,
    };
    let [nx, ny, nz] = g.dims.map(|d| d as usize);

    let labels: Vec<u8> = tensor(&file, "labels", &[nz, ny, nx])?;
    if let Some(bad) = labels.iter().find(|l| **l as usize > scene.media.len()) {
        return Err(format!(
            "labels: value {bad} names no medium ({} media)",
            scene.media.len()
        ));
    }
    let s = shape_of(&file, "surface_voxels")?
        .first()
        .copied()
        .unwrap_or(0);
    if s == 0 {
        return Err("surface_voxels is empty".into());
    }
    let surface_voxels: Vec<u32> = tensor(&file, "surface_voxels", &[s])?;
    let mut seen = vec![false; grid.voxel_count()];
    for v in &surface_voxels {
        let v = *v as usize;
        if v >= seen.len() || seen[v] {
            return Err(format!(
                "surface_voxels: voxel {v} is out of range or repeated"
            ));
        }
        seen[v] = true;
    }
    let surface_points: Vec<[f32; 3]> = tensor(&file, "surface_points", &[s, 3])?;
    let surface_normals: Vec<[f32; 3]> = tensor(&file, "surface_normals", &[s, 3])?;
    if surface_points
        .iter()
        .chain(&surface_normals)
        .flatten()
        .any(|p| !p.is_finite())
    {
        return Err("surface_points or surface_normals: non-finite value".into());
    }
    let surface_medium: Vec<u32> = tensor(&file, "surface_medium", &[s])?;
    if surface_medium
        .iter()
        .any(|m| *m as usize >= scene.media.len())
    {
        return Err("surface_medium: index past the media".into());
    }
    let data = match scene.lut.mode {
        LutMode::Full => {
            let lut_view = file
                .tensor("lut")
                .map_err(|_| "no \"lut\" tensor".to_string())?;
            let pairs = pair_count(s);
            match lut_view.dtype() {
                Dtype::U16 => LutData::U16(tensor(&file, "lut", &[pairs, c])?),
                Dtype::U8 => LutData::U8(tensor(&file, "lut", &[pairs, c])?),
                other => return Err(format!("lut: dtype {other:?}, expected U16 or U8")),
            }
        }
        LutMode::Light => {
            if file.tensor("lut").is_ok() {
                return Err("a \"lut\" tensor in a light bake (lut mode \"light\")".into());
            }
            LutData::Light
        }
    };
    let v = shape_of(&file, "mesh_positions")?
        .first()
        .copied()
        .unwrap_or(0);
    let t = shape_of(&file, "mesh_triangles")?
        .first()
        .copied()
        .unwrap_or(0);
    let mesh = BakedMesh {
        positions: tensor(&file, "mesh_positions", &[v, 3])?,
        normals: tensor(&file, "mesh_normals", &[v, 3])?,
        triangles: tensor(&file, "mesh_triangles", &[t, 3])?,
        triangle_medium: tensor(&file, "triangle_medium", &[t])?,
        triangle_exterior: tensor(&file, "triangle_exterior", &[t])?,
    };
    if mesh
        .positions
        .iter()
        .chain(&mesh.normals)
        .flatten()
        .any(|x| !x.is_finite())
    {
        return Err("mesh_positions or mesh_normals: non-finite value".into());
    }
    if mesh.triangles.iter().flatten().any(|i| *i as usize >= v) {
        return Err("mesh_triangles: index past the vertices".into());
    }
    if mesh
        .triangle_medium
        .iter()
        .any(|m| *m as usize >= scene.media.len())
    {
        return Err("triangle_medium: index past the media".into());
    }
    let (method, res) = info
        .as_ref()
        .map_or((LutMethod::Dda, 0), |b| (b.method, b.res));
    Ok(Bake {
        grid,
        media: scene.media,
        labels,
        surface_voxels,
        surface_points,
        surface_normals,
        surface_medium,
        lut: Lut {
            surface_count: s,
            channels: c,
            scale: scene.lut.scale,
            data,
        },
        mesh,
        method,
        res,
        timings: BakeTimings::default(),
    })
}

fn shape_of(file: &SafeTensors, name: &str) -> std::result::Result<Vec<usize>, String> {
    file.tensor(name)
        .map(|t| t.shape().to_vec())
        .map_err(|_| format!("no \"{name}\" tensor"))
}

/// Copies a tensor out after checking its dtype (`T`'s) and shape.
fn tensor<T: Element>(
    file: &SafeTensors,
    name: &str,
    shape: &[usize],
) -> std::result::Result<Vec<T>, String> {
    let dtype = T::DTYPE;
    let view = file
        .tensor(name)
        .map_err(|_| format!("no \"{name}\" tensor"))?;
    if view.dtype() != dtype {
        return Err(format!(
            "{name}: dtype {:?}, expected {dtype:?}",
            view.dtype()
        ));
    }
    if view.shape() != shape {
        return Err(format!(
            "{name}: shape {:?}, expected {shape:?}",
            view.shape()
        ));
    }
    let bytes = view.data();
    if bytes.len() % std::mem::size_of::<T>() != 0 {
        return Err(format!(
            "{name}: {} bytes do not fit its shape",
            bytes.len()
        ));
    }
    // The file is little-endian, as is every target vnm supports; the copy also handles data
    // that is not aligned for `T` inside the file.
    Ok(bytemuck::pod_collect_to_vec(bytes))
}
