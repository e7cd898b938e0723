//! The bake on the GPU: exterior mesh, voxel-to-surface-id map, surface points, the LUT split
//! across storage buffers of at most the device's binding size, and the ray-march's volumes
//! (cell codes and the media's distance fields, [`crate::model::raymarch_field`]); and the opaque
//! surfaces around the object (their mesh and materials).

use wgpu::util::DeviceExt;

use crate::error::{Amount, Remedy, RenderError, Result};
use crate::gpu::opaque_textures::OpaqueTextures;
use crate::gpu::resources::GpuResource;
use bytemuck::Zeroable;

use crate::model::gpu_data::{
    GpuGrid, GpuLut, GpuOpaqueMaterial, GpuRaymarch, GpuVertex, SceneUniforms, MAX_MEDIA,
};
use crate::model::limits::LUT_BINDINGS;
use crate::model::opaque::OpaqueGeometry;
use crate::model::raymarch_field::RaymarchVolume;

/// GPU resources that depend only on the bake, and the bind group (group 1) that holds them,
/// built once at upload. Passes read them only through [`SceneGpu::bind_group`] and the mesh
/// accessors.
pub(crate) struct SceneGpu {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    uniforms: SceneUniforms,
    layout: wgpu::BindGroupLayout,
    bind_group: wgpu::BindGroup,
    /// The textures of group 1 before the LUT chunks: voxel ids, surface points and surface
    /// normals (its rows in order).
    views: [wgpu::TextureView; 3],
    /// The ray-march's cell codes and fields (the gather's group 2 binds them).
    raymarch_views: [wgpu::TextureView; 2],
    uniform_buffer: wgpu::Buffer,
    lut_chunks: Vec<wgpu::Buffer>,
    /// The light cell table's chunks, bound after the LUT's ([`Self::set_cell_table`]).
    cell_chunks: Vec<wgpu::Buffer>,
    /// The gather's count of taps that fell back to the ray-march (one u32).
    fallbacks: wgpu::Buffer,
    /// Largest bytes of one LUT binding on this device.
    max_binding: u64,
    resources: Vec<GpuResource>,
    /// The opaque surfaces around the object ([`Self::set_opaque`]); their materials hold one
    /// placeholder entry while there are none, so the ground pass can bind them.
    opaque: OpaqueBuffers,
    /// Their base-colour textures (group 1's last rows).
    opaque_textures: OpaqueTextures,
    /// The sums over the lights of a frame with several (`previous_*` of the gather, reflect and
    /// ground passes).
    light_sums: crate::gpu::light_sums::LightSums,
    /// The other translucent objects' coloured shadows on this one's frame.
    casters: crate::gpu::casters::CasterBindings,
}

/// A light bake's tau table on the GPU: its chunks and packing ([`SceneGpu::upload_tau_table`],
/// bound by [`SceneGpu::swap_tau_table`]).
pub(crate) struct BoundTable {
    chunks: Vec<wgpu::Buffer>,
    words_per_chunk: u32,
    chunk_count: u32,
    blocks_base: u32,
    entries_base: u32,
}

/// A light cell table on the GPU: its chunks and where the gather finds its parts
/// ([`SceneGpu::upload_cells`], bound by [`SceneGpu::swap_cells`]).
pub(crate) struct BoundCells {
    chunks: Vec<wgpu::Buffer>,
    grid: u32,
    reach: u32,
    side_ndc: f32,
    points_base: u32,
    shares_base: u32,
}

/// The opaque surfaces on the GPU.
struct OpaqueBuffers {
    /// Vertices and triangles; `None` without opaque surfaces.
    mesh: Option<(wgpu::Buffer, wgpu::Buffer, u32)>,
    materials: wgpu::Buffer,
}

