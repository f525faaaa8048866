//! The JSON scene file, as parsed (serde, unknown fields rejected) before validation. The
//! format is documented in the crate docs and in docs/scene-format.md.

use std::path::Path;

use glam::{Quat, Vec3};
use serde::Deserialize;

use crate::proxies::{check_albedo, check_radius};
use crate::sky::Sky;
use crate::SceneError;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    /// Free text for people (shown by the inspector).
    #[serde(default)]
    pub description: Option<String>,
    #[serde(default)]
    pub camera: Option<CameraFile>,
    #[serde(default)]
    pub environment: Option<EnvironmentFile>,
    #[serde(default)]
    pub planes: Vec<PlaneFile>,
    #[serde(default)]
    pub spheres: Vec<SphereFile>,
    #[serde(default)]
    pub meshes: Vec<MeshFile>,
    #[serde(default)]
    pub time: f32,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraFile {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    #[serde(default = "up_y")]
    pub up: [f32; 3],
    #[serde(default = "default_fov")]
    pub fov_y_deg: f32,
}

/// Exactly one of `equirect`, `sh` and `sky` must be present.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EnvironmentFile {
    #[serde(default)]
    pub equirect: Option<String>,
    #[serde(default = "one")]
    pub intensity: f32,
    #[serde(default)]
    pub rotation_y_deg: f32,
    #[serde(default)]
    pub sh: Option<Vec<[f32; 3]>>,
    #[serde(default)]
    pub sky: Option<Sky>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlaneFile {
    pub point: [f32; 3],
    pub normal: [f32; 3],
    pub half_extent: f32,
    #[serde(default = "grey")]
    pub albedo: [f32; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SphereFile {
    pub center: [f32; 3],
    pub radius: f32,
    #[serde(default = "grey")]
    pub albedo: [f32; 3],
}

/// Exactly one of `path` and `builtin` must be present.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MeshFile {
    #[serde(default)]
    pub path: Option<String>,
    #[serde(default)]
    pub builtin: Option<String>,
    /// Label of the instance (defaults to the model's name).
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub transform: TransformFile,
    #[serde(default = "white")]
    pub albedo: [f32; 3],
    #[serde(default)]
    pub animation: Option<String>,
    #[serde(default)]
    pub time_offset: f32,
    /// `"auto"`, `"none"`, a rig file path, or a list of [`InlineProxy`].
    #[serde(default)]
    pub proxies: Option<serde_json::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TransformFile {
    #[serde(default)]
    pub translation: [f32; 3],
    #[serde(default = "identity_quat")]
    pub rotation_quat: [f32; 4],
    #[serde(default = "one")]
    pub scale: f32,
}

impl Default for TransformFile {
    fn default() -> Self {
        Self { translation: [0.0; 3], rotation_quat: identity_quat(), scale: 1.0 }
    }
}

/// A proxy written inline in a scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InlineProxy {
    pub joint: String,
    pub offset: [f32; 3],
    pub radius: f32,
    #[serde(default)]
    pub albedo: Option<[f32; 3]>,
}

fn up_y() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}
fn default_fov() -> f32 {
    40.0
}
fn one() -> f32 {
    1.0
}
fn grey() -> [f32; 3] {
    [0.5; 3]
}
fn white() -> [f32; 3] {
    [1.0; 3]
}
fn identity_quat() -> [f32; 4] {
    [0.0, 0.0, 0.0, 1.0]
}

/// Field validation, each error naming the file and the field.
pub(crate) struct Check<'a> {
    pub path: &'a Path,
}

impl Check<'_> {
    pub fn fail<T>(&self, field: &str, problem: impl Into<String>) -> Result<T, SceneError> {
        Err(SceneError::invalid(self.path, field, problem))
    }

    pub fn finite(&self, field: &str, x: f32) -> Result<f32, SceneError> {
        if x.is_finite() {
            Ok(x)
        } else {
            self.fail(field, format!("must be finite, got {x}"))
        }
    }

    pub fn vec3(&self, field: &str, v: [f32; 3]) -> Result<Vec3, SceneError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(Vec3::from(v))
        } else {
            self.fail(field, format!("must be finite, got {v:?}"))
        }
    }

    pub fn unit(&self, field: &str, v: [f32; 3]) -> Result<Vec3, SceneError> {
        let v = self.vec3(field, v)?;
        if v.length() < 1e-6 {
            return self.fail(field, "must not be a zero-length vector");
        }
        Ok(v.normalize())
    }

    pub fn positive(&self, field: &str, x: f32) -> Result<f32, SceneError> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            self.fail(field, format!("must be finite and > 0, got {x}"))
        }
    }

    pub fn radius(&self, field: &str, r: f32) -> Result<f32, SceneError> {
        check_radius(r, self.path, field).map(|()| r)
    }

    pub fn albedo(&self, field: &str, a: [f32; 3]) -> Result<Vec3, SceneError> {
        check_albedo(a, self.path, field)
    }

    /// A unit quaternion `[x, y, z, w]` (length within 1e-3 of 1), renormalized.
    pub fn quat(&self, field: &str, q: [f32; 4]) -> Result<Quat, SceneError> {
        let v = glam::Vec4::from(q);
        if !v.is_finite() || (v.length() - 1.0).abs() > 1e-3 {
            return self.fail(
                field,
                format!("must be a unit quaternion [x, y, z, w], got {q:?} (length {})", v.length()),
            );
        }
        Ok(Quat::from_vec4(v).normalize())
    }
}
