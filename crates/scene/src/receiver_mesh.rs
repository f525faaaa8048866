//! The receiver mesh of the vertex-based baseline (SHEXP, Ren et al. 2006; the left image of
//! PG07 Fig. 6, "60767 vertices"): every receiver of a posed scene as one triangle mesh whose
//! vertices are the shading samples.
//!
//! * **Planar receivers** (the scene's ground planes: meshes of at most four vertices that
//!   share one normal and one plane) are re-meshed: a quadtree over the plane's rectangle is
//!   refined wherever its cell size exceeds the local spacing
//!   `s(x) = lambda * min_i (r_i + d_i(x))`, with `d_i(x)` the distance from `x`
//!   to the surface of proxy `i` (radius `r_i`). A proxy's shadow and bounce light on the
//!   ground vary on the scale of the distance to it, so this keeps a constant angular
//!   resolution as seen from each proxy; beyond every sphere of influence the irradiance of a
//!   plane is constant and a coarse mesh interpolates it exactly. The quadtree's cell corners
//!   are Delaunay-triangulated (spade), so hanging corners never leave cracks. The spacing is
//!   not capped far from the proxies: a cap would make every far cell split at the same
//!   `lambda`, and the vertex count jump.
//! * **Every other mesh** (characters, scene spheres) enters as posed by the CPU skinning
//!   ([`crate::posed_triangles`]), unchanged.
//!
//! `lambda` is found by bisection so that the whole mesh has about
//! [`ReceiverMeshSpec::target_vertices`] vertices. Albedo is per vertex: the mesh's albedo
//! factor (textures are not sampled; the baseline shades irradiance).

use glam::{DVec2, Vec3};
use proxygi_core::{ObjectId, Proxy};
use spade::{DelaunayTriangulation, Point2, Triangulation};

use crate::model::{RenderMesh, ScenePose};
use crate::shapes::tangent_frame;
use crate::skinning::posed_triangles;
use crate::Scene;

/// PG07 Fig. 6's vertex count, rounded: the default target.
pub const DEFAULT_TARGET_VERTICES: usize = 60_000;

/// Deepest quadtree level (cells of `1/2^16` of the plane's side).
const MAX_DEPTH: u32 = 16;

/// How the receiver mesh is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReceiverMeshSpec {
    /// Vertices wanted in total (re-meshed planes plus the other meshes); met to within
    /// the quadtree's granularity (a few percent).
    pub target_vertices: usize,
    /// Bisection steps on `log lambda` (each builds every plane's quadtree once).
    pub calibration_steps: u32,
}

impl Default for ReceiverMeshSpec {
    fn default() -> Self {
        Self { target_vertices: DEFAULT_TARGET_VERTICES, calibration_steps: 24 }
    }
}

/// Why a receiver mesh could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ReceiverMeshError {
    /// A ground point was rejected by the triangulation (not finite).
    #[error("cannot triangulate the ground plane: {0}")]
    Triangulation(#[from] spade::InsertionError),
    /// The meshes alone need more vertices than a `u32` index can address.
    #[error("{0} vertices do not fit 32-bit indices")]
    TooManyVertices(usize),
}

/// The receivers as one mesh: the vertex method's shading samples.
#[derive(Clone, Debug, PartialEq)]
pub struct ReceiverMesh {
    /// World-space vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3>,
    /// Linear albedo per vertex.
    pub albedo: Vec<Vec3>,
    /// The object each vertex lies on ([`RenderMesh::object`](crate::RenderMesh::object)).
    pub objects: Vec<ObjectId>,
    /// Triangles, counter-clockwise seen from the side the normals point to.
    pub indices: Vec<u32>,
    /// How many of the vertices (the first ones) belong to re-meshed planes.
    pub ground_vertices: usize,
}

