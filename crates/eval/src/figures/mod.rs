//! The paper's evaluation (PG07 sections 5-6, Fig. 4-9) regenerated as PNG plots and images
//! plus `report.md` with the numbers this run measured (`proxygi figures --out DIR`).
//!
//! One module per figure: [`fig4_d_fit`] (D(theta) and its fits), [`fig5_operators`]
//! (indirect operators), [`fig6_vertex`] (vertex vs pixel shading on the same GPU),
//! [`fig7_upsampling`] (bilateral vs bilinear), [`fig8_indirect`] (indirect light against the
//! ray tracer, and colour bleeding) and [`shadow_accuracy`] (the direct term's error split by
//! source). Shared pieces: [`frames`] (GPU frames and timing, also used by `proxygi bench`),
//! [`metrics`], [`images`], [`plot`], [`report`], [`scenes`].
//!
//! Monte Carlo references are small (256^2 at 512 spp by default) so the whole run takes a
//! few minutes on a software GPU; `--quick` shrinks everything for tests.

pub mod fig4_d_fit;
pub mod fig5_operators;
pub mod fig6_vertex;
pub mod fig7_upsampling;
pub mod fig8_indirect;
pub mod frames;
pub mod images;
pub mod metrics;
pub mod plot;
pub mod report;
pub mod scenes;
pub mod shadow_accuracy;

use std::cell::OnceCell;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use proxygi_core::{ShadeParams, ShadingTables};
use proxygi_passes::accumulate::Upsample;
use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::Gpu;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::reference::{render_reference, GeometryMode, LightingMode, ReferenceSettings};
use proxygi_scene::Scene;

use frames::{render_frame, RenderedFrame, Repetitions};
use report::Report;

/// GPU frames compared with a Monte Carlo reference are rendered this many times larger per
/// axis and sampled at the reference's pixel centres (odd, so the centres coincide).
pub const MATCH_FACTOR: u32 = 3;

/// Sizes and sample counts of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Side of the Monte Carlo references of the default scene (Fig. 6, 8).
    pub reference_size: u32,
    /// Their samples per pixel.
    pub reference_spp: u32,
    /// Side of the shadow-accuracy references.
    pub shadow_size: u32,
    /// Their samples per pixel.
    pub shadow_spp: u32,
    /// Display side of Fig. 5, 7 and 9.
    pub image_size: u32,
    /// Display side of Fig. 6's timings.
    pub timing_size: u32,
    /// Warm-up and timed frames.
    pub reps: Repetitions,
    /// Vertices of Fig. 6's receiver mesh.
    pub mesh_vertices: usize,
}

impl Options {
    /// The full evaluation: a few minutes on a software GPU with two cores.
    #[must_use]
    pub fn full() -> Self {
        Self {
            reference_size: 256,
            reference_spp: 512,
            shadow_size: 192,
            shadow_spp: 1024,
            image_size: 512,
            timing_size: 1024,
            reps: Repetitions { warmup: 2, timed: 7 },
            mesh_vertices: proxygi_scene::receiver_mesh::DEFAULT_TARGET_VERTICES,
        }
    }

    /// Everything small, for tests (seconds).
    #[must_use]
    pub fn quick() -> Self {
        Self {
            reference_size: 40,
            reference_spp: 4,
            shadow_size: 32,
            shadow_spp: 8,
            image_size: 96,
            timing_size: 128,
            reps: Repetitions { warmup: 1, timed: 2 },
            mesh_vertices: 16_000,
        }
    }
}

/// What every figure shares: the device, the tables, the default scene, and the frames and
/// references several figures compare (computed on first use).
pub struct Context {
    pub gpu: Gpu,
    /// "llvmpipe (LLVM ...) on Vulkan".
    pub adapter: String,
    /// The unclamped shading tables (`proxygi_tables::generate`).
    pub tables: ShadingTables,
    pub default_scene: Scene,
    /// Side of the default scene's references.
    pub reference_size: u32,
    options: Options,
    references: [OnceCell<FrameLayers>; 2],
    second_references: [OnceCell<FrameLayers>; 2],
    frame: OnceCell<RenderedFrame>,
    full_frame: OnceCell<RenderedFrame>,
}

