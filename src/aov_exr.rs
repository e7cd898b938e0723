//! The multi-channel AOV OpenEXR of `vnm render --aov` (linear, full float; docs/AOV.md).

use std::path::Path;

use anyhow::Context;
use exr::prelude::*;
use vnm_render::{AovPixel, Aovs};

/// The names of the channels `vnm render --aov` writes, in the order of their values per pixel
/// (the file itself lists them sorted, as OpenEXR requires); documented in docs/AOV.md.
pub const CHANNELS: [&str; 33] = [
    "R",
    "G",
    "B",
    "P.X",
    "P.Y",
    "P.Z",
    "N.X",
    "N.Y",
    "N.Z",
    "mask",
    "surface_id",
    "tau.R",
    "tau.G",
    "tau.B",
    "T.R",
    "T.G",
    "T.B",
    "reflect.R",
    "reflect.G",
    "reflect.B",
    "transmit.R",
    "transmit.G",
    "transmit.B",
    "object_id",
    "V.X",
    "V.Y",
    "V.Z",
    "view_tau.R",
    "view_tau.G",
    "view_tau.B",
    "see_through.R",
    "see_through.G",
    "see_through.B",
];

/// The values of one pixel, in the order of [`CHANNELS`].
fn channel_values(p: &AovPixel) -> [f32; 33] {
    let [r, g, b] = p.radiance;
    let [px, py, pz] = p.position;
    let [nx, ny, nz] = p.normal;
    let [tr, tg, tb] = p.centre_tau;
    let [t_r, t_g, t_b] = p.transmittance;
    let [rr, rg, rb] = p.reflect;
    let [lr, lg, lb] = p.transmit;
    let [vx, vy, vz] = p.view_dir;
    let [vtr, vtg, vtb] = p.view_tau;
    let [sr, sg, sb] = p.see_through;
    [
        r,
        g,
        b,
        px,
        py,
        pz,
        nx,
        ny,
        nz,
        p.mask,
        p.surface_id,
        tr,
        tg,
        tb,
        t_r,
        t_g,
        t_b,
        rr,
        rg,
        rb,
        lr,
        lg,
        lb,
        p.object_id,
        vx,
        vy,
        vz,
        vtr,
        vtg,
        vtb,
        sr,
        sg,
        sb,
    ]
}

/// Writes `aovs` to `path` as one layer of 33 f32 channels.
pub(crate) fn write_aov_exr(path: &Path, aovs: &Aovs) -> anyhow::Result<()> {
    let values: Vec<[f32; 33]> = aovs.pixels.iter().map(channel_values).collect();
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = CHANNELS
        .iter()
        .enumerate()
        .map(|(c, name)| {
            AnyChannel::new(
                *name,
                FlatSamples::F32(values.iter().map(|v| v[c]).collect()),
            )
        })
        .collect();
    let layer = Layer::new(
        (aovs.width as usize, aovs.height as usize),
        LayerAttributes::named("vnm"),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels),
    );
    Image::from_layer(layer)
        .write()
        .to_file(path)
        .with_context(|| format!("writing {}", path.display()))
}
