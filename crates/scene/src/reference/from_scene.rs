//! The reference of a [`Scene`]: its posed geometry, proxies and environment turned into
//! a [`TraceScene`], rendered through the scene's camera.

use proxygi_core::bounce::Bounce;
use proxygi_core::Proxy;

use super::estimator::TraceScene;
use super::geometry::{Geometry, GeometryBuilder, GeometryError, MeshRef, Sphere};
use super::lighting::{Lighting, LightingMode, NoEnvironmentImage};
use super::render::{render_layers, ImageSettings};
use super::{Bounces, GeometryMode};
use crate::layers::FrameLayers;
use crate::model::PosedMesh;
use crate::skinning::posed_triangles;
use crate::Scene;

/// Everything `proxygi reference` asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSettings {
    pub width: u32,
    pub height: u32,
    /// Secondary rays per pixel.
    pub spp: u32,
    /// Scene time, seconds (see [`Scene::pose_at`]).
    pub time: f32,
    pub mode: GeometryMode,
    pub lighting: LightingMode,
    /// What the occluders re-radiate in one bounce (PG07's unshadowed environment, or
    /// shadowed); beyond one bounce every bounce is shadowed.
    pub bounce: Bounce,
    /// The most reflections a path follows.
    pub bounces: Bounces,
    pub seed: u64,
}

/// Why a reference could not be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    #[error(transparent)]
    NoEnvironmentImage(#[from] NoEnvironmentImage),
    /// The posed geometry or a proxy is malformed (the scene's loaders should prevent it).
    #[error("scene geometry: {0}")]
    Geometry(#[from] GeometryError),
}

/// Occluder geometry made of the given proxy spheres.
///
/// # Errors
/// A proxy whose radius is not finite and positive.
pub fn proxy_geometry(proxies: &[Proxy]) -> Result<Geometry, GeometryError> {
    geometry([], proxies)
}

/// Traceable geometry of posed `meshes` and `proxies` spheres.
fn geometry<'a>(
    meshes: impl IntoIterator<Item = &'a PosedMesh>,
    proxies: &[Proxy],
) -> Result<Geometry, GeometryError> {
    let mut builder = GeometryBuilder::new();
    for mesh in meshes {
        builder.add_mesh(MeshRef {
            positions: &mesh.positions,
            normals: &mesh.normals,
            indices: &mesh.indices,
            albedo: mesh.albedo,
        })?;
    }
    for p in proxies {
        builder.add_sphere(Sphere { center: p.center, radius: p.radius, albedo: p.albedo })?;
    }
    Ok(builder.build())
}

impl TraceScene {
    /// The scene at time `t`: every render mesh, CPU-skinned ([`posed_triangles`]), as
    /// receivers; occluders per `mode` (the proxies of [`Scene::pose_at`] for
    /// [`GeometryMode::Proxies`]); lighting per `lighting`. Scene planes and spheres are
    /// traced as their tessellated render meshes (the GPU rasterises the same triangles).
    /// Under [`Bounce::Shadowed`] the occluders' re-radiated light is shadowed by the
    /// occluders and the scene's planes (with the real geometry: by all of it). With more
    /// than one of `bounces` the path tracer follows every reflection, shadowed in the same
    /// way whatever `bounce` says, and under [`GeometryMode::Proxies`] the scene's planes
    /// occlude the receivers too (the ground is an occluder in both modes).
    ///
    /// # Errors
    /// Image lighting for an SH-only environment, or malformed geometry.
    pub fn from_scene(
        scene: &Scene,
        t: f32,
        mode: GeometryMode,
        lighting: LightingMode,
        bounce: Bounce,
        bounces: Bounces,
    ) -> Result<Self, ReferenceError> {
        let lighting = Lighting::from_environment(&scene.environment, lighting)?;
        let pose = scene.pose_at(t);
        let meshes = posed_triangles(scene, &pose);
        let receivers = geometry(&meshes, &[])?;
        let planes_and_proxies = || geometry(scene.plane_meshes().iter().map(|&i| &meshes[i]), &pose.proxies);
        let occluders = match mode {
            GeometryMode::Real => None,
            GeometryMode::Proxies if bounces.is_multiple() => Some(planes_and_proxies()?),
            GeometryMode::Proxies => Some(proxy_geometry(&pose.proxies)?),
        };
        let shadowed = bounce == Bounce::Shadowed || bounces.is_multiple();
        let bounce_blockers = match (shadowed, mode) {
            (false, _) => None,
            (true, GeometryMode::Real) => Some(receivers.clone()),
            (true, GeometryMode::Proxies) => Some(planes_and_proxies()?),
        };
        Ok(Self { receivers, occluders, lighting, bounce_blockers, bounces })
    }
}

