//! Automatic proxy fitting: a model's bind-pose volume is sampled on a voxel grid (inside by
//! ray parity), every interior sample is given to the node that owns its nearest vertex
//! (a skinned vertex's dominant joint, or an unskinned primitive's node), and each node's
//! samples are covered by one or a few spheres.
//!
//! - Skinned joints get 1 to `max_spheres_per_joint` spheres: more when the cluster is
//!   elongated (its extent along the principal axis over its perpendicular thickness).
//! - Unskinned models share a budget of `static_spheres` spheres between their nodes in
//!   proportion to volume.
//! - Spheres come from Lloyd's k-means seeded along the principal axis; a sphere's radius
//!   is a percentile of its samples' distances (so outliers do not blow it up), and its
//!   albedo the mean colour of the nearest vertices (base colour times texture).
//!
//! Without enough interior samples (an open mesh), the vertices are fitted instead.

use std::collections::HashMap;

use glam::{Mat4, Vec3};

use crate::asset::{uniform_scale, Binding, Model};
use crate::proxies::coverage::{inside_voxels, VoxelGrid};
use crate::proxies::BoundProxy;

/// Tuning of the automatic fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// Voxels along the longest side of the model's bounding box.
    pub grid: usize,
    /// Fraction of a sphere's samples its radius reaches.
    pub percentile: f32,
    /// Most spheres per skinned joint.
    pub max_spheres_per_joint: usize,
    /// Spheres for an unskinned model.
    pub static_spheres: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self { grid: 64, percentile: 0.7, max_spheres_per_joint: 3, static_spheres: 8 }
    }
}

/// Who owns a sample: a node and the bind-pose `model_from_node` proxies are fitted in.
#[derive(Clone, Copy)]
struct Owner {
    node: usize,
    model_from_node: Mat4,
    skinned: bool,
}

/// Model-space bind-pose vertices with their owners and colours.
struct BindGeometry {
    positions: Vec<Vec3>,
    owner: Vec<usize>,
    albedo: Vec<Vec3>,
    owners: Vec<Owner>,
    triangles: Vec<[Vec3; 3]>,
}

fn bind_geometry(model: &Model) -> BindGeometry {
    let rest = model.model_from_nodes(&model.local_pose(None, 0.0));
    let mut g = BindGeometry {
        positions: Vec::new(),
        owner: Vec::new(),
        albedo: Vec::new(),
        owners: Vec::new(),
        triangles: Vec::new(),
    };
    let mut owner_of_node: HashMap<usize, usize> = HashMap::new();
    for prim in &model.primitives {
        let base = g.positions.len();
        for v in &prim.vertices {
            let (joint, model_from_vertex) = match prim.binding {
                Binding::Skin(_) => {
                    let j = (0..4).max_by(|&a, &b| v.weights[a].total_cmp(&v.weights[b])).unwrap_or(0);
                    (v.joints[j] as usize, Mat4::IDENTITY)
                }
                Binding::Node(n) => (0, rest[n]),
            };
            let node = model.joint_node(prim.binding, joint);
            let owner = *owner_of_node.entry(node).or_insert_with(|| {
                g.owners.push(Owner {
                    node,
                    model_from_node: model.bind_model_from_node(prim.binding, joint, &rest),
                    skinned: matches!(prim.binding, Binding::Skin(_)),
                });
                g.owners.len() - 1
            });
            g.positions.push(model_from_vertex.transform_point3(v.position));
            g.owner.push(owner);
            let texel = prim.texture.as_ref().map_or(Vec3::ONE, |t| t.sample_linear_rgb(v.uv));
            g.albedo.push(prim.albedo * texel);
        }
        for t in prim.indices.chunks_exact(3) {
            g.triangles.push([0, 1, 2].map(|k| g.positions[base + t[k] as usize]));
        }
    }
    g
}