impl Context {
    /// A device and the default scene.
    ///
    /// # Errors
    /// No usable GPU adapter (the error names the package to install).
    pub fn new(options: &Options) -> anyhow::Result<Self> {
        let gpu = Gpu::new_headless().context("creating the GPU device")?;
        let adapter = proxygi_passes::gpu::describe(&gpu.info);
        Ok(Self {
            gpu,
            adapter,
            tables: proxygi_tables::generate(&proxygi_tables::TableSpec::default()),
            default_scene: Scene::default_scene(),
            reference_size: options.reference_size,
            options: *options,
            references: [OnceCell::new(), OnceCell::new()],
            second_references: [OnceCell::new(), OnceCell::new()],
            frame: OnceCell::new(),
            full_frame: OnceCell::new(),
        })
    }

    /// Samples per pixel of the default scene's references.
    #[must_use]
    pub fn reference_spp(&self) -> u32 {
        self.options.reference_spp
    }

    /// Display side of GPU frames compared with the default scene's references.
    #[must_use]
    pub fn matched_size(&self) -> u32 {
        MATCH_FACTOR * self.reference_size
    }

    /// The default scene's Monte Carlo reference (SH lighting) with `mode` geometry.
    ///
    /// # Errors
    /// As [`reference_of`].
    pub fn reference(&self, mode: GeometryMode) -> anyhow::Result<&FrameLayers> {
        let cell = &self.references[usize::from(mode == GeometryMode::Proxies)];
        if let Some(r) = cell.get() {
            return Ok(r);
        }
        let r = reference_of(&self.default_scene, self.reference_size, self.options.reference_spp, mode)?;
        Ok(cell.get_or_init(|| r))
    }

    /// [`Self::reference`] with another seed (seed 2), for noise estimates.
    ///
    /// # Errors
    /// As [`reference_of`].
    pub fn second_reference(&self, mode: GeometryMode) -> anyhow::Result<&FrameLayers> {
        let cell = &self.second_references[usize::from(mode == GeometryMode::Proxies)];
        if let Some(r) = cell.get() {
            return Ok(r);
        }
        let r =
            reference_seeded(&self.default_scene, self.reference_size, self.options.reference_spp, mode, 2)?;
        Ok(cell.get_or_init(|| r))
    }

    fn matched_frame<'a>(
        &self,
        upsample: Upsample,
        cell: &'a OnceCell<RenderedFrame>,
    ) -> anyhow::Result<&'a RenderedFrame> {
        if let Some(f) = cell.get() {
            return Ok(f);
        }
        let size = self.matched_size();
        let settings = RenderSettings {
            width: size,
            height: size,
            receiver_scale: MATCH_FACTOR,
            upsample,
            params: ShadeParams::paper(),
            ..RenderSettings::uniform()
        };
        let f = render_frame(&self.gpu, &self.default_scene, self.default_scene.time, &settings)?;
        Ok(cell.get_or_init(|| f))
    }

    /// The default scene's image-space frame at [`Self::matched_size`], receiver buffer of the
    /// references' size (1/3 of the display), bilateral upsampling.
    ///
    /// # Errors
    /// Rendering fails.
    pub fn default_frame(&self) -> anyhow::Result<&RenderedFrame> {
        self.matched_frame(Upsample::Bilateral, &self.frame)
    }

    /// The same frame shaded at every display pixel (`Upsample::Full`).
    ///
    /// # Errors
    /// Rendering fails.
    pub fn default_full_frame(&self) -> anyhow::Result<&RenderedFrame> {
        self.matched_frame(Upsample::Full, &self.full_frame)
    }
}

