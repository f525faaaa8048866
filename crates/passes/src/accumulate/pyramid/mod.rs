//! The adaptive receiver pyramid (beyond PG07, its future work: "adaptive sampling methods
//! based on image pyramids"; docs/method.md 8.1), [`Sampling::Adaptive`].
//!
//! Level 0 is the receiver buffer at 1/k, accumulated and resolved as under uniform sampling.
//! Each finer level halves the scale, down to one display pixel per texel, and is shaded only
//! in the 8 x 8 tiles that the level above marks (`refine.wgsl`: blocks where two taps on one
//! surface differ in irradiance by the tolerance, doubled per level, of their mean), listed
//! for an indirect dispatch of one workgroup per tile, so its cost follows the samples shaded,
//! as variable-rate shading and hierarchical culling do in engines. Per level:
//!
//! ```text
//!  refine (compute; over level 0, or dispatched by level j's list) -> level j+1 mask, list
//!  accumulate.tiled.levels (compute, dispatched by the list): level j+1's samples, N/z
//!  ... after level 0's resolve:
//!  accumulate.resolve.levels (compute, dispatched by the list): the pixels of level j+1's
//!    trusted blocks, overwritten coarse to fine, and the level each pixel read (the reshade
//!    skips those pixels); captured frames: the level images (`levels_map`)
//! ```
//!
//! The finer levels take the tiled accumulation's culling, oracle, rules, tables and
//! exponentiation (`receiver_terms` of tiled.wgsl) at the display pixels their texels sample,
//! and the resolve's interpolation (`resolve_pixel`), so at tolerance 0, where every block
//! with receivers is refined, the frame is the full-resolution frame.

use bytemuck::{Pod, Zeroable};
use glam::UVec2;
use wgpu::util::DeviceExt;

use super::resolve::LIST_HEADER;
use super::target::Target;
use crate::bindings::{bind_group, storage_buffer, storage_texture, LayoutSpec, FLOAT_TEXTURE, UNIFORM};
use crate::buffers;
use crate::error::FrameError;
use crate::frame::Recorder;
use crate::gpu::compute_pipeline;
use crate::pass_labels;
use crate::readback::read_buffer;
use crate::receivers::{receiver_size, ReceiverTargets};
use crate::OutputError;

/// The levels' shared WGSL (`Level`, `TileList`, the tile helpers).
pub(crate) const LEVELS: &str = include_str!("levels.wgsl");
/// The refinement's WGSL.
pub(crate) const REFINE_SHADER: &str = include_str!("refine.wgsl");
/// A finer level's shading (after the tiled accumulation's WGSL).
pub(crate) const TILED_LEVEL_SHADER: &str = include_str!("tiled_level.wgsl");
/// A finer level's resolve (after the resolve's WGSL).
pub(crate) const RESOLVE_LEVEL_SHADER: &str = include_str!("resolve_level.wgsl");
/// The captured level images' WGSL.
pub(crate) const LEVELS_MAP_SHADER: &str = include_str!("levels_map.wgsl");

/// Texels per tile side (`LEVEL_TILE`).
const TILE: u32 = 8;
/// Format of the captured level images.
const LEVEL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// Format of a level's normals and depths (the receivers' format).
const NORMAL_DEPTH_FORMAT: wgpu::TextureFormat = crate::receivers::RECEIVER_FORMAT;

/// `Level` of `levels.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuLevel {
    pub scale: u32,
    pub index: u32,
    pub sample_offset: f32,
    pub tiles_x: u32,
    pub size: [u32; 2],
    pub tolerance: f32,
    pub tile_count: u32,
}

/// The scales of the finer levels below a receiver buffer of `scale` (a power of two):
/// `scale / 2, scale / 4, ..., 1`; none at 1.
#[must_use]
pub(crate) fn finer_scales(scale: u32) -> Vec<u32> {
    std::iter::successors((scale > 1).then_some(scale / 2), |&s| (s > 1).then_some(s / 2)).collect()
}

/// Texel centres' offset from `(i + 1/2) k` of a level reduced from the display at `scale`
/// (`ReceiverPass::place`'s rule).
fn reduced_offset(scale: u32) -> f32 {
    if scale.is_multiple_of(2) {
        -0.5
    } else {
        0.0
    }
}

/// The tiles of a level of `size` texels, per axis.
fn tile_grid(size: UVec2) -> UVec2 {
    (size + UVec2::splat(TILE - 1)) / TILE
}

/// A storage buffer of `size` bytes.
fn storage(device: &wgpu::Device, label: &str, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(4),
        usage: wgpu::BufferUsages::STORAGE | usage,
        mapped_at_creation: false,
    })
}

