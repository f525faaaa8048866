//! The environment lighting the inspector renders with: the scene's own, or an EXR/HDR
//! file the user opened, with the panel's intensity and rotation applied on top
//! (re-projected to SH order 4 by `proxygi_scene`).

use std::path::{Path, PathBuf};

use proxygi_scene::envmap::environment_from_image;
use proxygi_scene::{load_environment, Environment, SceneError};

/// The unscaled lighting and where it came from.
#[derive(Clone, Debug)]
pub struct Lighting {
    base: Environment,
    file: Option<PathBuf>,
}

impl Lighting {
    /// The scene's own lighting.
    #[must_use]
    pub fn from_scene(environment: &Environment) -> Self {
        Self { base: environment.clone(), file: None }
    }

    /// Loads an equirect EXR or HDR file.
    ///
    /// # Errors
    /// The loader's error (it names the file).
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        Ok(Self { base: load_environment(path, 1.0, 0.0)?, file: Some(path.to_owned()) })
    }

    /// The environment file, when the lighting came from one.
    #[must_use]
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// Whether rotation applies (the lighting has a source image).
    #[must_use]
    pub fn rotatable(&self) -> bool {
        self.base.image.is_some()
    }

    /// The lighting scaled by `intensity` and turned by `rotation_y_deg` about +Y, on top
    /// of the base's own intensity and rotation.
    ///
    /// # Errors
    /// When the values are out of range (negative or non-finite intensity).
    pub fn apply(&self, intensity: f32, rotation_y_deg: f32) -> Result<Environment, SceneError> {
        let total_intensity = self.base.intensity * intensity;
        match &self.base.image {
            Some(image) => environment_from_image(
                image.clone(),
                total_intensity,
                (self.base.rotation_y_deg + rotation_y_deg).rem_euclid(360.0),
                self.file.as_deref().unwrap_or(Path::new("scene environment")),
            ),
            None => {
                let mut env = self.base.clone();
                env.sh = env.sh.map(|c| c * intensity);
                env.intensity = total_intensity;
                Ok(env)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn sh_only_lighting_scales_linearly() {
        let mut sh = [Vec3::ZERO; 16];
        sh[0] = Vec3::new(1.0, 2.0, 3.0);
        sh[5] = Vec3::splat(-0.5);
        let env = Environment { sh, image: None, intensity: 2.0, rotation_y_deg: 0.0 };
        let lighting = Lighting::from_scene(&env);
        assert!(!lighting.rotatable());
        let scaled = lighting.apply(0.5, 0.0).expect("valid");
        assert_eq!(scaled.sh[0], Vec3::new(0.5, 1.0, 1.5));
        assert_eq!(scaled.sh[5], Vec3::splat(-0.25));
        assert_eq!(scaled.intensity, 1.0);
    }

    #[test]
    fn missing_environment_files_are_errors_naming_the_file() {
        let path = Path::new("/nonexistent/sky.hdr");
        let err = Lighting::load(path).expect_err("no such file");
        assert_eq!(err.path(), path);
    }
}