/// Fits proxies to `model` in its bind pose (skins) or rest pose (unskinned nodes).
#[must_use]
pub fn fit_proxies(model: &Model, options: &FitOptions) -> Vec<BoundProxy> {
    let g = bind_geometry(model);
    if g.positions.is_empty() {
        return Vec::new();
    }
    let (lo, hi) = bounds(&g.positions);
    let grid = VoxelGrid::covering(lo, hi, options.grid);
    let inside = inside_voxels(&grid, &g.triangles);
    let mut points: Vec<Vec3> = (0..grid.len()).filter(|&i| inside[i]).map(|i| grid.center_of(i)).collect();
    let interior = points.len() >= 8;
    if !interior {
        points.clone_from(&g.positions);
    }
    let nearest = NearestVertex::new(&g.positions);
    let mut groups: Vec<Vec<(Vec3, Vec3)>> = vec![Vec::new(); g.owners.len()];
    for p in points {
        let v = nearest.query(p);
        groups[g.owner[v]].push((p, g.albedo[v]));
    }
    let static_total: usize =
        groups.iter().zip(&g.owners).filter(|(_, o)| !o.skinned).map(|(s, _)| s.len()).sum();
    // Voxel centres sit up to half a voxel inside the surface they sample.
    let pad = if interior { 0.5 * grid.h } else { 0.0 };
    let mut out = Vec::new();
    for (samples, owner) in groups.iter().zip(&g.owners) {
        if samples.len() < 4 {
            continue;
        }
        let pts: Vec<Vec3> = samples.iter().map(|s| s.0).collect();
        let k = if owner.skinned {
            elongation_count(&pts, options.max_spheres_per_joint)
        } else {
            let share = options.static_spheres as f32 * pts.len() as f32 / static_total.max(1) as f32;
            (share.round() as usize).max(1)
        };
        let node_from_model = owner.model_from_node.inverse();
        let scale = uniform_scale(&owner.model_from_node);
        for cluster in kmeans(&pts, k) {
            if cluster.len() < 3 {
                continue;
            }
            let center = cluster.iter().map(|&i| pts[i]).sum::<Vec3>() / cluster.len() as f32;
            let mut d: Vec<f32> = cluster.iter().map(|&i| (pts[i] - center).length()).collect();
            let radius = percentile(&mut d, options.percentile) + pad;
            let albedo = cluster.iter().map(|&i| samples[i].1).sum::<Vec3>() / cluster.len() as f32;
            out.push(BoundProxy {
                node: owner.node,
                offset: node_from_model.transform_point3(center),
                radius: radius / scale,
                albedo: albedo.clamp(Vec3::ZERO, Vec3::ONE),
            });
        }
    }
    out
}

/// Mean albedo (base colour times texture) of the vertices each node owns, for rig spheres
/// that name no albedo; `None` for nodes that own no vertex.
#[must_use]
pub fn node_albedos(model: &Model) -> Vec<Option<Vec3>> {
    let g = bind_geometry(model);
    let mut sums = vec![(Vec3::ZERO, 0usize); model.nodes.len()];
    for (v, &o) in g.owner.iter().enumerate() {
        let s = &mut sums[g.owners[o].node];
        s.0 += g.albedo[v];
        s.1 += 1;
    }
    sums.into_iter().map(|(sum, n)| (n > 0).then(|| sum / n as f32)).collect()
}

fn bounds(points: &[Vec3]) -> (Vec3, Vec3) {
    points.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), &p| {
        (lo.min(p), hi.max(p))
    })
}

/// The `q`-quantile of `values` (reordered in place).
fn percentile(values: &mut [f32], q: f32) -> f32 {
    values.sort_by(f32::total_cmp);
    let i = ((values.len() - 1) as f32 * q.clamp(0.0, 1.0)).round() as usize;
    values[i]
}

/// Unit principal axis of a point set (power iteration on the covariance).
fn principal_axis(points: &[Vec3]) -> Vec3 {
    let mean = points.iter().sum::<Vec3>() / points.len() as f32;
    let mut cov = [Vec3::ZERO; 3];
    for p in points {
        let d = *p - mean;
        cov[0] += d * d.x;
        cov[1] += d * d.y;
        cov[2] += d * d.z;
    }
    let mut axis = Vec3::new(0.577, 0.578, 0.579);
    for _ in 0..32 {
        let next = cov[0] * axis.x + cov[1] * axis.y + cov[2] * axis.z;
        if next.length_squared() < 1e-30 {
            return Vec3::Y;
        }
        axis = next.normalize();
    }
    axis
}