impl OpaqueBuffers {
    fn new(device: &wgpu::Device, geometry: &OpaqueGeometry) -> Self {
        let init = |label: &str, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let mesh = (!geometry.is_empty()).then(|| {
            (
                init(
                    "vnm opaque vertices",
                    bytemuck::cast_slice(&geometry.vertices),
                    wgpu::BufferUsages::VERTEX,
                ),
                init(
                    "vnm opaque indices",
                    bytemuck::cast_slice(&geometry.indices),
                    wgpu::BufferUsages::INDEX,
                ),
                geometry.indices.len() as u32,
            )
        });
        let placeholder = [GpuOpaqueMaterial::zeroed()];
        let materials = if geometry.is_empty() {
            &placeholder[..]
        } else {
            &geometry.materials[..]
        };
        Self {
            mesh,
            materials: init(
                "vnm opaque materials",
                bytemuck::cast_slice(materials),
                wgpu::BufferUsages::STORAGE,
            ),
        }
    }
}

/// LUT words split into chunks of at most `max_binding` bytes, one buffer per binding
/// (placeholders past the last): the buffers, words per chunk and chunks in use.
fn lut_chunks(
    device: &wgpu::Device,
    bytes: &[u8],
    max_binding: u64,
    (what, remedies): (&str, &[Remedy]),
) -> Result<(Vec<wgpu::Buffer>, u64, u64)> {
    let total_words = bytes.len().div_ceil(4).max(1) as u64;
    let words_per_chunk = ((max_binding / 4) & !63).min(u32::MAX as u64 / 2).max(64);
    let chunk_count = total_words.div_ceil(words_per_chunk);
    if chunk_count > LUT_BINDINGS as u64 {
        return Err(RenderError::too_large(
            what,
            Amount::Bytes(bytes.len() as u64),
            Amount::Bytes(LUT_BINDINGS as u64 * words_per_chunk * 4),
            remedies,
        ));
    }
    let init = |label: &str, contents: &[u8]| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let mut chunks = Vec::with_capacity(LUT_BINDINGS);
    for c in 0..LUT_BINDINGS as u64 {
        let start = (c * words_per_chunk * 4) as usize;
        let end = (((c + 1) * words_per_chunk * 4) as usize).min(bytes.len());
        let buffer = if start < bytes.len() {
            let mut chunk = bytes[start..end].to_vec();
            chunk.resize(chunk.len().div_ceil(4) * 4, 0);
            init("vnm lut chunk", &chunk)
        } else {
            init("vnm lut placeholder", &[0u8; 4])
        };
        chunks.push(buffer);
    }
    Ok((chunks, words_per_chunk, chunk_count))
}

/// Width of the surface-point texture: id `i` at texel `(i % width, i / width)`.
pub(crate) const SURFACE_POINT_TEXTURE_WIDTH: u32 = 4096;

/// The GPU vertex list of the bake's mesh and the exterior triangles' indices: the shading
/// normals and media of [`vnm_bake::BakedMesh::shading_vertices`] (the ones the CPU reference
/// shades too) and [`vnm_bake::BakedMesh::exterior_indices`].
pub(crate) fn mesh_arrays(bake: &vnm_bake::Bake) -> Result<(Vec<GpuVertex>, Vec<u32>)> {
    let vertices = bake
        .mesh
        .shading_vertices()
        .map_err(|e| RenderError::InvalidBake(e.to_string()))?
        .into_iter()
        .map(|v| GpuVertex {
            position: v.position,
            normal: v.normal,
            medium: v.medium,
            uv: [0.0; 2],
        })
        .collect();
    Ok((vertices, bake.mesh.exterior_indices()))
}