impl ReceiverMesh {
    /// Number of vertices.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// A planar receiver: the rectangle `origin + (min + uv).x t + (min + uv).y b`,
/// `uv` in `[0, extent]`, with `side` the longer of the two extents.
#[derive(Clone, Copy, Debug)]
struct Plane {
    origin: Vec3,
    normal: Vec3,
    tangent: Vec3,
    bitangent: Vec3,
    min: DVec2,
    extent: DVec2,
    side: f64,
    albedo: Vec3,
}

impl Plane {
    /// The plane of a mesh of at most four coplanar vertices with one shared normal.
    fn of(mesh: &RenderMesh, positions: &[Vec3], normals: &[Vec3]) -> Option<Self> {
        if positions.len() < 3 || positions.len() > 4 || mesh.indices.len() < 3 {
            return None;
        }
        let normal = normals[0].try_normalize()?;
        let origin = positions[0];
        let flat = normals.iter().all(|n| n.normalize_or_zero().dot(normal) > 1.0 - 1e-6)
            && positions
                .iter()
                .all(|p| (*p - origin).dot(normal).abs() <= 1e-5 * (1.0 + (*p - origin).length()));
        if !flat {
            return None;
        }
        let (tangent, bitangent) = tangent_frame(normal);
        let uv = |p: Vec3| {
            DVec2::new(f64::from((p - origin).dot(tangent)), f64::from((p - origin).dot(bitangent)))
        };
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for p in positions {
            lo = lo.min(uv(*p));
            hi = hi.max(uv(*p));
        }
        let extent = hi - lo;
        let side = extent.max_element();
        (extent.min_element() > 0.0).then_some(Self {
            origin,
            normal,
            tangent,
            bitangent,
            min: lo,
            extent,
            side,
            albedo: mesh.albedo,
        })
    }

    fn point(&self, uv: DVec2) -> Vec3 {
        self.origin + self.tangent * uv.x as f32 + self.bitangent * uv.y as f32
    }
}

/// The quadtree of one plane: its leaves' corners in lattice units of `side / 2^MAX_DEPTH`.
struct Quadtree<'a> {
    plane: &'a Plane,
    proxies: &'a [Proxy],
    lambda: f64,
}

impl Quadtree<'_> {
    /// Local spacing at the cell of centre `c` (plane coordinates) and half-diagonal `radius`:
    /// the spacing formula with distances measured from the cell's nearest possible point.
    fn spacing(&self, c: DVec2, radius: f64) -> f64 {
        let p = self.plane.point(self.plane.min + c).as_dvec3();
        let near = self.proxies.iter().fold(f64::INFINITY, |s, proxy| {
            let r = f64::from(proxy.radius);
            let d = ((proxy.center.as_dvec3() - p).length() - r - radius).max(0.0);
            s.min(r + d)
        });
        self.lambda * near
    }

    /// Inserts the corners of the leaves below the cell at lattice `(x, y)` of `depth`.
    fn refine(&self, x: u64, y: u64, depth: u32, corners: &mut Vec<(u64, u64)>) {
        let cells = 1u64 << depth;
        let size = self.plane.side / cells as f64;
        let lo = DVec2::new(x as f64, y as f64) * size;
        if lo.x >= self.plane.extent.x || lo.y >= self.plane.extent.y {
            return;
        }
        let centre = lo + DVec2::splat(0.5 * size);
        let radius = size * std::f64::consts::FRAC_1_SQRT_2;
        if depth < MAX_DEPTH && size > self.spacing(centre, radius) {
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                self.refine(2 * x + dx, 2 * y + dy, depth + 1, corners);
            }
            return;
        }
        let unit = 1u64 << (MAX_DEPTH - depth);
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            corners.push(((x + dx) * unit, (y + dy) * unit));
        }
    }

    /// The leaf corners, clipped to the plane's rectangle, in plane coordinates.
    fn points(&self) -> Vec<DVec2> {
        let mut corners = Vec::new();
        self.refine(0, 0, 0, &mut corners);
        // Neighbouring leaves share corners; clipping to a narrower rectangle merges more.
        let unit = self.plane.side / (1u64 << MAX_DEPTH) as f64;
        let limit = (self.plane.extent / unit).floor();
        let mut keys: Vec<(u64, u64)> = corners
            .into_iter()
            .map(|(x, y)| ((x as f64).min(limit.x) as u64, (y as f64).min(limit.y) as u64))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        keys.into_iter()
            .map(|(x, y)| DVec2::new(x as f64 * unit, y as f64 * unit).min(self.plane.extent))
            .collect()
    }
}