/// Number of spheres along a cluster: its length over its diameter, in [1, max].
fn elongation_count(points: &[Vec3], max: usize) -> usize {
    let axis = principal_axis(points);
    let mean = points.iter().sum::<Vec3>() / points.len() as f32;
    let mut t: Vec<f32> = points.iter().map(|p| (*p - mean).dot(axis)).collect();
    let mut perp: Vec<f32> =
        points.iter().map(|p| ((*p - mean) - (*p - mean).dot(axis) * axis).length()).collect();
    let length = percentile(&mut t, 0.98) - percentile(&mut t, 0.02);
    let thickness = 2.0 * percentile(&mut perp, 0.9);
    if thickness <= 0.0 {
        return 1;
    }
    ((length / thickness).round() as usize).clamp(1, max.max(1))
}

/// Lloyd's k-means seeded with equal-count slices along the principal axis; returns the
/// point indices of each non-empty cluster.
fn kmeans(points: &[Vec3], k: usize) -> Vec<Vec<usize>> {
    let k = k.clamp(1, points.len());
    let axis = principal_axis(points);
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].dot(axis).total_cmp(&points[b].dot(axis)));
    let mut centers: Vec<Vec3> = order
        .chunks(points.len().div_ceil(k))
        .map(|chunk| chunk.iter().map(|&i| points[i]).sum::<Vec3>() / chunk.len() as f32)
        .collect();
    let mut assign = vec![0usize; points.len()];
    for _ in 0..10 {
        for (i, p) in points.iter().enumerate() {
            assign[i] = (0..centers.len())
                .min_by(|&a, &b| {
                    (*p - centers[a]).length_squared().total_cmp(&(*p - centers[b]).length_squared())
                })
                .unwrap_or(0);
        }
        let mut sums = vec![(Vec3::ZERO, 0usize); centers.len()];
        for (i, &c) in assign.iter().enumerate() {
            sums[c].0 += points[i];
            sums[c].1 += 1;
        }
        for (c, (sum, n)) in centers.iter_mut().zip(sums) {
            if n > 0 {
                *c = sum / n as f32;
            }
        }
    }
    let mut clusters = vec![Vec::new(); centers.len()];
    for (i, &c) in assign.iter().enumerate() {
        clusters[c].push(i);
    }
    clusters.retain(|c| !c.is_empty());
    clusters
}

/// Nearest-vertex queries on a k-d tree (median splits on the widest axis).
struct NearestVertex<'a> {
    points: &'a [Vec3],
    /// Point indices, arranged so that every subtree is a contiguous range whose middle
    /// element is the splitting point.
    order: Vec<usize>,
    /// Split axis of the subtree whose middle element sits at each position of `order`.
    axis: Vec<u8>,
}

impl<'a> NearestVertex<'a> {
    fn new(points: &'a [Vec3]) -> Self {
        let mut tree = Self { points, order: (0..points.len()).collect(), axis: vec![0; points.len()] };
        tree.build(0, points.len());
        tree
    }

    fn build(&mut self, lo: usize, hi: usize) {
        if hi - lo <= 1 {
            return;
        }
        let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for &i in &self.order[lo..hi] {
            min = min.min(self.points[i]);
            max = max.max(self.points[i]);
        }
        let extent = max - min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = (lo + hi) / 2;
        let points = self.points;
        self.order[lo..hi]
            .select_nth_unstable_by(mid - lo, |&a, &b| points[a][axis].total_cmp(&points[b][axis]));
        self.axis[mid] = axis as u8;
        self.build(lo, mid);
        self.build(mid + 1, hi);
    }

    /// Index of the point nearest to `p` (the point set is not empty).
    fn query(&self, p: Vec3) -> usize {
        let mut best = (self.order[0], f32::INFINITY);
        self.search(p, 0, self.order.len(), &mut best);
        best.0
    }

