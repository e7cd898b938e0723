//! Screenshots of the window (egui's `ViewportCommand::Screenshot`): the whole window or the 3D
//! view cropped out of it, saved as PNG.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::Arc;

/// A rectangle in physical pixels: `[x0, y0, x1, y1]`.
pub(crate) type PixelRect = [u32; 4];

/// A screenshot on its way: the integration calls back after the next painted frame.
pub(crate) struct PendingShot {
    /// Where it is saved.
    pub(crate) path: PathBuf,
    result: Receiver<anyhow::Result<(u32, u32)>>,
}

impl PendingShot {
    /// Asks for a screenshot of the next frame, saved to `path`, cropped to `crop` if given.
    pub(crate) fn request(ctx: &egui::Context, path: PathBuf, crop: Option<PixelRect>) -> Self {
        let (tx, rx) = mpsc::channel();
        let target = path.clone();
        let repaint = ctx.clone();
        ctx.request_screenshot(move |image| {
            let _ = tx.send(save(&image, crop, &target));
            repaint.request_repaint();
        });
        ctx.request_repaint();
        Self { path, result: rx }
    }

    /// `Some(Ok((width, height)))` once saved.
    pub(crate) fn poll(&self) -> Option<anyhow::Result<(u32, u32)>> {
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err(anyhow::anyhow!(
                "the window system returned no screenshot"
            ))),
        }
    }
}

/// Saves `image` (cropped to `crop`, clamped to the image) as PNG.
fn save(
    image: &Arc<egui::ColorImage>,
    crop: Option<PixelRect>,
    path: &Path,
) -> anyhow::Result<(u32, u32)> {
    let [w, h] = image.size;
    let [x0, y0, x1, y1] = crop.unwrap_or([0, 0, w as u32, h as u32]);
    let (x0, x1) = ((x0 as usize).min(w), (x1 as usize).min(w));
    let (y0, y1) = ((y0 as usize).min(h), (y1 as usize).min(h));
    if x1 <= x0 || y1 <= y0 {
        anyhow::bail!("the region to save is empty");
    }
    let mut rgba = Vec::with_capacity((x1 - x0) * (y1 - y0) * 4);
    for y in y0..y1 {
        for p in &image.pixels[y * w + x0..y * w + x1] {
            rgba.extend_from_slice(&[p.r(), p.g(), p.b(), 255]);
        }
    }
    let (ow, oh) = ((x1 - x0) as u32, (y1 - y0) as u32);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("{}: cannot create the folder: {e}", dir.display()))?;
    }
    image::save_buffer(path, &rgba, ow, oh, image::ColorType::Rgba8)
        .map_err(|e| anyhow::anyhow!("{}: cannot save the screenshot: {e}", path.display()))?;
    Ok((ow, oh))
}

/// A new file name in the current folder, `vnm-<what>-<unix seconds>.png`.
pub(crate) fn default_path(what: &str) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    PathBuf::from(format!("vnm-{what}-{secs}.png"))
}