impl SceneGpu {
    /// Uploads `bake`; `fields` gives its meshes' distance fields for the ray-march (asked once
    /// the bake has passed the cheap checks).
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bake: &vnm_bake::Bake,
        fields: impl FnOnce() -> Result<vnm_bake::MediumFields>,
    ) -> Result<Self> {
        let limits = device.limits();
        let max_binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        if limits.max_storage_buffers_per_shader_stage
            < crate::model::limits::REQUIRED_STORAGE_BUFFERS
        {
            return Err(RenderError::too_large(
                "the gather's storage buffers",
                Amount::Count(
                    u64::from(crate::model::limits::REQUIRED_STORAGE_BUFFERS),
                    "storage buffers per shader stage",
                ),
                Amount::Count(
                    u64::from(limits.max_storage_buffers_per_shader_stage),
                    "(this device's limit)",
                ),
                &[],
            ));
        }
        let (vertices, indices) = mesh_arrays(bake)?;
        // The bake of no translucent object (`Bake::empty`) draws nothing: every pass runs
        // with no object pixels, and its buffers hold one placeholder each.
        let nothing = bake.is_empty();
        if indices.is_empty() && !nothing {
            return Err(RenderError::InvalidBake(
                "the bake has no exterior triangle to render".into(),
            ));
        }
        if bake.media.len() >= MAX_MEDIA || bake.lut.channels >= MAX_MEDIA {
            return Err(RenderError::InvalidBake(format!(
                "more than {} media",
                MAX_MEDIA - 1
            )));
        }
        let init = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        if bake.surface_points.is_empty() && !nothing {
            return Err(RenderError::InvalidBake(
                "the bake has no surface voxel".into(),
            ));
        }

        // The LUT as u32 words, split into chunks of at most `max_binding` bytes; a light bake
        // has none until its first table is built.
        let (bytes, lut_bits, mode): (&[u8], u32, u32) = match &bake.lut.data {
            vnm_bake::LutData::U16(v) => {
                (bytemuck::cast_slice(v), 16, vnm_bake::LutMode::Full.index())
            }
            vnm_bake::LutData::U8(v) => (v, 8, vnm_bake::LutMode::Full.index()),
            vnm_bake::LutData::Light => (&[], 16, vnm_bake::LutMode::Light.index()),
        };
        let (lut_chunks, words_per_chunk, chunk_count) = lut_chunks(
            device,
            bytes,
            max_binding,
            ("the LUT", &[Remedy::LowerResolution]),
        )?;

        let [nx, ny, nz] = bake.grid.dims;
        let max3 = limits.max_texture_dimension_3d;
        if nx > max3 || ny > max3 || nz > max3 {
            return Err(RenderError::too_large(
                format!("the label volume ({nx}x{ny}x{nz})"),
                Amount::Count(u64::from(nx.max(ny).max(nz)), "texels a side"),
                Amount::Count(u64::from(max3), "texels a side"),
                &[Remedy::LowerResolution],
            ));
        }
        if bake.labels.len() != bake.grid.voxel_count() {
            return Err(RenderError::InvalidBake(
                "label count does not match the grid".into(),
            ));
        }
        let clock = std::time::Instant::now();
        let raymarch = RaymarchVolume::from_fields(bake, &fields()?);
        tracing::debug!("ray-march fields built in {:?}", clock.elapsed());
        let [cx, cy, cz] = raymarch.corner_dims();
        let field_depth = cz * raymarch.layers;
        if cx > max3 || cy > max3 || field_depth > max3 {
            return Err(RenderError::too_large(
                format!(
                    "the ray-march's distance fields ({cx}x{cy}x{cz} corners, {} layer(s) of four media)",
                    raymarch.layers
                ),
                Amount::Count(u64::from(field_depth), "texels deep"),
                Amount::Count(u64::from(max3), "texels a side"),
                &[Remedy::LowerResolution],
            ));
        }
        let volume = |label: &str, format, size, data: &[u8]| {
            crate::gpu::util::volume_with_data((device, queue), label, format, size, data)
        };
        let raymarch_cells = volume(
            "vnm raymarch cells",
            wgpu::TextureFormat::R16Uint,
            [nx, ny, nz],
            bytemuck::cast_slice(&raymarch.cells),
        );
        let raymarch_field = volume(
            "vnm raymarch field",
            wgpu::TextureFormat::Rgba16Uint,
            [cx, cy, field_depth],
            bytemuck::cast_slice(&raymarch.field),
        );
        let voxel_ids = volume(
            "vnm voxel ids",
            wgpu::TextureFormat::R32Uint,
            [nx, ny, nz],
            bytemuck::cast_slice(&bake.voxel_surface_ids()),
        );
        let s = bake.surface_points.len() as u32;
        let width = s.clamp(1, SURFACE_POINT_TEXTURE_WIDTH);
        let height = s.div_ceil(width).max(1);
        if height > limits.max_texture_dimension_2d {
            return Err(RenderError::too_large(
                format!("the {s} surface points' texture ({width} texels wide)"),
                Amount::Count(u64::from(height), "rows"),
                Amount::Count(u64::from(limits.max_texture_dimension_2d), "rows"),
                &[Remedy::LowerResolution],
            ));
        }
        // Surface points and their outward normals, texel (id % width, id / width).
        let per_surface_voxel = |label: &str, values: &[[f32; 3]], w: f32| {
            let mut texels = vec![[0.0f32; 4]; (width * height) as usize];
            for (t, v) in texels.iter_mut().zip(values) {
                *t = [v[0], v[1], v[2], w];
            }
            device.create_texture_with_data(
                queue,
                &crate::gpu::util::texture_2d(
                    label,
                    (width, height),
                    wgpu::TextureFormat::Rgba32Float,
                    wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    &[],
                ),
                wgpu::util::TextureDataOrder::LayerMajor,
                bytemuck::cast_slice(&texels),
            )
        };
        if bake.surface_normals.len() != bake.surface_points.len() {
            return Err(RenderError::InvalidBake(
                "surface normal count does not match the surface points".into(),
            ));
        }
        let surface_point_texture =
            per_surface_voxel("vnm surface points", &bake.surface_points, 1.0);
        let surface_normal_texture =
            per_surface_voxel("vnm surface normals", &bake.surface_normals, 0.0);
        let uniforms = SceneUniforms {
            grid: GpuGrid::of(bake),
            lut: GpuLut {
                channels: bake.lut.channels as u32,
                bits: lut_bits,
                words_per_chunk: words_per_chunk as u32,
                chunk_count: chunk_count as u32,
                scale: bake.lut.scale,
                mode,
                ..Zeroable::zeroed()
            },
            raymarch: GpuRaymarch {
                media: raymarch.media,
                layers: raymarch.layers,
                ..Zeroable::zeroed()
            },
        };
        let uniform_buffer = init(
            "vnm scene uniforms",
            bytemuck::bytes_of(&uniforms),
            wgpu::BufferUsages::UNIFORM,
        );
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let views = [
            view(&voxel_ids),
            view(&surface_point_texture),
            view(&surface_normal_texture),
        ];
        let raymarch_views = [view(&raymarch_cells), view(&raymarch_field)];
        let layout = crate::program::bindings::scene_group().create_layout(device);
        let opaque_textures = OpaqueTextures::new(device, queue, &OpaqueGeometry::default());
        let bind_group = scene_bind_group(
            device,
            &layout,
            &uniform_buffer,
            &views,
            &lut_chunks,
            &opaque_textures,
        );
        let fallbacks = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("vnm tau fallbacks"),
            size: 4,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let placeholder = (vec![GpuVertex::zeroed()], vec![0u32; 3]);
        let (vertex_data, index_data) = match vertices.is_empty() || indices.is_empty() {
            true => (&placeholder.0, &placeholder.1),
            false => (&vertices, &indices),
        };
        let vertices = init(
            "vnm vertices",
            bytemuck::cast_slice(vertex_data),
            wgpu::BufferUsages::VERTEX,
        );
        let indices_buffer = init(
            "vnm exterior indices",
            bytemuck::cast_slice(index_data),
            wgpu::BufferUsages::INDEX,
        );
        let mut resources = vec![
            GpuResource::buffer("vnm vertices", &vertices),
            GpuResource::buffer("vnm exterior indices", &indices_buffer),
            GpuResource::buffer("vnm scene uniforms", &uniform_buffer),
            GpuResource::texture("vnm voxel ids", &voxel_ids),
            GpuResource::texture("vnm raymarch cells", &raymarch_cells),
            GpuResource::texture("vnm raymarch field", &raymarch_field),
            GpuResource::texture("vnm surface points", &surface_point_texture),
            GpuResource::texture("vnm surface normals", &surface_normal_texture),
            GpuResource::buffer("vnm tau fallbacks", &fallbacks),
        ];
        resources.extend(lut_resources(&lut_chunks));
        Ok(Self {
            vertices,
            index_count: indices.len() as u32,
            indices: indices_buffer,
            uniforms,
            layout,
            bind_group,
            views,
            uniform_buffer,
            lut_chunks,
            cell_chunks: Vec::new(),
            fallbacks,
            max_binding,
            resources,
            opaque: OpaqueBuffers::new(device, &OpaqueGeometry::default()),
            opaque_textures,
            raymarch_views,
            light_sums: crate::gpu::light_sums::LightSums::new(device),
            casters: crate::gpu::casters::CasterBindings::new(device),
        })
    }

    /// The other translucent objects' coloured shadows on this frame.
    pub(crate) fn casters(&self) -> &crate::gpu::casters::CasterBindings {
        &self.casters
    }

    /// The other translucent objects' coloured shadows, to set them.
    pub(crate) fn casters_mut(&mut self) -> &mut crate::gpu::casters::CasterBindings {
        &mut self.casters
    }

    /// The sums over a frame's lights.
    pub(crate) fn light_sums(&self) -> &crate::gpu::light_sums::LightSums {
        &self.light_sums
    }

    /// The sums over a frame's lights, to resize them.
    pub(crate) fn light_sums_mut(&mut self) -> &mut crate::gpu::light_sums::LightSums {
        &mut self.light_sums
    }

    /// Uploads the opaque surfaces around the object, replacing any before (their textures only
    /// where the images changed).
    pub(crate) fn set_opaque(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &OpaqueGeometry,
    ) {
        self.opaque = OpaqueBuffers::new(device, geometry);
        if self.opaque_textures.update(device, queue, geometry) {
            self.rebind(device);
        }
    }

    /// The opaque surfaces' materials (one zeroed placeholder without them).
    pub(crate) fn opaque_materials(&self) -> &wgpu::Buffer {
        &self.opaque.materials
    }

    /// The opaque surfaces' buffers as GPU resources (for `--stats`).
    pub(crate) fn opaque_resources(&self) -> Vec<GpuResource> {
        let mut out = vec![GpuResource::buffer(
            "vnm opaque materials",
            &self.opaque.materials,
        )];
        if let Some((vertices, indices, _)) = &self.opaque.mesh {
            out.push(GpuResource::buffer("vnm opaque vertices", vertices));
            out.push(GpuResource::buffer("vnm opaque indices", indices));
        }
        out.extend(self.opaque_textures.resources());
        out
    }

    /// Replaces a light bake's LUT chunks with a new light-space tau table (the uniforms and
    /// bind group follow). Refused when the table does not fit the storage bindings.
    pub(crate) fn set_tau_table(
        &mut self,
        device: &wgpu::Device,
        packed: &PackedTable,
    ) -> Result<()> {
        let table = self.upload_tau_table(device, packed)?;
        self.swap_tau_table(device, table);
        Ok(())
    }

    /// Uploads `packed` as a light-space tau table to bind later ([`Self::swap_tau_table`]).
    /// Refused when it does not fit the storage bindings.
    pub(crate) fn upload_tau_table(
        &self,
        device: &wgpu::Device,
        packed: &PackedTable,
    ) -> Result<BoundTable> {
        let (chunks, words_per_chunk, chunk_count) = lut_chunks(
            device,
            bytemuck::cast_slice(&packed.words),
            self.max_binding,
            ("the light-space tau table", TAU_TABLE_REMEDIES),
        )?;
        Ok(BoundTable {
            chunks,
            words_per_chunk: words_per_chunk as u32,
            chunk_count: chunk_count as u32,
            blocks_base: packed.blocks_base,
            entries_base: packed.entries_base,
        })
    }

    /// Binds a light bake's tau table `table` in the LUT's bindings and returns the one bound
    /// before: a frame's lights swap their tables in and out without uploading them again.
    /// A cell table that no longer fits beside it is unbound (the renderer sees it,
    /// `cells_bound`, and builds it again or reports that it cannot).
    pub(crate) fn swap_tau_table(
        &mut self,
        device: &wgpu::Device,
        table: BoundTable,
    ) -> BoundTable {
        if table.chunk_count as usize + self.cell_chunks.len() > LUT_BINDINGS {
            self.cell_chunks.clear();
        }
        let lut = &mut self.uniforms.lut;
        let before = BoundTable {
            chunks: std::mem::replace(&mut self.lut_chunks, table.chunks),
            words_per_chunk: lut.words_per_chunk,
            chunk_count: lut.chunk_count,
            blocks_base: lut.blocks_base,
            entries_base: lut.entries_base,
        };
        lut.words_per_chunk = table.words_per_chunk;
        lut.chunk_count = table.chunk_count;
        lut.blocks_base = table.blocks_base;
        lut.entries_base = table.entries_base;
        self.resources.retain(|r| !r.tau_table);
        self.resources.extend(lut_resources(&self.lut_chunks));
        self.rebind(device);
        before
    }

    /// Binds `cells` (a light cell table, [`crate::tables::cell_table`]'s layout) in the LUT bindings
    /// after the LUT's own, or unbinds the one there with `None`. Fails when the LUT leaves too
    /// few bindings free.
    pub(crate) fn set_cell_table(
        &mut self,
        device: &wgpu::Device,
        cells: Option<&PackedCells>,
    ) -> Result<()> {
        match cells
            .map(|packed| self.upload_cells(device, packed))
            .transpose()
        {
            Ok(bound) => {
                self.swap_cells(device, bound);
                Ok(())
            }
            Err(e) => {
                self.swap_cells(device, None);
                Err(e)
            }
        }
    }

    /// Uploads `packed` as a cell table to bind later ([`Self::swap_cells`]). Fails when the
    /// LUT leaves too few bindings free for it.
    pub(crate) fn upload_cells(
        &self,
        device: &wgpu::Device,
        packed: &PackedCells,
    ) -> Result<BoundCells> {
        let lut = &self.uniforms.lut;
        let per = lut.words_per_chunk as usize;
        let free = LUT_BINDINGS - lut.chunk_count as usize;
        let needed = packed.words.len().div_ceil(per);
        if needed > free {
            return Err(RenderError::too_large(
                format!(
                    "the light cell table ({:.1} MiB) beside the LUT",
                    packed.words.len() as f64 * 4.0 / 1048576.0
                ),
                Amount::Count(needed as u64, "storage bindings"),
                Amount::Count(free as u64, "bindings the LUT leaves free"),
                CELL_TABLE_REMEDIES,
            ));
        }
        let chunks = packed
            .words
            .chunks(per)
            .map(|words| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("vnm light cells"),
                    contents: bytemuck::cast_slice(words),
                    usage: wgpu::BufferUsages::STORAGE,
                })
            })
            .collect();
        Ok(BoundCells {
            chunks,
            grid: packed.grid,
            reach: packed.reach,
            side_ndc: packed.side_ndc,
            points_base: packed.points_base,
            shares_base: packed.shares_base,
        })
    }

    /// Binds `cells` (`None`: no cell table) and returns the table bound before, if any: a
    /// frame's lights swap their tables in and out without uploading them again.
    pub(crate) fn swap_cells(
        &mut self,
        device: &wgpu::Device,
        cells: Option<BoundCells>,
    ) -> Option<BoundCells> {
        let lut = &mut self.uniforms.lut;
        let before = (!self.cell_chunks.is_empty()).then(|| BoundCells {
            chunks: std::mem::take(&mut self.cell_chunks),
            grid: lut.cell_grid,
            reach: lut.cell_reach,
            side_ndc: lut.cell_side_ndc,
            points_base: lut.cell_points_base,
            shares_base: lut.cell_shares_base,
        });
        (
            lut.cell_chunk,
            lut.cell_grid,
            lut.cell_reach,
            lut.cell_side_ndc,
        ) = (0, 0, 0, 0.0);
        if let Some(c) = cells {
            self.cell_chunks = c.chunks;
            lut.cell_chunk = lut.chunk_count;
            lut.cell_grid = c.grid;
            lut.cell_reach = c.reach;
            lut.cell_side_ndc = c.side_ndc;
            lut.cell_points_base = c.points_base;
            lut.cell_shares_base = c.shares_base;
        }
        self.rebind(device);
        before
    }

    /// Whether a light cell table is bound ([`Self::set_cell_table`]; a new light-space tau
    /// table that leaves it no room unbinds it).
    pub(crate) fn cells_bound(&self) -> bool {
        !self.cell_chunks.is_empty()
    }

    /// Writes the uniforms and makes group 1 again: the LUT's chunks, the cell table's after
    /// them, placeholders past those.
    fn rebind(&mut self, device: &wgpu::Device) {
        let lut = &mut self.uniforms.lut;
        if self.cell_chunks.is_empty() {
            // `cell_grid` 0: the gather reads no cell table.
            (lut.cell_chunk, lut.cell_grid) = (0, 0);
        } else {
            lut.cell_chunk = lut.chunk_count;
        }
        self.uniform_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vnm scene uniforms"),
            contents: bytemuck::bytes_of(&self.uniforms),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let first = self.uniforms.lut.chunk_count as usize;
        let chunks: Vec<wgpu::Buffer> = (0..LUT_BINDINGS)
            .map(|b| match b.checked_sub(first) {
                Some(c) if c < self.cell_chunks.len() => self.cell_chunks[c].clone(),
                _ => self.lut_chunks[b].clone(),
            })
            .collect();
        self.bind_group = scene_bind_group(
            device,
            &self.layout,
            &self.uniform_buffer,
            &self.views,
            &chunks,
            &self.opaque_textures,
        );
        self.resources.retain(|r| r.name != "vnm light cells");
        self.resources.extend(
            self.cell_chunks
                .iter()
                .map(|b| GpuResource::buffer("vnm light cells", b)),
        );
    }

    /// The ray-march volume the gather binds as `name` (`raymarch_cells`, `raymarch_field`).
    pub(crate) fn raymarch_view(&self, name: &str) -> Option<&wgpu::TextureView> {
        match name {
            "raymarch_cells" => Some(&self.raymarch_views[0]),
            "raymarch_field" => Some(&self.raymarch_views[1]),
            _ => None,
        }
    }

    /// The gather's fallback counter (one u32, cleared before each gather).
    pub(crate) fn fallbacks(&self) -> &wgpu::Buffer {
        &self.fallbacks
    }

    /// The most bytes the LUT bindings can hold on this device.
    pub(crate) fn max_lut_bytes(&self) -> u64 {
        let words_per_chunk = ((self.max_binding / 4) & !63)
            .min(u32::MAX as u64 / 2)
            .max(64);
        LUT_BINDINGS as u64 * words_per_chunk * 4
    }
}

