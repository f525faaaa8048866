//! Random test scenes for `proxygi accuracy`: spheres resting on, sunk into,
//! floating over and overlapping a ground plane, or a group of walking mannequins, under an
//! equirect sky, generated from a seed.
//!
//! A scene is generated as scene-file JSON ([`RandomScene::to_json`]) and built through
//! [`Scene::from_json_str`], so what is measured is exactly what a dumped file reloads. The
//! generator is deterministic: a PCG64 stream seeded with the seed (and the scene family),
//! and nothing else (no clock, no thread order).

use std::path::Path;

use glam::{Quat, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde_json::json;

use crate::{Scene, SceneError};

/// Fewest and most spheres of a sphere scene.
pub const SPHERE_COUNT: std::ops::RangeInclusive<usize> = 3..=12;
/// Mannequins of a mannequin scene.
pub const MANNEQUIN_COUNT: usize = 5;
/// Scene time of every random scene, seconds (the mannequins' walk is posed at it).
const SCENE_TIME: f32 = 0.7;
/// Radii of the spheres, metres.
const RADIUS: std::ops::Range<f32> = 0.25..0.7;
/// Clearance between spheres that are not meant to overlap, metres.
const CLEARANCE: f32 = 0.05;
/// Placement attempts per sphere before the layout disc grows.
const ATTEMPTS: usize = 64;

/// How a sphere meets the ground plane `y = 0` and the other spheres.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SphereKind {
    /// Touching the ground: centre at height `r`.
    Rest,
    /// Centre below the ground, between `0.1 r` and `0.6 r` deep: a cap shows.
    Sink,
    /// Above the ground with a gap of `0.1 r` to `1.5 r` under it.
    Float,
    /// Intersecting an earlier sphere (centres `0.5` to `0.9` of the radii's sum apart),
    /// its centre above `-0.5 r`.
    Overlap,
}

impl SphereKind {
    const ALL: [Self; 4] = [Self::Rest, Self::Sink, Self::Float, Self::Overlap];
}

/// One generated sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomSphere {
    pub center: Vec3,
    pub radius: f32,
    pub albedo: Vec3,
    pub kind: SphereKind,
}

/// One generated mannequin (the built-in model), standing on the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomMannequin {
    pub translation: Vec3,
    /// Rotation about +Y, radians.
    pub heading: f32,
    pub scale: f32,
    pub albedo: Vec3,
    /// Offset into the walk cycle, seconds.
    pub time_offset: f32,
}

/// Which family a random scene belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    Spheres,
    Mannequins,
}

/// A generated scene, before it becomes a [`Scene`].
#[derive(Clone, Debug, PartialEq)]
pub struct RandomScene {
    pub family: Family,
    pub seed: u64,
    pub spheres: Vec<RandomSphere>,
    pub mannequins: Vec<RandomMannequin>,
    /// Rotation of the sky about +Y, degrees (moves the sun around the scene).
    pub sky_rotation_deg: f32,
    /// Camera eye and target, world space.
    pub eye: Vec3,
    pub target: Vec3,
    /// Half the side of the square ground plane, metres.
    pub ground_half_extent: f32,
}

fn rng_for(family: Family, seed: u64) -> Pcg64 {
    let salt = match family {
        Family::Spheres => 0x5348_4552_4553_0000,
        Family::Mannequins => 0x4d41_4e4e_4551_0000,
    };
    Pcg64::seed_from_u64(seed ^ salt)
}

fn albedo(rng: &mut Pcg64) -> Vec3 {
    Vec3::new(rng.random_range(0.15..0.9), rng.random_range(0.15..0.9), rng.random_range(0.15..0.9))
}

/// A point of the disc of radius `r` about the origin, on the ground.
fn disc_point(rng: &mut Pcg64, r: f32) -> Vec3 {
    let (rho, phi) = (r * rng.random::<f32>().sqrt(), std::f32::consts::TAU * rng.random::<f32>());
    Vec3::new(rho * phi.cos(), 0.0, rho * phi.sin())
}

fn separated(c: Vec3, r: f32, others: &[RandomSphere]) -> bool {
    others.iter().all(|o| (o.center - c).length() > o.radius + r + CLEARANCE)
}

/// A camera looking down at about 35 degrees onto the disc of radius `extent` about the
/// origin, from a random side, far enough back that the disc fills the view.
fn camera(rng: &mut Pcg64, extent: f32) -> (Vec3, Vec3) {
    let azimuth = std::f32::consts::TAU * rng.random::<f32>();
    let elevation = rng.random_range(30.0f32..42.0).to_radians();
    let distance = 2.6 * extent + 2.0;
    let dir = Vec3::new(elevation.cos() * azimuth.cos(), elevation.sin(), elevation.cos() * azimuth.sin());
    let target = Vec3::new(0.0, 0.3, 0.0);
    (target + dir * distance, target)
}