/// A Monte Carlo reference of `scene` at its time through its camera: `size^2`, `spp`,
/// SH lighting (what the GPU sees), seed 1.
///
/// # Errors
/// The reference cannot be set up.
pub fn reference_of(scene: &Scene, size: u32, spp: u32, mode: GeometryMode) -> anyhow::Result<FrameLayers> {
    reference_seeded(scene, size, spp, mode, 1)
}

/// [`reference_of`] with another seed.
///
/// # Errors
/// The reference cannot be set up.
pub fn reference_seeded(
    scene: &Scene,
    size: u32,
    spp: u32,
    mode: GeometryMode,
    seed: u64,
) -> anyhow::Result<FrameLayers> {
    reference_lit(scene, size, spp, mode, seed, LightingMode::Sh)
}

/// [`reference_seeded`] lit by `lighting` (`LightingMode::Image`: the environment image
/// itself, for the settings that shade with it).
///
/// # Errors
/// The reference cannot be set up (an image lighting without an image among them).
pub fn reference_lit(
    scene: &Scene,
    size: u32,
    spp: u32,
    mode: GeometryMode,
    seed: u64,
    lighting: LightingMode,
) -> anyhow::Result<FrameLayers> {
    let settings = ReferenceSettings {
        width: size,
        height: size,
        spp,
        time: scene.time,
        mode,
        lighting,
        bounce: proxygi_core::bounce::Bounce::Unshadowed,
        bounces: proxygi_scene::reference::Bounces::ONE,
        seed,
    };
    let start = Instant::now();
    let layers = render_reference(scene, &settings, &|_, _| {})
        .with_context(|| format!("the reference of {}", scene.name))?;
    eprintln!(
        "  reference {} {size}^2 @ {spp} spp ({mode:?}, seed {seed}): {:.1} s",
        scene.name,
        start.elapsed().as_secs_f64()
    );
    Ok(layers)
}

/// One figure's work, writing into the report.
type Step<'a> = dyn Fn(&mut Report) -> anyhow::Result<()> + 'a;

/// What [`run`] produced.
pub struct Summary {
    pub report: PathBuf,
    pub images: Vec<PathBuf>,
    /// Every measured number in the report.
    pub values: Vec<(String, f64)>,
}

/// Regenerates every figure into `out` (created if missing) and writes `out/report.md`.
///
/// # Errors
/// The device, a figure or a write fails.
pub fn run(out: &Path, options: &Options) -> anyhow::Result<Summary> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let ctx = Context::new(options)?;
    let mut report = Report::new("proxygi: the evaluation of PG07, regenerated");
    report.paragraph(&format!(
        "Measured by `proxygi figures` on {} (GPU), this machine's CPU for the references. Every number below was computed \
         by this run; values marked PG07 are the paper's (GeForce 8800 GTX, 2007), for comparison only.",
        ctx.adapter
    ));
    let steps: [(&str, &Step<'_>); 6] = [
        ("Fig. 4", &|r| fig4_d_fit::run(out, options, r)),
        ("Fig. 5", &|r| fig5_operators::run(&ctx, out, options, r)),
        ("Fig. 6", &|r| fig6_vertex::run(&ctx, out, options, r)),
        ("Fig. 7", &|r| fig7_upsampling::run(&ctx, out, options, r)),
        ("Fig. 8-9", &|r| fig8_indirect::run(&ctx, out, options, r)),
        ("shadow accuracy", &|r| shadow_accuracy::run(&ctx, out, options, r)),
    ];
    for (name, step) in steps {
        let start = Instant::now();
        step(&mut report).with_context(|| format!("{name} failed"))?;
        eprintln!("{name}: {:.1} s", start.elapsed().as_secs_f64());
    }
    let path = out.join("report.md");
    let temp = out.join(".report.md.tmp");
    std::fs::write(&temp, report.text()).with_context(|| format!("cannot write {}", temp.display()))?;
    std::fs::rename(&temp, &path).with_context(|| format!("cannot write {}", path.display()))?;
    let images = report.images().iter().map(|f| out.join(f)).collect();
    Ok(Summary { report: path, images, values: report.values().to_vec() })
}
