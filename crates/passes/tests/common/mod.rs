//! Helpers shared by the GPU tests: the device, the assets folder, small readbacks.
//!
//! GPU tests never skip: without an adapter they fail, naming the package to install.

#![allow(dead_code)]

use std::path::PathBuf;

use proxygi_passes::Gpu;

/// A headless device; panics with the install hint (`mesa-vulkan-drivers libvulkan1`,
/// `WGPU_BACKEND=vulkan`) when there is none.
pub fn gpu() -> Gpu {
    Gpu::new_headless().unwrap_or_else(|err| {
        panic!(
            "GPU tests need a Vulkan adapter (Debian: apt-get install mesa-vulkan-drivers libvulkan1): {err}"
        )
    })
}

/// The repository's `assets/` folder (the example scenes' models and skies).
pub fn assets_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets"))
}

/// Where tests write images for people to look at: `target/test-output/passes`.
pub fn output_dir() -> PathBuf {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../target/test-output/passes"));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

/// The receivers of one frame of `scene` at its own time: skinning and receiver setup at
/// `size` and at `size / scale`, submitted.
pub struct Receivers {
    pub display: proxygi_passes::receivers::ReceiverTargets,
    pub coarse: proxygi_passes::receivers::ReceiverTargets,
    pub view: proxygi_passes::view::FrameView,
}

pub fn rasterize(gpu: &Gpu, scene: &proxygi_scene::Scene, size: glam::UVec2, scale: u32) -> Receivers {
    use proxygi_passes::frame::Recorder;
    use proxygi_passes::receivers::{receiver_size, ReceiverPass, ReceiverSet, ReceiverTargets};
    use proxygi_passes::settings::CoarseReceivers;
    use proxygi_passes::skinning::SkinningPass;
    let (device, queue) = (&gpu.device, &gpu.queue);
    let skinning = SkinningPass::new(device);
    let receivers = ReceiverPass::new(device);
    let mut geometry = skinning.upload(device, &scene.meshes).expect("the scene uploads");
    let materials = receivers.upload_materials(device, queue, &scene.meshes);
    let mut display = ReceiverTargets::new(device, ReceiverSet::DISPLAY, size, 1);
    let mut coarse = ReceiverTargets::new(device, ReceiverSet::COARSE, receiver_size(size, scale), scale);
    let mut timer = proxygi_passes::PassTimer::new(device, queue);
    let pose = scene.pose_at(scene.time);
    let view = proxygi_passes::view::FrameView::new(&scene.camera, size).expect("a valid camera");
    skinning.write_pose(device, queue, &mut geometry, &pose).expect("the pose fits");
    let mut encoder = device.create_command_encoder(&Default::default());
    // The coarse receivers rasterized at their own resolution, as PG07 does.
    receivers.place(queue, &view, &mut display, Some((&mut coarse, CoarseReceivers::Raster)));
    let mut rec = Recorder { device, queue, encoder: &mut encoder, timer: &mut timer };
    skinning.encode(&mut rec, &geometry);
    receivers.encode_display(&mut rec, &geometry, &materials, &display);
    receivers.encode_coarse(&mut rec, &geometry, &materials, &display, &coarse, CoarseReceivers::Raster);
    queue.submit([encoder.finish()]);
    Receivers { display, coarse, view }
}

/// Reads a float texture (`Rgba32Float` or `R32Float`) back as 4 floats per texel (`R32Float`
/// padded with zeros).
///
/// # Panics
/// On another format or a failed read-back.
pub fn read_float_texture(gpu: &Gpu, texture: &wgpu::Texture) -> Vec<[f32; 4]> {
    use proxygi_passes::readback;
    match texture.format() {
        wgpu::TextureFormat::Rgba32Float => {
            readback::read_rgba32f(&gpu.device, &gpu.queue, texture, "a buffer")
                .expect("read-back")
                .into_iter()
                .map(|v| v.to_array())
                .collect()
        }
        wgpu::TextureFormat::R32Float => {
            let bytes = readback::read_texture_bytes(&gpu.device, &gpu.queue, texture, "a buffer")
                .expect("read-back");
            bytemuck::pod_collect_to_vec::<u8, f32>(&bytes).into_iter().map(|v| [v, 0.0, 0.0, 0.0]).collect()
        }
        wgpu::TextureFormat::Rg32Float => {
            let bytes = readback::read_texture_bytes(&gpu.device, &gpu.queue, texture, "a buffer")
                .expect("read-back");
            bytemuck::pod_collect_to_vec::<u8, [f32; 2]>(&bytes)
                .into_iter()
                .map(|[r, g]| [r, g, 0.0, 0.0])
                .collect()
        }
        other => panic!("unexpected format {other:?}"),
    }
}

/// The largest error of each accumulation buffer in a comparison with the CPU shader, each
/// relative to its stated scale (`Option` where a buffer may not have been read back).
#[derive(Clone, Copy, Debug, Default)]
pub struct BufferErrors<T> {
    pub log_sum: T,
    pub occlusion: T,
    pub direct: T,
    pub indirect_sum: T,
    pub omega: T,
    pub xi: T,
    pub indirect: T,
}

impl<T: Copy> BufferErrors<T> {
    /// `(name, error)` of every buffer, in the order the assertions report them.
    pub fn named(&self) -> [(&'static str, T); 7] {
        [
            ("log_sum", self.log_sum),
            ("occlusion", self.occlusion),
            ("direct", self.direct),
            ("indirect_sum", self.indirect_sum),
            ("omega", self.omega),
            ("xi", self.xi),
            ("indirect", self.indirect),
        ]
    }
}

/// The composite pass of tests that check the layers before it: the environment `sh` alone
/// (no image, no sun), neutral settings and targets of one size.
pub struct PlainComposite {
    pub sh: [glam::Vec3; 16],
    pub environment: proxygi_passes::composite::EnvironmentTexture,
    pub settings: proxygi_passes::composite::CompositeSettings,
    pub targets: proxygi_passes::composite::CompositeTargets,
}

impl PlainComposite {
    pub fn new(gpu: &Gpu, sh: [glam::Vec3; 16], size: glam::UVec2) -> Self {
        use proxygi_passes::composite::{CompositeTargets, EnvironmentTexture};
        let environment =
            proxygi_scene::Environment { sh, image: None, sun: None, intensity: 1.0, rotation_y_deg: 0.0 };
        Self {
            sh,
            environment: EnvironmentTexture::new(&gpu.device, &gpu.queue, &environment),
            settings: proxygi_passes::RenderSettings::default().composite(),
            targets: CompositeTargets::new(&gpu.device, size),
        }
    }

    /// The composite inputs of a frame seen through `view`.
    pub fn frame<'a>(
        &'a self,
        view: &'a proxygi_passes::view::FrameView,
    ) -> proxygi_passes::composite::CompositeFrame<'a> {
        proxygi_passes::composite::CompositeFrame {
            view,
            environment: &self.environment,
            sh: &self.sh,
            settings: &self.settings,
            targets: &self.targets,
        }
    }
}