    fn search(&self, p: Vec3, lo: usize, hi: usize, best: &mut (usize, f32)) {
        if lo >= hi {
            return;
        }
        let mid = (lo + hi) / 2;
        let i = self.order[mid];
        let d2 = (self.points[i] - p).length_squared();
        if d2 < best.1 {
            *best = (i, d2);
        }
        let axis = usize::from(self.axis[mid]);
        let delta = p[axis] - self.points[i][axis];
        let (near, far) = if delta < 0.0 { ((lo, mid), (mid + 1, hi)) } else { ((mid + 1, hi), (lo, mid)) };
        self.search(p, near.0, near.1, best);
        // The far side can only hold a closer point if the splitting plane is closer.
        if delta * delta < best.1 {
            self.search(p, far.0, far.1, best);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::animation::Trs;
    use crate::asset::{Node, Primitive};
    use crate::shapes::append_ellipsoid;

    fn static_model(radii: Vec3) -> Model {
        let (mut vertices, mut indices) = (Vec::new(), Vec::new());
        append_ellipsoid(&mut vertices, &mut indices, radii, Mat4::IDENTITY, 0);
        Model {
            name: "blob".into(),
            nodes: vec![Node { name: "blob".into(), parent: None, rest: Trs::IDENTITY }],
            order: vec![0],
            primitives: vec![Primitive {
                name: "blob".into(),
                vertices,
                indices,
                albedo: Vec3::new(0.5, 0.25, 1.0),
                texture: None,
                binding: Binding::Node(0),
            }],
            skins: Vec::new(),
            clips: Vec::new(),
        }
    }

    #[test]
    fn one_sphere_fitted_to_a_ball_is_the_ball() {
        let model = static_model(Vec3::splat(0.5));
        let options = FitOptions { static_spheres: 1, percentile: 1.0, ..FitOptions::default() };
        let proxies = fit_proxies(&model, &options);
        assert_eq!(proxies.len(), 1);
        // The furthest voxel centre plus half a voxel (1/64 of the diameter) reaches the
        // surface to within a voxel.
        assert!(proxies[0].offset.length() < 0.02, "{:?}", proxies[0]);
        assert!((proxies[0].radius - 0.5).abs() < 0.02, "{:?}", proxies[0]);
        assert!((proxies[0].albedo - Vec3::new(0.5, 0.25, 1.0)).length() < 1e-6);
    }

    #[test]
    fn an_elongated_cluster_gets_several_spheres_along_its_axis() {
        let points: Vec<Vec3> =
            (0..400).map(|i| Vec3::new((i % 5) as f32 * 0.02, i as f32 * 0.005, 0.0)).collect();
        assert_eq!(elongation_count(&points, 3), 3);
        let clusters = kmeans(&points, 3);
        assert_eq!(clusters.len(), 3);
        let mut mean_y: Vec<f32> =
            clusters.iter().map(|c| c.iter().map(|&i| points[i].y).sum::<f32>() / c.len() as f32).collect();
        mean_y.sort_by(f32::total_cmp);
        // Three equal slices of y in [0, 2]: centroids near 1/3, 1, 5/3.
        for (m, e) in mean_y.iter().zip([1.0 / 3.0, 1.0, 5.0 / 3.0]) {
            assert!((m - e).abs() < 0.05, "{mean_y:?}");
        }
    }

    #[test]
    fn nearest_vertex_agrees_with_brute_force() {
        let pts: Vec<Vec3> = (0..300)
            .map(|i| Vec3::new((i * 7 % 13) as f32, (i * 5 % 11) as f32, (i % 7) as f32) * 0.1)
            .collect();
        let nv = NearestVertex::new(&pts);
        for q in [Vec3::new(0.33, 0.41, 0.2), Vec3::new(-1.0, 2.0, 0.5), Vec3::new(0.6, 0.0, 0.65)] {
            let brute = (0..pts.len())
                .min_by(|&a, &b| (pts[a] - q).length().total_cmp(&(pts[b] - q).length()))
                .unwrap();
            assert_eq!((pts[nv.query(q)] - q).length(), (pts[brute] - q).length());
        }
    }
}