/// One level's tiles (`TileList`: the header, the list, the mask) and uniform.
#[derive(Debug)]
struct Tiles {
    count: UVec2,
    list: wgpu::Buffer,
    uniform: wgpu::Buffer,
}

impl Tiles {
    fn tile_count(&self) -> u32 {
        self.count.x * self.count.y
    }

    fn new(device: &wgpu::Device, size: UVec2) -> Self {
        let count = tile_grid(size);
        let tiles = u64::from(count.x) * u64::from(count.y);
        let header = std::mem::size_of_val(&LIST_HEADER) as u64;
        Self {
            count,
            list: storage(
                device,
                "pyramid::tiles",
                header + 8 * tiles,
                wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
            ),
            uniform: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pyramid::level"),
                size: std::mem::size_of::<GpuLevel>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
        }
    }
}

/// A finer level: its scale, size, samples, normals and depths, and tiles.
#[derive(Debug)]
pub(crate) struct Level {
    pub scale: u32,
    pub size: UVec2,
    /// One `GpuCoarseSample` per texel (written in the shaded tiles).
    pub samples: wgpu::Buffer,
    /// The normals and depths of its shaded texels, as the receiver buffer's.
    pub normal_depth: wgpu::TextureView,
    normal_depth_texture: wgpu::Texture,
    tiles: Tiles,
}

impl Level {
    fn new(device: &wgpu::Device, display: UVec2, scale: u32) -> Self {
        let size = receiver_size(display, scale);
        let stride = std::mem::size_of::<super::GpuCoarseSample>() as u64;
        let usage = wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING;
        let texture =
            crate::gpu::texture_2d(device, "pyramid::normal_depth", size, NORMAL_DEPTH_FORMAT, usage, &[]);
        Self {
            scale,
            size,
            samples: storage(
                device,
                "pyramid::samples",
                u64::from(size.x) * u64::from(size.y) * stride,
                wgpu::BufferUsages::empty(),
            ),
            normal_depth: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            normal_depth_texture: texture,
            tiles: Tiles::new(device, size),
        }
    }

    /// The level's uniform buffer (`Level`) and its tiles (`TileList`, also its indirect
    /// dispatch).
    pub fn bindings(&self) -> (&wgpu::Buffer, &wgpu::Buffer) {
        (&self.tiles.uniform, &self.tiles.list)
    }
}

/// How many receiver samples one frame shaded, per level (`Renderer::samples_shaded`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SamplesShaded {
    /// `(scale, texels shaded)` per level, the receiver buffer first.
    pub levels: Vec<(u32, u64)>,
}

impl SamplesShaded {
    /// The samples of every level.
    #[must_use]
    pub fn total(&self) -> u64 {
        self.levels.iter().map(|&(_, n)| n).sum()
    }
}

/// The pyramid's finer levels, the refinement and level-map pipelines, and the captured
/// level images.
#[derive(Debug)]
pub(crate) struct Pyramid {
    /// The display size and receiver scale the levels were made for.
    made_for: (UVec2, u32),
    pub levels: Vec<Level>,
    /// Level 0's uniform, and tiles that level 0 never reads (bound in their place).
    base: Tiles,
    /// Per display pixel, from the level resolves: the level read (low byte, which the reshade
    /// reads) and, on captured frames, the finest level shaded (next byte).
    display_levels: wgpu::Buffer,
    pub level_image: Target,
    pub refined_image: Target,
    refine_layout: wgpu::BindGroupLayout,
    refine_all: wgpu::ComputePipeline,
    refine_listed: wgpu::ComputePipeline,
    map_layout: wgpu::BindGroupLayout,
    map: wgpu::ComputePipeline,
    header: wgpu::Buffer,
}

/// Group 1 of the refinement: the parent's samples, normal-depth, uniform and tiles; the
/// child's uniform and tiles.
pub(crate) fn refine_layout() -> LayoutSpec {
    let types =
        [storage_buffer(true), FLOAT_TEXTURE, UNIFORM, storage_buffer(true), UNIFORM, storage_buffer(false)];
    LayoutSpec::sequential("refine::layout", wgpu::ShaderStages::COMPUTE, &types)
}

/// Group 0 of the level map: the levels' words, the two images.
pub(crate) fn map_layout() -> LayoutSpec {
    let types = [storage_buffer(true), storage_texture(LEVEL_FORMAT), storage_texture(LEVEL_FORMAT)];
    LayoutSpec::sequential("levels_map::layout", wgpu::ShaderStages::COMPUTE, &types)
}

