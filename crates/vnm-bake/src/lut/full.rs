//! The full LUT (`--lut full`): every pair of surface voxels, in parallel, by either method.

use glam::DVec3;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::dda::dda_lengths;
use super::exact::Scratch;
use super::pairs::{inner_points, lut_tracer};
use super::quantize::quantize_lengths;
use crate::grid::Grid;
use crate::options::BakeOptions;
use crate::table::{pair_count, Lut, LutData, LutFormat, LutMethod};
use crate::trace::MeshTracer;

/// What the LUT computation needs to know about the scene.
pub(crate) struct LutInputs<'a> {
    /// The voxel grid.
    pub(crate) grid: &'a Grid,
    /// Voxel labels.
    pub(crate) labels: &'a [u8],
    /// LUT channel of each medium (`None` for void).
    pub(crate) channel_of_medium: &'a [Option<u32>],
    /// All meshes, for the exact method.
    pub(crate) meshes: &'a MeshTracer,
    /// Linear index of each surface voxel.
    pub(crate) surface_voxels: &'a [u32],
    /// Endpoints of the surface voxels.
    pub(crate) points: &'a [DVec3],
    /// Outward unit normals at the endpoints.
    pub(crate) normals: &'a [DVec3],
    /// Medium on the solid side at each endpoint.
    pub(crate) point_media: &'a [u32],
}

/// Computes the whole LUT in parallel, with a progress bar when `progress` is set.
pub(crate) fn compute_lut(inputs: &LutInputs, options: &BakeOptions) -> Lut {
    let (method, format, progress) = (options.method, options.format, options.progress);
    let s = inputs.points.len();
    let channels = inputs.channel_of_medium.iter().flatten().count();
    let scale = format.scale_for(inputs.grid.diagonal());
    let bar = if progress {
        let bar = ProgressBar::new(pair_count(s) as u64);
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {per_sec} eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_message(format!("{method} LUT"));
        bar
    } else {
        ProgressBar::hidden()
    };
    let label_channel: Vec<Option<u32>> = std::iter::once(None)
        .chain(inputs.channel_of_medium.iter().copied())
        .collect();
    let tracer = lut_tracer(
        inputs.meshes,
        inputs.channel_of_medium,
        inputs.grid,
        method == LutMethod::Exact,
    );
    let sink = options.progress_sink.as_deref();
    if let Some(sink) = sink {
        sink.start(pair_count(s) as u64);
    }
    // DDA: a surface voxel belongs to the medium on the solid side of its surface, whatever owns
    // its centre, so that a segment along a face runs inside the medium as it does for `exact`.
    let mut dda_labels = inputs.labels.to_vec();
    for (voxel, medium) in inputs.surface_voxels.iter().zip(inputs.point_media) {
        dda_labels[*voxel as usize] = *medium as u8 + 1;
    }
    let inner = inner_points(inputs.grid, inputs.points, inputs.normals);

    let mut rows = vec![0u16; pair_count(s) * channels];
    // One slice per j: the pairs (0..=j, j).
    let mut row_slices: Vec<&mut [u16]> = Vec::with_capacity(s);
    let mut rest = &mut rows[..];
    for j in 0..s {
        let (head, tail) = rest.split_at_mut((j + 1) * channels);
        row_slices.push(head);
        rest = tail;
    }
    row_slices.par_iter_mut().enumerate().for_each_init(
        || (vec![0.0f64; channels], Scratch::default()),
        |(lengths, scratch), (j, out)| {
            let b = inputs.points[j];
            for i in 0..=j {
                let a = inputs.points[i];
                lengths.iter_mut().for_each(|l| *l = 0.0);
                match method {
                    LutMethod::Dda => {
                        dda_lengths(inputs.grid, &dda_labels, &label_channel, a, b, lengths)
                    }
                    LutMethod::Exact => tracer.lengths_between(
                        inner[i],
                        inner[j],
                        [i, j].map(|k| Some(Some(inputs.point_media[k] as usize))),
                        lengths,
                        scratch,
                    ),
                }
                let cell = &mut out[i * channels..(i + 1) * channels];
                quantize_lengths(lengths, a.distance(b), scale, format, cell);
            }
            bar.inc(j as u64 + 1);
            if let Some(sink) = sink {
                sink.add(j as u64 + 1);
            }
        },
    );
    bar.finish_and_clear();
    let data = match format {
        LutFormat::U16 => LutData::U16(rows),
        LutFormat::U8 => LutData::U8(rows.into_iter().map(|v| v as u8).collect()),
    };
    Lut {
        surface_count: s,
        channels,
        scale: scale as f32,
        data,
    }
}
