//! Sphere proxies attached to the nodes of a model (PG07 section 3: characters are
//! approximated by sets of spheres that follow their joints).
//!
//! A proxy is (node, offset in the node's local frame, radius in local units). At a pose,
//! its world centre is `world_from_node * offset` and its world radius is the radius times
//! the node's world scale (which includes the instance's scale).
//!
//! Proxies come from an explicit rig (a JSON file `{"joint": [{"offset", "radius"}, ...]}`
//! or the same entries inline in a scene file) or from the automatic fit in [`fit`].

pub mod coverage;
pub mod fit;

use std::collections::BTreeMap;
use std::path::Path;

use glam::{Mat4, Vec3};
use serde::Deserialize;

use crate::asset::{uniform_scale, Model};
use crate::limits;
use crate::SceneError;

/// A proxy sphere bound to a node of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundProxy {
    /// Node index in the model.
    pub node: usize,
    /// Centre in the node's local frame.
    pub offset: Vec3,
    /// Radius in the node's local units.
    pub radius: f32,
    /// Diffuse albedo for re-radiated light.
    pub albedo: Vec3,
}

impl BoundProxy {
    /// World centre and radius given `world_from_node` of its node.
    #[must_use]
    pub fn world(&self, world_from_node: &Mat4) -> (Vec3, f32) {
        (world_from_node.transform_point3(self.offset), self.radius * uniform_scale(world_from_node))
    }
}

/// One sphere of a rig: as written in a rig file or inline in a scene file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSphere {
    /// Centre in the joint's local frame.
    pub offset: [f32; 3],
    /// Radius in the joint's local units; finite and > 0.
    pub radius: f32,
    /// Albedo in [0, 1]; when absent, the mean albedo of the mesh around the joint.
    #[serde(default)]
    pub albedo: Option<[f32; 3]>,
}

/// A rig: spheres per joint name.
pub type Rig = BTreeMap<String, Vec<RigSphere>>;

/// Parses a rig file's JSON text; `path` names it in errors.
pub fn parse_rig(text: &str, path: &Path) -> Result<Rig, SceneError> {
    let rig: Rig = serde_json::from_str(text).map_err(|e| SceneError::json(path, &e))?;
    if rig.values().map(Vec::len).sum::<usize>() > limits::MAX_SCENE_OBJECTS {
        return Err(SceneError::invalid(
            path,
            "rig",
            format!("more than {} spheres", limits::MAX_SCENE_OBJECTS),
        ));
    }
    for (joint, spheres) in &rig {
        for (k, s) in spheres.iter().enumerate() {
            let at = |what: &str| format!("{joint}[{k}].{what}");
            if !s.offset.iter().all(|x| x.is_finite()) {
                return Err(SceneError::invalid(path, at("offset"), "must be finite"));
            }
            check_radius(s.radius, path, &at("radius"))?;
            if let Some(a) = s.albedo {
                check_albedo(a, path, &at("albedo"))?;
            }
        }
    }
    Ok(rig)
}

/// Reads and parses a rig file.
pub fn load_rig(path: &Path) -> Result<Rig, SceneError> {
    let bytes = limits::read_file(path)?;
    let text = String::from_utf8(bytes).map_err(|_| SceneError::invalid(path, "rig", "not UTF-8 text"))?;
    parse_rig(&text, path)
}

/// Binds a rig's spheres to `model`'s nodes, validating every value. `default_albedo`
/// gives the albedo of spheres that name none, per node. `path` and `field` locate the rig
/// in errors.
pub fn bind_rig(
    rig: &[(String, RigSphere)],
    model: &Model,
    default_albedo: &dyn Fn(usize) -> Vec3,
    path: &Path,
    field: &str,
) -> Result<Vec<BoundProxy>, SceneError> {
    let mut out = Vec::with_capacity(rig.len());
    for (k, (joint, s)) in rig.iter().enumerate() {
        let at = |what: &str| format!("{field}[{k}] ({joint}).{what}");
        let node = model.node_index(joint).ok_or_else(|| {
            let names: Vec<&str> = model.nodes.iter().map(|n| n.name.as_str()).collect();
            SceneError::invalid(
                path,
                at("joint"),
                format!("no node {joint:?} in {}; nodes: {}", model.name, names.join(", ")),
            )
        })?;
        let offset = Vec3::from(s.offset);
        if !offset.is_finite() {
            return Err(SceneError::invalid(path, at("offset"), "must be finite"));
        }
        check_radius(s.radius, path, &at("radius"))?;
        let albedo = match s.albedo {
            Some(a) => check_albedo(a, path, &at("albedo"))?,
            None => default_albedo(node),
        };
        out.push(BoundProxy { node, offset, radius: s.radius, albedo });
    }
    Ok(out)
}

/// Flattens a rig into (joint, sphere) pairs in the rig's (sorted) joint order.
#[must_use]
pub fn rig_entries(rig: &Rig) -> Vec<(String, RigSphere)> {
    rig.iter().flat_map(|(j, spheres)| spheres.iter().map(move |s| (j.clone(), s.clone()))).collect()
}

/// Errors unless `r` is finite and > 0.
pub(crate) fn check_radius(r: f32, path: &Path, field: &str) -> Result<(), SceneError> {
    if r.is_finite() && r > 0.0 {
        Ok(())
    } else {
        Err(SceneError::invalid(path, field, format!("radius must be finite and > 0, got {r}")))
    }
}

/// Errors unless every component of `a` is in [0, 1].
pub(crate) fn check_albedo(a: [f32; 3], path: &Path, field: &str) -> Result<Vec3, SceneError> {
    if a.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)) {
        Ok(Vec3::from(a))
    } else {
        Err(SceneError::invalid(path, field, format!("albedo components must be in [0, 1], got {a:?}")))
    }
}