/// What makes a light-space tau table smaller: fewer texels, fewer pairs under the kernel.
pub(crate) const TAU_TABLE_REMEDIES: &[Remedy] = &[Remedy::SmallerLightMap, Remedy::SmallerRadius];
/// What makes a light cell table smaller, or avoids it.
pub(crate) const CELL_TABLE_REMEDIES: &[Remedy] = &[Remedy::SmallerRadius, Remedy::SmoothLookup];

/// A light-space tau table packed as the gather reads it (`table_tau` in shaders/lut.wgsl): a
/// row directory, then 32-id presence blocks, then the pairs' u16 lengths two to a word.
pub(crate) struct PackedTable {
    pub(crate) words: Vec<u32>,
    /// Word index of the first presence block.
    pub(crate) blocks_base: u32,
    /// Word index of the first pair's lengths.
    pub(crate) entries_base: u32,
}

/// A light cell table packed as the gather reads it (`cells_for_pixel` in shaders/gather.wgsl):
/// a row word per cell, six point words per cell, then the shares two to a word.
pub(crate) struct PackedCells {
    pub(crate) words: Vec<u32>,
    /// Word index of the first cell's entry and exit points.
    pub(crate) points_base: u32,
    /// Word index of the first share.
    pub(crate) shares_base: u32,
    /// Cells per side of the table's light-NDC square.
    pub(crate) grid: u32,
    /// In-cell offsets each row holds, per side of the centre.
    pub(crate) reach: u32,
    /// Side of a cell in light NDC.
    pub(crate) side_ndc: f32,
}

