//! The surfaces the reference traces rays against: triangle meshes, analytic spheres and
//! finite rectangles (the scene's planes), all in one [`Bvh`].
//!
//! Surfaces are two-sided except spheres, which are hit only where a ray enters them
//! (solid balls seen from outside; from inside, a ray meets nothing of that sphere). The
//! latter gives the proxy semantics of [`super::GeometryMode::Proxies`]: a proxy that
//! contains the receiver point does not occlude it.

use glam::Vec3;

use super::bvh::{Aabb, Bvh};
use super::triangle::{intersect, ShearedRay};

/// An analytic sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: Vec3,
    /// Finite and > 0.
    pub radius: f32,
    /// Diffuse albedo, linear.
    pub albedo: Vec3,
}

/// A finite plane: the rectangle `center + a * half_u + b * half_v`, `|a|, |b| <= 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub center: Vec3,
    /// Half of one side, as a vector in the plane.
    pub half_u: Vec3,
    /// Half of the other side, orthogonal to `half_u`.
    pub half_v: Vec3,
    /// Diffuse albedo, linear.
    pub albedo: Vec3,
}

/// A triangle list in world space.
#[derive(Clone, Copy, Debug)]
pub struct MeshRef<'a> {
    pub positions: &'a [Vec3],
    /// Per-vertex normals (same length as `positions`) or empty for flat shading.
    pub normals: &'a [Vec3],
    /// Three indices per triangle.
    pub indices: &'a [u32],
    /// Diffuse albedo, linear.
    pub albedo: Vec3,
}

/// Malformed input to [`GeometryBuilder`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error("mesh {mesh}: index count {count} is not a multiple of 3")]
    IndexCount { mesh: usize, count: usize },
    #[error("mesh {mesh}: index {index} out of range for {vertices} vertices")]
    IndexRange { mesh: usize, index: u32, vertices: usize },
    #[error("mesh {mesh}: {normals} normals for {positions} positions")]
    NormalCount { mesh: usize, normals: usize, positions: usize },
    #[error("sphere {sphere}: radius {radius} is not finite and positive")]
    SphereRadius { sphere: usize, radius: f32 },
    #[error("rectangle {rect}: its half sides must be non-zero and orthogonal")]
    RectAxes { rect: usize },
}

/// One triangle with its vertex normals.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    positions: [Vec3; 3],
    normals: Option<[Vec3; 3]>,
    albedo: Vec3,
}

/// What a BVH primitive is.
#[derive(Clone, Copy, Debug)]
enum Primitive {
    Triangle(u32),
    Sphere(u32),
    Rect(u32),
}

/// Collects surfaces, then builds the [`Geometry`].
#[derive(Clone, Debug, Default)]
pub struct GeometryBuilder {
    triangles: Vec<Triangle>,
    spheres: Vec<Sphere>,
    rects: Vec<Rect>,
    meshes: usize,
}

impl GeometryBuilder {
    /// An empty builder.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a triangle mesh. Degenerate triangles are kept (rays never hit them).
    ///
    /// # Errors
    /// Index count not a multiple of 3, an index out of range, or a normal count that
    /// is neither 0 nor the vertex count.
    pub fn add_mesh(&mut self, mesh: MeshRef<'_>) -> Result<&mut Self, GeometryError> {
        let id = self.meshes;
        let vertices = mesh.positions.len();
        if !mesh.indices.len().is_multiple_of(3) {
            return Err(GeometryError::IndexCount { mesh: id, count: mesh.indices.len() });
        }
        if !mesh.normals.is_empty() && mesh.normals.len() != vertices {
            return Err(GeometryError::NormalCount {
                mesh: id,
                normals: mesh.normals.len(),
                positions: vertices,
            });
        }
        if let Some(&index) = mesh.indices.iter().find(|&&i| i as usize >= vertices) {
            return Err(GeometryError::IndexRange { mesh: id, index, vertices });
        }
        for tri in mesh.indices.chunks_exact(3) {
            let corners = [tri[0], tri[1], tri[2]].map(|i| i as usize);
            let normals = (!mesh.normals.is_empty()).then(|| corners.map(|i| mesh.normals[i]));
            self.triangles.push(Triangle {
                positions: corners.map(|i| mesh.positions[i]),
                normals,
                albedo: mesh.albedo,
            });
        }
        self.meshes += 1;
        Ok(self)
    }

