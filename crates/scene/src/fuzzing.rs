//! The byte-level entry points that the cargo-fuzz targets in `fuzz/` and the corpus replay
//! test (`tests/fuzz_corpus.rs`) share: each parses or decodes untrusted bytes without
//! touching the filesystem (scene files resolve paths against a folder that does not exist).

use std::io::Cursor;
use std::path::Path;

use crate::SceneError;

/// One fuzzed parser or decoder; its name is the corpus folder under `fuzz/corpus/`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FuzzTarget {
    /// [`crate::Scene::from_json_str`].
    SceneJson,
    /// [`crate::load_gltf_from_slice`] (`.gltf` JSON or `.glb`).
    Gltf,
    /// [`crate::load_obj_from_reader`].
    Obj,
    /// [`crate::decode_env_image`] (OpenEXR or Radiance HDR).
    EnvImage,
    /// [`crate::parse_rig`].
    Rig,
    /// [`crate::texture::decode_texture`] (PNG or JPEG).
    Texture,
}

impl FuzzTarget {
    /// Every target.
    pub const ALL: [FuzzTarget; 6] =
        [Self::SceneJson, Self::Gltf, Self::Obj, Self::EnvImage, Self::Rig, Self::Texture];

    /// The target's name: its fuzz binary and corpus folder.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::SceneJson => "scene_json",
            Self::Gltf => "gltf",
            Self::Obj => "obj",
            Self::EnvImage => "env_image",
            Self::Rig => "rig",
            Self::Texture => "texture",
        }
    }

    /// Feeds `bytes` to the target. Errors are the expected outcome for broken input; a
    /// panic is a bug.
    pub fn run(self, bytes: &[u8]) -> Result<(), SceneError> {
        let name = Path::new("fuzz-input");
        let text =
            || std::str::from_utf8(bytes).map_err(|_| SceneError::invalid(name, "input", "not UTF-8 text"));
        match self {
            Self::SceneJson => {
                crate::Scene::from_json_str(text()?, Path::new("/nonexistent-fuzz-dir"), "fuzz.json")
                    .map(drop)
            }
            Self::Gltf => crate::load_gltf_from_slice(bytes, None, name).map(drop),
            Self::Obj => crate::load_obj_from_reader(&mut Cursor::new(bytes), name).map(drop),
            Self::EnvImage => crate::decode_env_image(bytes, name).map(drop),
            Self::Rig => crate::parse_rig(text()?, name).map(drop),
            Self::Texture => crate::texture::decode_texture(bytes, name).map(drop),
        }
    }

    /// What a fuzz target runs: [`Self::run`], panicking when a decoder panicked. The
    /// loaders catch such panics (and keep them quiet), so without this the fuzzer would
    /// never see them; errors are the expected outcome and pass.
    ///
    /// # Panics
    /// When a decoder panicked on `bytes` (a bug the fuzzer reports).
    pub fn fuzz(self, bytes: &[u8]) {
        if let Err(err @ SceneError::Panic { .. }) = self.run(bytes) {
            panic!("{err}");
        }
    }
}