fn lut_resources(chunks: &[wgpu::Buffer]) -> impl Iterator<Item = GpuResource> + '_ {
    chunks
        .iter()
        .map(|b| GpuResource::buffer("vnm lut chunk", b).in_tau_table())
}

/// Group 1 from its resources, in the rows of [`crate::program::bindings::scene_group`].
fn scene_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniforms: &wgpu::Buffer,
    views: &[wgpu::TextureView; 3],
    lut_chunks: &[wgpu::Buffer],
    textures: &OpaqueTextures,
) -> wgpu::BindGroup {
    let mut resources = vec![uniforms.as_entire_binding()];
    resources.extend(views.iter().map(wgpu::BindingResource::TextureView));
    resources.extend(lut_chunks.iter().map(|b| b.as_entire_binding()));
    resources.extend([
        wgpu::BindingResource::TextureView(&textures.view),
        wgpu::BindingResource::Sampler(&textures.sampler),
        textures.words.as_entire_binding(),
    ]);
    crate::program::bindings::scene_group().create_group(device, layout, resources)
}

impl SceneGpu {
    /// Every buffer and texture it holds.
    pub(crate) fn resources(&self) -> &[GpuResource] {
        &self.resources
    }

    /// The layout of group 1 (shared by every pipeline that reads the scene).
    pub(crate) fn layout(&self) -> &wgpu::BindGroupLayout {
        &self.layout
    }

    /// Group 1: scene uniforms, voxel ids, surface points and normals, LUT chunks, the opaque
    /// surfaces' textures.
    pub(crate) fn bind_group(&self) -> &wgpu::BindGroup {
        &self.bind_group
    }

    /// What the shaders read as `scene`.
    pub(crate) fn uniforms(&self) -> &SceneUniforms {
        &self.uniforms
    }

    /// Draws the exterior triangles (vertex buffer 0, the bound pipeline's `VertexIn`); none
    /// for the bake of no translucent object.
    pub(crate) fn draw_exterior(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.index_count == 0 {
            return;
        }
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }

    /// Draws the opaque surfaces' triangles, if any (vertex buffer 0, as
    /// [`Self::draw_exterior`]).
    pub(crate) fn draw_opaque(&self, pass: &mut wgpu::RenderPass<'_>, instances: u32) {
        if let Some((vertices, indices, count)) = &self.opaque.mesh {
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..*count, 0, 0..instances);
        }
    }
}