impl Pyramid {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let refine_layout = refine_layout().create(device);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("refine::pipeline_layout"),
            bind_group_layouts: &[Some(globals), Some(&refine_layout)],
            immediate_size: 0,
        });
        let module = super::shader::module(device, "refine::shader", &[LEVELS, REFINE_SHADER]);
        let refine = |entry| compute_pipeline(device, "refine::pipeline", &layout, &module, entry, &[]);
        let map_layout = map_layout().create(device);
        let map_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("levels_map::shader"),
            source: wgpu::ShaderSource::Wgsl(LEVELS_MAP_SHADER.into()),
        });
        let map = compute_pipeline(
            device,
            "levels_map::pipeline",
            &device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("levels_map::pipeline_layout"),
                bind_group_layouts: &[Some(&map_layout)],
                immediate_size: 0,
            }),
            &map_module,
            "levels_map",
            &[],
        );
        let one = UVec2::ONE;
        Self {
            made_for: (UVec2::ZERO, 0),
            levels: Vec::new(),
            base: Tiles::new(device, one),
            display_levels: storage(device, "pyramid::display_levels", 4, wgpu::BufferUsages::COPY_DST),
            level_image: Target::storage(device, buffers::SAMPLING_LEVEL, one, LEVEL_FORMAT),
            refined_image: Target::storage(device, buffers::SAMPLING_REFINED, one, LEVEL_FORMAT),
            refine_all: refine("refine_all"),
            refine_listed: refine("refine_listed"),
            refine_layout,
            map_layout,
            map,
            header: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("pyramid::list_header"),
                contents: bytemuck::cast_slice(&LIST_HEADER),
                usage: wgpu::BufferUsages::COPY_SRC,
            }),
        }
    }

    /// Makes the finer levels below a receiver buffer of `scale` for a `display`, unless they
    /// exist. `None` drops them (uniform sampling).
    ///
    /// # Errors
    /// [`FrameError::TooManySamples`] when a level's samples do not fit one storage binding,
    /// [`FrameError::TooManyTiles`] when its tiles exceed one indirect dispatch.
    pub fn allocate(
        &mut self,
        device: &wgpu::Device,
        levels: Option<(UVec2, u32)>,
    ) -> Result<(), FrameError> {
        let Some((display, scale)) = levels else {
            if self.active() {
                // The reshade reads the words under uniform sampling too: all zero.
                self.display_levels =
                    storage(device, "pyramid::display_levels", 4, wgpu::BufferUsages::COPY_DST);
                self.levels.clear();
                self.made_for = (UVec2::ZERO, 0);
            }
            return Ok(());
        };
        if self.made_for == (display, scale) {
            return Ok(());
        }
        let limits = device.limits();
        let max_samples = super::max_samples(device);
        for finer in finer_scales(scale) {
            let size = receiver_size(display, finer);
            let texels = u64::from(size.x) * u64::from(size.y);
            if texels > max_samples {
                return Err(FrameError::TooManySamples { texels, max: max_samples });
            }
            let count = tile_grid(size);
            let tiles = u64::from(count.x) * u64::from(count.y);
            let max = u64::from(limits.max_compute_workgroups_per_dimension);
            if tiles > max {
                return Err(FrameError::TooManyTiles { tiles, max, scale: finer });
            }
        }
        self.levels = finer_scales(scale).into_iter().map(|s| Level::new(device, display, s)).collect();
        let pixels = u64::from(display.x) * u64::from(display.y);
        self.display_levels =
            storage(device, "pyramid::display_levels", 4 * pixels, wgpu::BufferUsages::COPY_DST);
        self.level_image = Target::storage(device, buffers::SAMPLING_LEVEL, display, LEVEL_FORMAT);
        self.refined_image = Target::storage(device, buffers::SAMPLING_REFINED, display, LEVEL_FORMAT);
        self.made_for = (display, scale);
        Ok(())
    }

    /// GPU bytes of the levels and the display's level words (the level images are among the
    /// accumulation's buffers).
    pub fn gpu_bytes(&self) -> u64 {
        let levels: u64 = self
            .levels
            .iter()
            .map(|l| {
                l.samples.size()
                    + crate::gpu::texture_bytes(&l.normal_depth_texture)
                    + l.tiles.list.size()
                    + l.tiles.uniform.size()
            })
            .sum();
        levels + self.display_levels.size()
    }

    /// Whether frames refine (the levels exist).
    pub fn active(&self) -> bool {
        !self.levels.is_empty()
    }

    /// Writes the levels' uniforms: level 0 is `base` (the receiver buffer), `tolerance` the
    /// refinement's.
    pub fn write_levels(&self, queue: &wgpu::Queue, base: &ReceiverTargets, tolerance: f32) {
        let level = |index: usize, scale, size: UVec2, sample_offset, tiles: &Tiles| GpuLevel {
            scale,
            index: index as u32,
            sample_offset,
            tiles_x: tiles.count.x,
            size: size.to_array(),
            tolerance,
            tile_count: tiles.tile_count(),
        };
        let base_level = level(0, base.scale, base.size, base.sample_offset, &self.base);
        queue.write_buffer(&self.base.uniform, 0, bytemuck::bytes_of(&base_level));
        for (i, l) in self.levels.iter().enumerate() {
            let gpu = level(i + 1, l.scale, l.size, reduced_offset(l.scale), &l.tiles);
            queue.write_buffer(&l.tiles.uniform, 0, bytemuck::bytes_of(&gpu));
        }
    }

    /// Resets every level's tiles (the list's header, the mask) and the display's level words.
    pub fn reset(&self, encoder: &mut wgpu::CommandEncoder) {
        for l in &self.levels {
            let mask = self.header.size() + 4 * u64::from(l.tiles.tile_count());
            encoder.copy_buffer_to_buffer(&self.header, 0, &l.tiles.list, 0, self.header.size());
            encoder.clear_buffer(&l.tiles.list, mask, None);
        }
        encoder.clear_buffer(&self.display_levels, 0, None);
    }

    /// The refinement of level `child - 1` (level 0: the receiver buffer's `base_samples` at
    /// `base`) into level `child`'s mask and list.
    pub fn encode_refine(
        &self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        child: usize,
        (base_samples, base): (&wgpu::Buffer, &ReceiverTargets),
    ) {
        let view = wgpu::BindingResource::TextureView;
        let c = &self.levels[child - 1];
        let (samples, normal_depth, tiles) = if child == 1 {
            (base_samples, &base.normal_depth_view, &self.base)
        } else {
            let p = &self.levels[child - 2];
            (&p.samples, &p.normal_depth, &p.tiles)
        };
        let group = bind_group(
            rec.device,
            "refine::bindings",
            &self.refine_layout,
            vec![
                samples.as_entire_binding(),
                view(normal_depth),
                tiles.uniform.as_entire_binding(),
                tiles.list.as_entire_binding(),
                c.tiles.uniform.as_entire_binding(),
                c.tiles.list.as_entire_binding(),
            ],
        );
        let mut pass = rec.compute_pass(pass_labels::REFINE);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &group, &[]);
        if child == 1 {
            pass.set_pipeline(&self.refine_all);
            pass.dispatch_workgroups(base.size.x.div_ceil(TILE), base.size.y.div_ceil(TILE), 1);
        } else {
            pass.set_pipeline(&self.refine_listed);
            pass.dispatch_workgroups_indirect(&tiles.list, 0);
        }
    }

    /// The display's level words (written by the level resolves, read by the reshade).
    pub fn display_levels(&self) -> &wgpu::Buffer {
        &self.display_levels
    }

    /// The captured frame's level images from the levels' words.
    pub fn encode_map(&self, rec: &mut Recorder<'_>) {
        let view = wgpu::BindingResource::TextureView;
        let group = bind_group(
            rec.device,
            "levels_map::bindings",
            &self.map_layout,
            vec![
                self.display_levels.as_entire_binding(),
                view(&self.level_image.view),
                view(&self.refined_image.view),
            ],
        );
        let size = self.made_for.0;
        let mut pass = rec.compute_pass(pass_labels::LEVELS_MAP);
        pass.set_pipeline(&self.map);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(size.x.div_ceil(TILE), size.y.div_ceil(TILE), 1);
    }

    /// The samples the latest frame shaded per level, `base_texels` at level 0, read back from
    /// the tile lists (blocking).
    ///
    /// # Errors
    /// [`OutputError::Readback`] when mapping fails.
    pub fn samples_shaded(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        (base_scale, base_texels): (u32, u64),
    ) -> Result<SamplesShaded, OutputError> {
        let mut levels = vec![(base_scale, base_texels)];
        for l in &self.levels {
            let bytes = read_buffer(device, queue, &l.tiles.list, "the pyramid's tile list")?;
            let words: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
            let count = words[3] as usize;
            let texels = words[4..4 + count]
                .iter()
                .map(|&packed| {
                    let tile = UVec2::new(packed & 0xffff, packed >> 16) * TILE;
                    let inside = (l.size - tile).min(UVec2::splat(TILE));
                    u64::from(inside.x) * u64::from(inside.y)
                })
                .sum();
            levels.push((l.scale, texels));
        }
        Ok(SamplesShaded { levels })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_halve_the_scale_down_to_one() {
        assert_eq!(finer_scales(1), Vec::<u32>::new());
        assert_eq!(finer_scales(2), vec![1]);
        assert_eq!(finer_scales(8), vec![4, 2, 1]);
        assert_eq!(finer_scales(16), vec![8, 4, 2, 1]);
    }
}