    /// Adds an analytic sphere.
    ///
    /// # Errors
    /// A radius that is not finite and positive.
    pub fn add_sphere(&mut self, sphere: Sphere) -> Result<&mut Self, GeometryError> {
        if !(sphere.radius.is_finite() && sphere.radius > 0.0) {
            return Err(GeometryError::SphereRadius { sphere: self.spheres.len(), radius: sphere.radius });
        }
        self.spheres.push(sphere);
        Ok(self)
    }

    /// Adds a finite rectangle.
    ///
    /// # Errors
    /// Zero or non-orthogonal half sides.
    pub fn add_rect(&mut self, rect: Rect) -> Result<&mut Self, GeometryError> {
        let (lu, lv) = (rect.half_u.length(), rect.half_v.length());
        let orthogonal = rect.half_u.dot(rect.half_v).abs() <= 1e-4 * lu * lv;
        if !(lu > 0.0 && lv > 0.0 && lu.is_finite() && lv.is_finite() && orthogonal) {
            return Err(GeometryError::RectAxes { rect: self.rects.len() });
        }
        self.rects.push(rect);
        Ok(self)
    }

    /// Builds the hierarchy over everything added.
    #[must_use]
    pub fn build(self) -> Geometry {
        let mut prims = Vec::with_capacity(self.triangles.len() + self.spheres.len() + self.rects.len());
        let mut boxes = Vec::with_capacity(prims.capacity());
        for (i, t) in self.triangles.iter().enumerate() {
            prims.push(Primitive::Triangle(i as u32));
            boxes.push(Aabb::from_points(&t.positions));
        }
        for (i, s) in self.spheres.iter().enumerate() {
            prims.push(Primitive::Sphere(i as u32));
            boxes.push(Aabb { min: s.center - s.radius, max: s.center + s.radius });
        }
        for (i, r) in self.rects.iter().enumerate() {
            prims.push(Primitive::Rect(i as u32));
            let e = r.half_u.abs() + r.half_v.abs();
            boxes.push(Aabb { min: r.center - e, max: r.center + e });
        }
        let bvh = Bvh::build(&boxes);
        Geometry { bvh, prims, triangles: self.triangles, spheres: self.spheres, rects: self.rects }
    }
}

/// A ray's closest surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter (the direction is unit in every public query, so a distance).
    pub t: f32,
    /// World-space hit point.
    pub position: Vec3,
    /// Unit geometric normal, on the side the ray came from.
    pub geometric_normal: Vec3,
    /// Unit shading normal (interpolated vertex normals for meshes), flipped onto the
    /// side of `geometric_normal`.
    pub shading_normal: Vec3,
    /// Diffuse albedo of the surface.
    pub albedo: Vec3,
}

/// Traceable surfaces. Build with [`GeometryBuilder`].
#[derive(Clone, Debug)]
pub struct Geometry {
    bvh: Bvh,
    prims: Vec<Primitive>,
    triangles: Vec<Triangle>,
    spheres: Vec<Sphere>,
    rects: Vec<Rect>,
}

impl Geometry {
    /// Geometry that nothing hits.
    #[must_use]
    pub fn empty() -> Self {
        GeometryBuilder::new().build()
    }

    /// Number of primitives (triangles, spheres and rectangles).
    #[must_use]
    pub fn len(&self) -> usize {
        self.prims.len()
    }