impl RandomScene {
    /// The sphere scene of `seed`: 3 to 12 spheres of every [`SphereKind`] (the first is never
    /// an overlap, having nothing to overlap), no two non-overlapping spheres closer than
    /// 5 cm.
    #[must_use]
    pub fn spheres(seed: u64) -> Self {
        let mut rng = rng_for(Family::Spheres, seed);
        let count = rng.random_range(SPHERE_COUNT);
        let mut spheres: Vec<RandomSphere> = Vec::with_capacity(count);
        let mut extent = 1.0 + 0.25 * count as f32;
        while spheres.len() < count {
            let kind = if spheres.is_empty() {
                SphereKind::ALL[rng.random_range(0..3)]
            } else {
                SphereKind::ALL[rng.random_range(0..4)]
            };
            let radius = rng.random_range(RADIUS);
            let placed = (0..ATTEMPTS).find_map(|_| {
                let center = match kind {
                    SphereKind::Rest => disc_point(&mut rng, extent) + Vec3::Y * radius,
                    SphereKind::Sink => {
                        disc_point(&mut rng, extent) - Vec3::Y * (radius * rng.random_range(0.1..0.6))
                    }
                    SphereKind::Float => {
                        disc_point(&mut rng, extent) + Vec3::Y * (radius * (1.0 + rng.random_range(0.1..1.5)))
                    }
                    SphereKind::Overlap => {
                        let other = spheres[rng.random_range(0..spheres.len())];
                        let azimuth = std::f32::consts::TAU * rng.random::<f32>();
                        let elevation = rng.random_range(-0.35f32..1.0);
                        let dir = Vec3::new(
                            elevation.cos() * azimuth.cos(),
                            elevation.sin(),
                            elevation.cos() * azimuth.sin(),
                        );
                        let c = other.center + dir * ((other.radius + radius) * rng.random_range(0.5..0.9));
                        if c.y < -0.5 * radius {
                            return None;
                        }
                        return Some(c);
                    }
                };
                separated(center, radius, &spheres).then_some(center)
            });
            match placed {
                Some(center) => spheres.push(RandomSphere { center, radius, albedo: albedo(&mut rng), kind }),
                None => extent *= 1.1,
            }
        }
        let extent = spheres.iter().map(|s| s.center.x.hypot(s.center.z) + s.radius).fold(1.0, f32::max);
        let sky_rotation_deg = rng.random_range(0.0..360.0);
        let (eye, target) = camera(&mut rng, extent);
        Self {
            family: Family::Spheres,
            seed,
            spheres,
            mannequins: Vec::new(),
            sky_rotation_deg,
            eye,
            target,
            ground_half_extent: 4.0 * extent + 6.0,
        }
    }

    /// The mannequin scene of `seed`: [`MANNEQUIN_COUNT`] built-in mannequins (scale 0.9 to
    /// 1.1, random heading and walk phase) standing 0.6 to 1.6 m apart, close enough that
    /// their shadows fall on one another.
    #[must_use]
    pub fn mannequins(seed: u64) -> Self {
        let mut rng = rng_for(Family::Mannequins, seed);
        let mut mannequins: Vec<RandomMannequin> = Vec::with_capacity(MANNEQUIN_COUNT);
        let mut extent = 1.6f32;
        while mannequins.len() < MANNEQUIN_COUNT {
            let placed = (0..ATTEMPTS).find_map(|_| {
                let p = disc_point(&mut rng, extent);
                mannequins.iter().all(|m| (m.translation - p).length() > 0.6).then_some(p)
            });
            match placed {
                Some(translation) => mannequins.push(RandomMannequin {
                    translation,
                    heading: std::f32::consts::TAU * rng.random::<f32>(),
                    scale: rng.random_range(0.9..1.1),
                    albedo: albedo(&mut rng),
                    time_offset: rng.random_range(0.0..2.0),
                }),
                None => extent *= 1.1,
            }
        }
        let extent = mannequins.iter().map(|m| m.translation.length() + 0.5).fold(1.0, f32::max);
        let sky_rotation_deg = rng.random_range(0.0..360.0);
        let (eye, mut target) = camera(&mut rng, extent);
        target.y = 0.8;
        Self {
            family: Family::Mannequins,
            seed,
            spheres: Vec::new(),
            mannequins,
            sky_rotation_deg,
            eye,
            target,
            ground_half_extent: 4.0 * extent + 6.0,
        }
    }

    /// The scene's name: `spheres-SEED` or `mannequins-SEED`.
    #[must_use]
    pub fn name(&self) -> String {
        match self.family {
            Family::Spheres => format!("spheres-{}", self.seed),
            Family::Mannequins => format!("mannequins-{}", self.seed),
        }
    }