/// Renders the reference layers of `scene` through its camera (see the module docs of
/// [`crate::reference`] for what each layer holds). `progress(done_rows, total_rows)` is
/// called from worker threads as rows finish.
///
/// # Errors
/// As [`TraceScene::from_scene`].
pub fn render_reference(
    scene: &Scene,
    settings: &ReferenceSettings,
    progress: &(dyn Fn(u32, u32) + Sync),
) -> Result<FrameLayers, ReferenceError> {
    let trace = TraceScene::from_scene(
        scene,
        settings.time,
        settings.mode,
        settings.lighting,
        settings.bounce,
        settings.bounces,
    )?;
    let image = ImageSettings {
        width: settings.width,
        height: settings.height,
        spp: settings.spp,
        seed: settings.seed,
    };
    Ok(render_layers(&trace, &scene.camera, &image, progress))
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    fn settings(mode: GeometryMode) -> ReferenceSettings {
        ReferenceSettings {
            width: 32,
            height: 24,
            spp: 8,
            time: 1.0,
            mode,
            lighting: LightingMode::Sh,
            bounce: Bounce::Unshadowed,
            bounces: Bounces::ONE,
            seed: 3,
        }
    }

    /// The default scene renders in both modes with the same primary visibility; the
    /// proxies (fewer, rounder occluders than the real meshes) change only the
    /// secondary terms; every value is finite.
    #[test]
    fn default_scene_in_both_modes() {
        let scene = Scene::default_scene();
        let real = render_reference(&scene, &settings(GeometryMode::Real), &|_, _| {}).unwrap();
        let proxies = render_reference(&scene, &settings(GeometryMode::Proxies), &|_, _| {}).unwrap();
        assert_eq!(real.non_finite_count(), 0);
        assert_eq!(proxies.non_finite_count(), 0);
        assert_eq!(real.alpha, proxies.alpha);
        assert_eq!(real.position, proxies.position);
        assert_eq!(real.normal, proxies.normal);
        assert_ne!(real.direct, proxies.direct);
        let covered = real.alpha.iter().filter(|&&a| a == 1.0).count();
        assert!(covered > 0 && covered < real.pixel_count(), "the camera sees ground and sky");
        // Primary hits are the receivers' surfaces: positions lie inside the scene's box.
        let (lo, hi) = scene.bounds();
        for (p, a) in real.position.iter().zip(&real.alpha) {
            assert!(*a == 0.0 || (p.cmpge(lo - 1e-3).all() && p.cmple(hi + 1e-3).all()), "{p}");
        }
    }

    /// The proxies mode traces exactly the pose's proxies.
    #[test]
    fn proxies_mode_uses_the_pose_proxies() {
        let scene = Scene::default_scene();
        let pose = scene.pose_at(1.0);
        let trace = TraceScene::from_scene(
            &scene,
            1.0,
            GeometryMode::Proxies,
            LightingMode::Sh,
            Bounce::Unshadowed,
            Bounces::ONE,
        )
        .unwrap();
        assert_eq!(trace.occluders().len(), pose.proxies.len());
        let real = TraceScene::from_scene(
            &scene,
            1.0,
            GeometryMode::Real,
            LightingMode::Sh,
            Bounce::Unshadowed,
            Bounces::ONE,
        )
        .unwrap();
        let triangles: usize = scene.meshes.iter().map(|m| m.indices.len() / 3).sum();
        assert_eq!(real.occluders().len(), triangles);
        // A ray from above a proxy's centre straight down hits that proxy's top.
        let p = pose.proxies[0];
        let hit =
            trace.occluders().closest_hit(p.center + Vec3::Y * (p.radius + 1.0), -Vec3::Y, f32::INFINITY);
        assert!((hit.unwrap().t - 1.0).abs() < 1e-4);
    }

    #[test]
    fn image_lighting_needs_an_image() {
        let mut scene = Scene::default_scene();
        scene.environment.image = None;
        let settings = ReferenceSettings { lighting: LightingMode::Image, ..settings(GeometryMode::Real) };
        let err = render_reference(&scene, &settings, &|_, _| {}).unwrap_err();
        assert_eq!(err, ReferenceError::NoEnvironmentImage(NoEnvironmentImage));
    }
}
