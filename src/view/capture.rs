//! Window screenshots: the UI is drawn a second time into an offscreen
//! texture that can be copied to a buffer, read back and written as PNG.

use anyhow::Context as _;
use pixels::wgpu;
use std::path::Path;

/// An offscreen copy of one frame of the window, in flight on the GPU.
pub struct Capture {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
    bgra: bool,
}

impl Capture {
    /// A capture target of `width` x `height` physical pixels in `format`
    /// (the window surface's format, so the egui pipeline can draw into it).
    pub fn new(device: &wgpu::Device, width: u32, height: u32, format: wgpu::TextureFormat) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("kinema_capture"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * 4).div_ceil(align) * align;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("kinema_capture_readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let bgra = matches!(format, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb);
        Capture { texture, view, buffer, width, height, padded_row, bgra }
    }

    /// The view to draw the frame into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Records the copy of the drawn texture into the readback buffer.
    pub fn copy(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d { width: self.width, height: self.height, depth_or_array_layers: 1 },
        );
    }

    /// Waits for the GPU (after the frame was submitted) and returns the
    /// frame as RGBA8.
    ///
    /// # Errors
    /// When the buffer cannot be mapped or the device is lost.
    pub fn read(self, device: &wgpu::Device) -> anyhow::Result<image::RgbaImage> {
        let slice = self.buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::Wait { submission_index: None, timeout: None })
            .context("waiting for the GPU to finish the screenshot")?;
        rx.recv().context("screenshot readback was dropped")?.context("cannot map the screenshot buffer")?;
        let data = slice.get_mapped_range();
        let row = (self.width * 4) as usize;
        let mut rgba = Vec::with_capacity(row * self.height as usize);
        for line in data.chunks(self.padded_row as usize).take(self.height as usize) {
            rgba.extend_from_slice(&line[..row]);
        }
        drop(data);
        if self.bgra {
            rgba.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
        }
        rgba.chunks_exact_mut(4).for_each(|p| p[3] = 255);
        image::RgbaImage::from_raw(self.width, self.height, rgba).context("screenshot size mismatch")
    }
}

/// Writes `image` to `path` as PNG (best compression), creating missing
/// parent folders.
///
/// # Errors
/// When the folder cannot be created or the file cannot be written.
pub fn save_png(image: &image::RgbaImage, path: &Path) -> anyhow::Result<()> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let file = std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let encoder =
        PngEncoder::new_with_quality(std::io::BufWriter::new(file), CompressionType::Best, FilterType::Adaptive);
    image.write_with_encoder(encoder).with_context(|| format!("cannot write {}", path.display()))
}