    /// The scene file, lit by the equirect image `sky` (written as given: pass an absolute
    /// path for a file that opens from anywhere).
    #[must_use]
    pub fn to_json(&self, sky: &Path) -> String {
        let v3 = |v: Vec3| [v.x, v.y, v.z];
        let spheres: Vec<_> = self
            .spheres
            .iter()
            .map(|s| json!({"center": v3(s.center), "radius": s.radius, "albedo": v3(s.albedo)}))
            .collect();
        let meshes: Vec<_> = self
            .mannequins
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let q = Quat::from_rotation_y(m.heading);
                json!({
                    "builtin": "mannequin",
                    "name": format!("mannequin {i}"),
                    "transform": {"translation": v3(m.translation), "rotation_quat": [q.x, q.y, q.z, q.w], "scale": m.scale},
                    "albedo": v3(m.albedo),
                    "time_offset": m.time_offset,
                })
            })
            .collect();
        let kinds: Vec<_> =
            self.spheres.iter().map(|s| serde_json::to_value(s.kind).unwrap_or_default()).collect();
        let description = match self.family {
            Family::Spheres => format!(
                "proxygi accuracy: random sphere scene, seed {}; sphere kinds in order: {}",
                self.seed,
                serde_json::Value::from(kinds)
            ),
            Family::Mannequins => {
                format!("proxygi accuracy: random mannequin scene, seed {}", self.seed)
            }
        };
        let doc = json!({
            "description": description,
            "camera": {"eye": v3(self.eye), "target": v3(self.target), "up": [0.0, 1.0, 0.0], "fov_y_deg": 40.0},
            "environment": {"equirect": sky.to_string_lossy(), "intensity": 1.0, "rotation_y_deg": self.sky_rotation_deg},
            "planes": [{"point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0], "half_extent": self.ground_half_extent, "albedo": [0.6, 0.6, 0.6]}],
            "spheres": spheres,
            "meshes": meshes,
            "time": SCENE_TIME,
        });
        serde_json::to_string_pretty(&doc).unwrap_or_default()
    }

    /// The [`Scene`] of [`Self::to_json`].
    ///
    /// # Errors
    /// The sky image cannot be loaded (the scene's own fields are always valid).
    pub fn build(&self, sky: &Path) -> Result<Scene, SceneError> {
        Scene::from_json_str(&self.to_json(sky), Path::new("."), &self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kind is what it claims, for many seeds, and the same seed gives the same scene.
    #[test]
    fn kinds_hold_and_generation_is_deterministic() {
        let mut seen = std::collections::HashSet::new();
        for seed in 0..200 {
            let scene = RandomScene::spheres(seed);
            assert_eq!(scene, RandomScene::spheres(seed));
            assert!(SPHERE_COUNT.contains(&scene.spheres.len()));
            for (i, s) in scene.spheres.iter().enumerate() {
                seen.insert(s.kind);
                let (y, r) = (s.center.y, s.radius);
                assert!(RADIUS.contains(&r));
                let intersects = |o: &RandomSphere| (o.center - s.center).length() < o.radius + r;
                match s.kind {
                    SphereKind::Rest => assert!((y - r).abs() < 1e-5, "rest: {y} vs {r}"),
                    SphereKind::Sink => assert!(y < 0.0 && y > -r, "sink: {y} vs {r}"),
                    SphereKind::Float => assert!(y - r > 0.0, "float: {y} vs {r}"),
                    SphereKind::Overlap => {
                        assert!(scene.spheres[..i].iter().any(intersects), "overlap {i} of seed {seed}");
                        assert!(y > -0.5 * r);
                    }
                }
                if s.kind != SphereKind::Overlap {
                    // Only overlaps intersect: a non-overlap sphere meets nothing placed before it.
                    assert!(!scene.spheres[..i].iter().any(intersects), "seed {seed} sphere {i}");
                }
            }
        }
        assert_eq!(seen.len(), 4, "every kind occurs");
        assert_ne!(RandomScene::spheres(1), RandomScene::spheres(2));
        assert_eq!(RandomScene::mannequins(3), RandomScene::mannequins(3));
    }

    /// The JSON builds through the scene-file loader: one proxy per sphere, the camera and
    /// time as generated.
    #[test]
    fn scenes_build_through_the_scene_file() {
        let sky =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/skies/spiaggia_di_mondello_1k.hdr");
        let random = RandomScene::spheres(4);
        let scene = random.build(&sky).unwrap();
        assert_eq!(scene.pose_at(scene.time).proxies.len(), random.spheres.len());
        assert_eq!(scene.camera.eye, random.eye);
        assert_eq!(scene.time, SCENE_TIME);
        assert!(scene.environment.image.is_some());
        let crowd = RandomScene::mannequins(1).build(&sky).unwrap();
        assert!(crowd.pose_at(crowd.time).proxies.len() > MANNEQUIN_COUNT);
        let err = random.build(Path::new("/nonexistent/sky.hdr")).unwrap_err().to_string();
        assert!(err.contains("sky.hdr"), "{err}");
    }

    #[test]
    fn mannequins_stand_apart_on_the_ground() {
        let scene = RandomScene::mannequins(1);
        assert_eq!(scene.mannequins.len(), MANNEQUIN_COUNT);
        for (i, a) in scene.mannequins.iter().enumerate() {
            assert_eq!(a.translation.y, 0.0);
            for b in &scene.mannequins[i + 1..] {
                assert!((a.translation - b.translation).length() > 0.6);
            }
        }
    }
}
