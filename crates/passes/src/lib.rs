//! The image-space proxy accumulation pipeline of *Image-Based Proxy Accumulation for
//! Real-Time Soft Global Illumination* (Sloan et al., PG 2007; "PG07") on wgpu.
//!
//! A frame (see [`renderer::Renderer`], pass by pass in [`frame::encode_frame`]): GPU
//! skinning → receiver setup at display and at receiver-buffer resolution (PG07 section 4) →
//! proxy accumulation, exponentiation, normalization and upsampling (`accumulate`, PG07 eq. 4,
//! 10, 12 and section 4.2) → composite (albedo × irradiance / π, environment background, tone
//! map).

pub mod accumulate;
pub mod accumulation_trial;
pub mod bindings;
pub mod buffers;
pub mod composite;
pub mod error;
pub mod frame;
pub mod gpu;
pub mod headless;
pub mod host;
#[cfg(test)]
mod layout_check;
pub mod lit_cosine_table;
mod overrides;
pub mod pass_labels;
mod pipeline_cache;
pub mod readback;
pub mod receivers;
pub mod renderer;
pub mod settings;
pub mod shading_args;
mod shading_inputs;
pub mod skinning;
pub mod timing;
pub mod vertex_baseline;
pub mod view;
#[cfg(test)]
mod wgsl_sources;

pub use accumulate::Capture;
pub use buffers::{BufferFamily, BufferId, BufferKind, NamedBuffer};
pub use error::{FrameError, OutputError, RenderError, SceneError, SettingsError};
pub use gpu::{Gpu, GpuError};
pub use headless::{render_to_file, RenderSummary};
pub use receivers::ReceiverTargets;
pub use renderer::{FrameStats, Renderer};
pub use settings::RenderSettings;
pub use timing::PassTimer;