    /// Whether there is nothing to hit.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.prims.is_empty()
    }

    /// Box of all surfaces (empty box for empty geometry).
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// The closest surface along `origin + t * dir`, `0 < t < t_max`, `dir` unit.
    #[must_use]
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        let sheared = ShearedRay::new(origin, dir);
        let mut barycentric = [0.0f32; 3];
        let (prim, t) =
            self.bvh.closest(origin, dir, t_max, |prim, t_max| match self.prims[prim as usize] {
                Primitive::Triangle(i) => {
                    let [a, b, c] = self.triangles[i as usize].positions;
                    let hit = intersect(&sheared, a, b, c, t_max)?;
                    barycentric = hit.barycentric;
                    Some(hit.t)
                }
                Primitive::Sphere(i) => sphere_entry(&self.spheres[i as usize], origin, dir, t_max),
                Primitive::Rect(i) => rect_hit(&self.rects[i as usize], origin, dir, t_max),
            })?;
        let position = origin + dir * t;
        let (geometric, shading, albedo) = match self.prims[prim as usize] {
            Primitive::Triangle(i) => {
                let tri = &self.triangles[i as usize];
                let [a, b, c] = tri.positions;
                let geometric = (b - a).cross(c - a).normalize_or(Vec3::Y);
                let shading = tri.normals.map_or(geometric, |n| {
                    (n[0] * barycentric[0] + n[1] * barycentric[1] + n[2] * barycentric[2])
                        .normalize_or(geometric)
                });
                (geometric, shading, tri.albedo)
            }
            Primitive::Sphere(i) => {
                let s = &self.spheres[i as usize];
                let n = ((position - s.center) / s.radius).normalize_or(-dir);
                (n, n, s.albedo)
            }
            Primitive::Rect(i) => {
                let r = &self.rects[i as usize];
                let n = r.half_u.cross(r.half_v).normalize_or(Vec3::Y);
                (n, n, r.albedo)
            }
        };
        // Face the ray's origin, and keep the shading normal on the same side: a mesh's
        // winding need not agree with its vertex normals.
        let geometric_normal = if geometric.dot(dir) > 0.0 { -geometric } else { geometric };
        let shading_normal = if shading.dot(geometric_normal) < 0.0 { -shading } else { shading };
        Some(Hit { t, position, geometric_normal, shading_normal, albedo })
    }

    /// Brute-force closest hit distance over every primitive (the tests' ground truth).
    #[cfg(test)]
    pub(crate) fn closest_t_brute_force(&self, origin: Vec3, dir: Vec3) -> Option<f32> {
        let sheared = ShearedRay::new(origin, dir);
        self.prims
            .iter()
            .filter_map(|p| match *p {
                Primitive::Triangle(i) => {
                    let [a, b, c] = self.triangles[i as usize].positions;
                    intersect(&sheared, a, b, c, f32::INFINITY).map(|h| h.t)
                }
                Primitive::Sphere(i) => sphere_entry(&self.spheres[i as usize], origin, dir, f32::INFINITY),
                Primitive::Rect(i) => rect_hit(&self.rects[i as usize], origin, dir, f32::INFINITY),
            })
            .min_by(f32::total_cmp)
    }
}

/// Distance at which the ray (unit `dir`) enters the sphere, if in `(0, t_max)`.
///
/// Uses the numerically stable form of the quadratic (the discriminant from the
/// perpendicular distance, as in Ray Tracing Gems ch. 7) so small spheres far from the
/// origin keep their precision.
fn sphere_entry(s: &Sphere, origin: Vec3, dir: Vec3, t_max: f32) -> Option<f32> {
    let f = origin - s.center;
    let b = -f.dot(dir);
    let perp = f + dir * b;
    let disc = s.radius * s.radius - perp.length_squared();
    if disc < 0.0 {
        return None;
    }
    // Entry root: t0 = b - sqrt(disc); a ray starting inside has t0 <= 0 and misses.
    let t0 = b - disc.sqrt();
    (t0 > 0.0 && t0 < t_max).then_some(t0)
}

