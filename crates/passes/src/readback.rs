//! Copying textures and buffers back to the CPU (blocking): for headless output, tests and
//! the inspector's pixel probe; [`TextureCopy`] also for reads that must not block.

use glam::{Vec3, Vec4};

use crate::error::OutputError;

/// Row pitch of texture-to-buffer copies.
const ROW_ALIGN: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// Submits `encoder`, maps `buffer` and returns its bytes.
fn finish_and_map(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    encoder: wgpu::CommandEncoder,
    buffer: &wgpu::Buffer,
    what: &'static str,
) -> Result<Vec<u8>, OutputError> {
    queue.submit([encoder.finish()]);
    let (sender, receiver) = std::sync::mpsc::channel();
    buffer.slice(..).map_async(wgpu::MapMode::Read, move |result| {
        // The receiver lives until `recv` below returns; a failed send cannot happen.
        let _ = sender.send(result);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|err| OutputError::Readback { what, message: err.to_string() })?;
    receiver
        .recv()
        .map_err(|err| OutputError::Readback { what, message: err.to_string() })?
        .map_err(|err| OutputError::Readback { what, message: err.to_string() })?;
    let bytes = buffer
        .slice(..)
        .get_mapped_range()
        .map_err(|err| OutputError::Readback { what, message: err.to_string() })?
        .to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// A copy of mip 0 of a 2D texture into a mappable buffer, encoded but not yet read: the
/// blocking [`read_texture_bytes`] waits for it; the web build, which may not block, maps
/// [`Self::buffer`] itself and calls [`Self::unpack`] once the mapping arrives.
#[derive(Debug)]
pub struct TextureCopy {
    /// The staging buffer (`MAP_READ`), rows padded to 256 bytes.
    pub buffer: wgpu::Buffer,
    row: u32,
    padded: u32,
    height: u32,
}

impl TextureCopy {
    /// Encodes the copy of `texture` into `encoder`.
    ///
    /// # Errors
    /// [`OutputError::Readback`] when the format has no plain texel size.
    pub fn encode(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        what: &'static str,
    ) -> Result<Self, OutputError> {
        let texel = texture.format().block_copy_size(None).ok_or(OutputError::Readback {
            what,
            message: format!("format {:?} cannot be copied as a whole", texture.format()),
        })?;
        let (width, height) = (texture.width(), texture.height());
        let row = width * texel;
        let padded = row.div_ceil(ROW_ALIGN) * ROW_ALIGN;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback::staging"),
            size: u64::from(padded) * u64::from(height),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        Ok(Self { buffer, row, padded, height })
    }

    /// The texels, tightly packed row-major (row 0 at the top), from the mapped buffer's
    /// bytes.
    #[must_use]
    pub fn unpack(&self, mapped: &[u8]) -> Vec<u8> {
        let mut tight = Vec::with_capacity(self.row as usize * self.height as usize);
        for y in 0..self.height as usize {
            let start = y * self.padded as usize;
            tight.extend_from_slice(&mapped[start..start + self.row as usize]);
        }
        tight
    }
}

/// The texels of mip 0 of a 2D `texture`, tightly packed row-major (row 0 at the top).
///
/// # Errors
/// [`OutputError::Readback`] when mapping fails or the format has no plain texel size.
pub fn read_texture_bytes(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    what: &'static str,
) -> Result<Vec<u8>, OutputError> {
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback::encoder") });
    let copy = TextureCopy::encode(device, &mut encoder, texture, what)?;
    let bytes = finish_and_map(device, queue, encoder, &copy.buffer, what)?;
    Ok(copy.unpack(&bytes))
}

/// An `Rgba32Float` texture as `Vec4`s.
///
/// # Errors
/// As [`read_texture_bytes`]; also when the texture is not `Rgba32Float`.
pub fn read_rgba32f(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    what: &'static str,
) -> Result<Vec<Vec4>, OutputError> {
    if texture.format() != wgpu::TextureFormat::Rgba32Float {
        return Err(OutputError::Readback {
            what,
            message: format!("expected Rgba32Float, the texture is {:?}", texture.format()),
        });
    }
    let bytes = read_texture_bytes(device, queue, texture, what)?;
    Ok(bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&bytes).into_iter().map(Vec4::from_array).collect())
}

/// The `rgb` of [`read_rgba32f`].
///
/// # Errors
/// As [`read_rgba32f`].
pub fn read_rgb32f(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    what: &'static str,
) -> Result<Vec<Vec3>, OutputError> {
    Ok(read_rgba32f(device, queue, texture, what)?.into_iter().map(Vec4::truncate).collect())
}

/// A buffer's whole contents (the buffer needs `COPY_SRC`).
///
/// # Errors
/// [`OutputError::Readback`] when mapping fails.
pub fn read_buffer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    source: &wgpu::Buffer,
    what: &'static str,
) -> Result<Vec<u8>, OutputError> {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback::staging"),
        size: source.size(),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback::encoder") });
    encoder.copy_buffer_to_buffer(source, 0, &buffer, 0, source.size());
    finish_and_map(device, queue, encoder, &buffer, what)
}