/// Builds the receiver mesh of `scene` at `pose` (module docs).
///
/// # Errors
/// [`ReceiverMeshError::Triangulation`] for non-finite geometry,
/// [`ReceiverMeshError::TooManyVertices`] beyond 32-bit indices.
pub fn build_receiver_mesh(
    scene: &Scene,
    pose: &ScenePose,
    spec: &ReceiverMeshSpec,
) -> Result<ReceiverMesh, ReceiverMeshError> {
    let posed = posed_triangles(scene, pose);
    let mut planes = Vec::new();
    let mut others = Vec::new();
    for (mesh, p) in scene.meshes.iter().zip(&posed) {
        match Plane::of(mesh, &p.positions, &p.normals) {
            Some(plane) => planes.push((plane, mesh.object)),
            None => others.push((p, mesh.object)),
        }
    }
    let other_vertices: usize = others.iter().map(|(m, _)| m.positions.len()).sum();
    let ground_budget = spec.target_vertices.saturating_sub(other_vertices).max(4 * planes.len());
    let trees: Vec<Quadtree<'_>> =
        planes.iter().map(|(plane, _)| Quadtree { plane, proxies: &pose.proxies, lambda: 1.0 }).collect();
    let ground_points = calibrated_points(trees, ground_budget, spec.calibration_steps);

    let mut mesh = ReceiverMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        albedo: Vec::new(),
        objects: Vec::new(),
        indices: Vec::new(),
        ground_vertices: 0,
    };
    for ((plane, object), points) in planes.iter().zip(ground_points) {
        append_plane(&mut mesh, plane, points)?;
        mesh.objects.resize(mesh.positions.len(), *object);
    }
    mesh.ground_vertices = mesh.positions.len();
    for (posed, object) in others {
        let base = index(mesh.positions.len())?;
        mesh.objects.extend(std::iter::repeat_n(object, posed.positions.len()));
        mesh.positions.extend(&posed.positions);
        mesh.normals.extend(posed.normals.iter().map(|n| n.try_normalize().unwrap_or(Vec3::Y)));
        mesh.albedo.extend(std::iter::repeat_n(posed.albedo, posed.positions.len()));
        mesh.indices.extend(posed.indices.iter().map(|i| base + i));
    }
    index(mesh.positions.len())?;
    Ok(mesh)
}