/// Distance at which the ray meets the rectangle (either side), if in `(0, t_max)`.
fn rect_hit(r: &Rect, origin: Vec3, dir: Vec3, t_max: f32) -> Option<f32> {
    let n = r.half_u.cross(r.half_v);
    let denom = n.dot(dir);
    if denom == 0.0 {
        return None;
    }
    let t = n.dot(r.center - origin) / denom;
    if !(t > 0.0 && t < t_max) {
        return None;
    }
    let q = origin + dir * t - r.center;
    let a = q.dot(r.half_u) / r.half_u.length_squared();
    let b = q.dot(r.half_v) / r.half_v.length_squared();
    (a.abs() <= 1.0 && b.abs() <= 1.0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::sampling::item_rng;
    use rand::Rng;

    fn random_unit(rng: &mut impl Rng) -> Vec3 {
        loop {
            let v = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if (1e-4..1.0).contains(&v.length_squared()) {
                return v.normalize();
            }
        }
    }

    /// BVH closest hits equal brute force over a random soup of triangles, spheres and
    /// rectangles. Exact equality: both paths run the same primitive tests.
    #[test]
    fn bvh_matches_brute_force_on_random_soup() {
        let mut rng = item_rng(31, 0);
        let mut positions = Vec::new();
        for _ in 0..600 {
            let c = Vec3::new(rng.random(), rng.random(), rng.random()) * 4.0;
            for _ in 0..3 {
                positions.push(c + random_unit(&mut rng) * rng.random_range(0.05..0.5));
            }
        }
        let indices: Vec<u32> = (0..positions.len() as u32).collect();
        let mut builder = GeometryBuilder::new();
        builder
            .add_mesh(MeshRef { positions: &positions, normals: &[], indices: &indices, albedo: Vec3::ONE })
            .unwrap();
        for _ in 0..20 {
            let center = Vec3::new(rng.random(), rng.random(), rng.random()) * 4.0;
            builder
                .add_sphere(Sphere { center, radius: rng.random_range(0.05..0.4), albedo: Vec3::ONE })
                .unwrap();
        }
        builder
            .add_rect(Rect {
                center: Vec3::new(2.0, -0.5, 2.0),
                half_u: Vec3::X * 3.0,
                half_v: Vec3::Z * 2.0,
                albedo: Vec3::ONE,
            })
            .unwrap();
        let geometry = builder.build();
        let mut hits = 0;
        for _ in 0..3000 {
            let origin = Vec3::new(rng.random(), rng.random(), rng.random()) * 6.0 - 1.0;
            let dir = random_unit(&mut rng);
            let tree = geometry.closest_hit(origin, dir, f32::INFINITY).map(|h| h.t);
            assert_eq!(tree, geometry.closest_t_brute_force(origin, dir));
            hits += usize::from(tree.is_some());
        }
        assert!(hits > 500, "only {hits} rays hit anything");
    }

    /// The same on the Stanford bunny (1000 triangles), rays aimed at its bounding box.
    #[test]
    fn bvh_matches_brute_force_on_bunny() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/models/bunny_1k.obj");
        let (models, _) = tobj::load_obj(path, &tobj::GPU_LOAD_OPTIONS)
            .unwrap_or_else(|e| panic!("shipped test data {path} is missing or unreadable: {e}"));
        let mut builder = GeometryBuilder::new();
        let mut triangles = 0;
        let mut meshes = Vec::new();
        for model in &models {
            let m = &model.mesh;
            let positions: Vec<Vec3> =
                m.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
            let normals: Vec<Vec3> = m.normals.chunks_exact(3).map(|n| Vec3::new(n[0], n[1], n[2])).collect();
            triangles += m.indices.len() / 3;
            meshes.push((positions, normals, m.indices.clone()));
        }
        for (positions, normals, indices) in &meshes {
            builder.add_mesh(MeshRef { positions, normals, indices, albedo: Vec3::ONE }).unwrap();
        }
        assert_eq!(triangles, 1000);
        let geometry = builder.build();
        let bounds = geometry.bounds();
        let mut rng = item_rng(32, 0);
        let mut hits = 0;
        for _ in 0..3000 {
            let target =
                bounds.min + (bounds.max - bounds.min) * Vec3::new(rng.random(), rng.random(), rng.random());
            let origin = bounds.center() + random_unit(&mut rng) * (bounds.max - bounds.min).length() * 2.0;
            let dir = (target - origin).normalize();
            let hit = geometry.closest_hit(origin, dir, f32::INFINITY);
            assert_eq!(hit.map(|h| h.t), geometry.closest_t_brute_force(origin, dir));
            if let Some(h) = hit {
                hits += 1;
                assert!(
                    h.geometric_normal.dot(dir) <= 0.0 && h.shading_normal.dot(h.geometric_normal) >= 0.0
                );
            }
        }
        assert!(hits > 500, "only {hits} rays hit the bunny");
    }

    #[test]
    fn spheres_are_entered_only() {
        let s = Sphere { center: Vec3::ZERO, radius: 1.0, albedo: Vec3::ONE };
        assert_eq!(sphere_entry(&s, Vec3::new(0.0, 0.0, 3.0), -Vec3::Z, f32::INFINITY), Some(2.0));
        assert_eq!(sphere_entry(&s, Vec3::ZERO, Vec3::X, f32::INFINITY), None, "from inside");
        assert_eq!(sphere_entry(&s, Vec3::new(0.0, 0.0, 3.0), Vec3::Z, f32::INFINITY), None, "behind");
        assert_eq!(sphere_entry(&s, Vec3::new(0.0, 1.01, 3.0), -Vec3::Z, f32::INFINITY), None, "miss");
        // A tiny sphere far away keeps its precision (the naive quadratic loses it).
        let tiny = Sphere { center: Vec3::new(0.0, 0.0, -1.0e4), radius: 1.0e-2, albedo: Vec3::ONE };
        let t = sphere_entry(&tiny, Vec3::new(0.0, 0.005, 0.0), -Vec3::Z, f32::INFINITY).unwrap();
        let exact = 1.0e4 - (1.0e-4_f32 - 0.005 * 0.005).sqrt();
        assert!((t - exact).abs() < 2e-3, "{t} vs {exact}");
    }

    #[test]
    fn rect_bounds_and_normals() {
        let r =
            Rect { center: Vec3::ZERO, half_u: Vec3::X * 2.0, half_v: -Vec3::Z, albedo: Vec3::splat(0.5) };
        let mut b = GeometryBuilder::new();
        b.add_rect(r).unwrap();
        let g = b.build();
        let hit = g.closest_hit(Vec3::new(1.9, 1.0, 0.9), -Vec3::Y, f32::INFINITY).unwrap();
        assert_eq!(hit.geometric_normal, Vec3::Y);
        let below = g.closest_hit(Vec3::new(1.9, -1.0, 0.9), Vec3::Y, f32::INFINITY).unwrap();
        assert_eq!(below.geometric_normal, -Vec3::Y);
        assert!(g.closest_hit(Vec3::new(2.1, 1.0, 0.0), -Vec3::Y, f32::INFINITY).is_none());
        assert!(g.closest_hit(Vec3::new(0.0, 1.0, 1.1), -Vec3::Y, f32::INFINITY).is_none());
    }

    #[test]
    fn builder_rejects_bad_input() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let mut b = GeometryBuilder::new();
        let mesh = |indices: &'static [u32], normals: &'static [Vec3]| MeshRef {
            positions: &p,
            normals,
            indices,
            albedo: Vec3::ONE,
        };
        assert!(matches!(b.add_mesh(mesh(&[0, 1], &[])), Err(GeometryError::IndexCount { .. })));
        assert!(matches!(b.add_mesh(mesh(&[0, 1, 3], &[])), Err(GeometryError::IndexRange { index: 3, .. })));
        assert!(matches!(b.add_mesh(mesh(&[0, 1, 2], &[Vec3::Z])), Err(GeometryError::NormalCount { .. })));
        assert!(b.add_sphere(Sphere { center: Vec3::ZERO, radius: 0.0, albedo: Vec3::ONE }).is_err());
        let skew =
            Rect { center: Vec3::ZERO, half_u: Vec3::X, half_v: Vec3::new(1.0, 1.0, 0.0), albedo: Vec3::ONE };
        assert!(b.add_rect(skew).is_err());
    }
}
