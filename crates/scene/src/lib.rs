//! Scenes for proxygi: scene files, loaders (glTF, OBJ, EXR/HDR), animation, sphere
//! proxies and the Monte Carlo reference renderer.
//!
//! Entry points: [`Scene::load`] (a `.json` scene file, or a `.glb` / `.gltf` / `.obj`
//! model on a ground plane), [`Scene::default_scene`] (embedded), [`Scene::pose_at`]
//! (palettes and world-space proxies at time `t`), [`posed_triangles`] (CPU skinning),
//! [`load_environment`] (EXR / HDR to SH order 4). The scene file format and the
//! conventions follow (the same text as `docs/scene-format.md`).
//!
#![doc = include_str!("../../../docs/scene-format.md")]

pub mod animation;
pub mod asset;
pub mod envmap;
mod error;
pub mod export;
pub mod fuzzing;
mod gltf_indices;
pub mod gltf_loader;
pub mod layers;
pub mod limits;
pub mod mannequin;
pub mod memory_files;
pub mod mesh_util;
pub mod model;
pub mod obj_loader;
pub mod proxies;
pub mod random_scenes;
pub mod receiver_mesh;
pub mod reference;
mod scene;
mod scene_file;
pub mod shapes;
pub mod skinning;
pub mod sky;
pub mod sun;
pub mod texture;

pub use model::*;

pub use asset::Model;
pub use envmap::{decode_env_image, decode_exr, decode_hdr, load_env_image, load_environment};
pub use error::SceneError;
pub use gltf_loader::{load_gltf, load_gltf_from_slice};
pub use obj_loader::{load_obj, load_obj_from_reader};
pub use proxies::coverage::FitReport;
pub use proxies::{load_rig, parse_rig, Rig, RigSphere};
pub use scene::{Scene, BUILTIN_MODELS};
pub use skinning::posed_triangles;
pub use sky::Sky;