/// The quadtree points of every plane for the `lambda` whose total count is closest to
/// `budget` (bisection on `log lambda`; the count falls as `lambda` grows).
fn calibrated_points(mut trees: Vec<Quadtree<'_>>, budget: usize, steps: u32) -> Vec<Vec<DVec2>> {
    let evaluate = |trees: &mut Vec<Quadtree<'_>>, lambda: f64| {
        for t in trees.iter_mut() {
            t.lambda = lambda;
        }
        let points: Vec<Vec<DVec2>> = trees.iter().map(Quadtree::points).collect();
        let count: usize = points.iter().map(Vec::len).sum();
        (count, points)
    };
    let (mut lo, mut hi) = (1e-3f64.ln(), 1e2f64.ln());
    let mut best = evaluate(&mut trees, hi.exp());
    for _ in 0..steps {
        let mid = 0.5 * (lo + hi);
        let (count, points) = evaluate(&mut trees, mid.exp());
        if count.abs_diff(budget) < best.0.abs_diff(budget) {
            best = (count, points);
        }
        if count > budget {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    best.1
}

/// Triangulates one plane's points and appends them.
fn append_plane(mesh: &mut ReceiverMesh, plane: &Plane, points: Vec<DVec2>) -> Result<(), ReceiverMeshError> {
    let triangulation: DelaunayTriangulation<Point2<f64>> =
        DelaunayTriangulation::bulk_load(points.iter().map(|p| Point2::new(p.x, p.y)).collect())?;
    let base = index(mesh.positions.len())?;
    for v in triangulation.vertices() {
        let p = v.position();
        mesh.positions.push(plane.point(plane.min + DVec2::new(p.x, p.y)));
        mesh.normals.push(plane.normal);
        mesh.albedo.push(plane.albedo);
    }
    for face in triangulation.inner_faces() {
        // Spade's faces are counter-clockwise in (tangent, bitangent), and
        // tangent x bitangent = normal: counter-clockwise seen from the normal's side.
        for v in face.vertices() {
            mesh.indices.push(base + index(v.fix().index())?);
        }
    }
    Ok(())
}

fn index(n: usize) -> Result<u32, ReceiverMeshError> {
    u32::try_from(n).map_err(|_| ReceiverMeshError::TooManyVertices(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_mesh(target: usize) -> (Scene, ScenePose, ReceiverMesh) {
        let scene = Scene::default_scene();
        let pose = scene.pose_at(scene.time);
        let spec = ReceiverMeshSpec { target_vertices: target, ..ReceiverMeshSpec::default() };
        let mesh = build_receiver_mesh(&scene, &pose, &spec).unwrap();
        (scene, pose, mesh)
    }

    /// The default-size mesh, built once for the tests that inspect it.
    fn paper_mesh() -> &'static (Scene, ScenePose, ReceiverMesh) {
        static MESH: std::sync::OnceLock<(Scene, ScenePose, ReceiverMesh)> = std::sync::OnceLock::new();
        MESH.get_or_init(|| default_mesh(DEFAULT_TARGET_VERTICES))
    }

    /// The default scene's mesh has about the target count (the quadtree's granularity:
    /// one more level near a proxy changes the count by a few percent), every index is in
    /// range, normals are unit, and the ground triangles tile the plane exactly
    /// (their areas sum to the plane's 16 m x 16 m, up to f32 rounding of the positions) and
    /// face up.
    #[test]
    fn default_scene_mesh_has_the_target_size_and_tiles_the_ground() {
        let (_, _, mesh) = paper_mesh();
        let n = mesh.vertex_count();
        assert!(n.abs_diff(DEFAULT_TARGET_VERTICES) < DEFAULT_TARGET_VERTICES / 20, "{n} vertices");
        assert!(mesh.ground_vertices > n / 2, "most vertices are on the ground: {}", mesh.ground_vertices);
        assert!(mesh.indices.iter().all(|&i| (i as usize) < n));
        assert!(mesh.normals.iter().all(|v| (v.length() - 1.0).abs() < 1e-4));
        let ground = mesh.ground_vertices as u32;
        let mut area = 0.0f64;
        for t in mesh.indices.chunks_exact(3).filter(|t| t.iter().all(|&i| i < ground)) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize].as_dvec3());
            let cross = (b - a).cross(c - a);
            assert!(cross.y > 0.0, "ground triangle winds clockwise seen from above");
            area += 0.5 * cross.length();
        }
        assert!((area - 256.0).abs() < 1e-3, "ground area {area}");
    }

    /// The refinement: ground vertices are far denser within a proxy radius of a proxy's
    /// footprint than in a patch of the same area far from every proxy. The spacing grows
    /// linearly with the distance, so the density ratio is large (a factor 10 is a safe
    /// lower bound for the default scene's proxies of radius ~0.1 m against the far corner).
    #[test]
    fn ground_is_refined_near_the_proxies() {
        let (_, pose, mesh) = paper_mesh();
        let ground = &mesh.positions[..mesh.ground_vertices];
        let count_within = |c: Vec3, r: f32| {
            ground
                .iter()
                .filter(|p| (Vec3::new(p.x, 0.0, p.z) - Vec3::new(c.x, 0.0, c.z)).length() < r)
                .count()
        };
        let foot = pose.proxies.iter().min_by(|a, b| a.center.y.total_cmp(&b.center.y)).unwrap();
        let r = 0.3;
        let near = count_within(foot.center, r);
        let far = count_within(Vec3::new(-7.0, 0.0, -7.0), r).max(1);
        assert!(near > 10 * far, "near {near}, far {far}");
    }

    /// A smaller target gives a proportionally smaller mesh; the characters' own vertices
    /// are kept whatever the budget.
    #[test]
    fn target_controls_the_ground_only() {
        let scene = Scene::default_scene();
        let characters: usize =
            scene.meshes.iter().filter(|m| m.vertices.len() > 4).map(|m| m.vertices.len()).sum();
        let (_, _, small) = default_mesh(characters + 5_000);
        let (_, _, large) = default_mesh(characters + 15_000);
        assert_eq!(small.vertex_count() - small.ground_vertices, characters);
        assert_eq!(large.vertex_count() - large.ground_vertices, characters);
        assert!(small.ground_vertices.abs_diff(5_000) < 250, "{}", small.ground_vertices);
        assert!(large.ground_vertices.abs_diff(15_000) < 750, "{}", large.ground_vertices);
        // Everything but the characters when the budget is smaller than they are.
        let (_, _, tiny) = default_mesh(characters / 2);
        assert_eq!(tiny.vertex_count() - tiny.ground_vertices, characters);
        assert!(tiny.ground_vertices < 100, "{}", tiny.ground_vertices);
    }
}
