//! A bounding-volume hierarchy over axis-aligned boxes, built with the binned surface
//! area heuristic (Wald 2007, "On fast Construction of SAH-based Bounding Volume
//! Hierarchies") and traversed front to back for the closest hit.
//!
//! The tree knows only boxes: the caller intersects its own primitives (triangles,
//! spheres, rectangles) in the callback of [`Bvh::closest`]. `f32` throughout; rays
//! parallel to an axis use IEEE infinities in the slab test.

use glam::Vec3;

/// An axis-aligned box; `min > max` on some axis means empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (the identity of [`Aabb::union`]).
    pub const EMPTY: Self = Self { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };

    /// The smallest box holding all `points`.
    #[must_use]
    pub fn from_points(points: &[Vec3]) -> Self {
        points.iter().fold(Self::EMPTY, |b, &p| b.grow(p))
    }

    /// This box grown to hold `p`.
    #[must_use]
    pub fn grow(self, p: Vec3) -> Self {
        Self { min: self.min.min(p), max: self.max.max(p) }
    }

    /// The smallest box holding both.
    #[must_use]
    pub fn union(self, other: Self) -> Self {
        Self { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    /// Centre point.
    #[must_use]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Surface area; 0 for an empty or flat box.
    #[must_use]
    pub fn surface_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3::ZERO);
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// Entry distance of the ray `origin + t / inv_dir` into the box within `[0, t_max]`,
    /// or `None` when it misses. `inv_dir` is the componentwise reciprocal of the
    /// direction (infinite components for axis-parallel rays are handled by IEEE rules).
    #[must_use]
    pub fn entry(&self, origin: Vec3, inv_dir: Vec3, t_max: f32) -> Option<f32> {
        let t0 = (self.min - origin) * inv_dir;
        let t1 = (self.max - origin) * inv_dir;
        // A ray lying exactly in a slab's bounding plane gives 0 * inf = NaN there and
        // may miss the box: a set of rays of measure zero.
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element().min(t_max);
        (near <= far).then_some(near)
    }
}

/// One node, 32 bytes: a leaf when `count > 0` (primitives `order[first..first + count]`),
/// otherwise an inner node whose children are `self + 1` and `first`.
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    first: u32,
    count: u32,
}

/// Bins per axis for the SAH sweep.
const BINS: usize = 16;
/// Leaves never hold more primitives than this (unless they cannot be split).
const MAX_LEAF: usize = 4;
/// Cost of visiting a node relative to intersecting one primitive.
const TRAVERSAL_COST: f32 = 1.0;
/// The build stops splitting at this depth, so traversal's fixed stack cannot overflow.
const MAX_DEPTH: usize = 48;

/// The hierarchy: nodes in depth-first order and the primitive permutation.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

impl Bvh {
    /// Builds the tree over `bounds[i]` (primitive `i`'s box). Empty input gives a tree
    /// that nothing hits.
    #[must_use]
    pub fn build(bounds: &[Aabb]) -> Self {
        let mut order: Vec<u32> = (0..bounds.len() as u32).collect();
        let centers: Vec<Vec3> = bounds.iter().map(Aabb::center).collect();
        let mut nodes = Vec::with_capacity(2 * bounds.len().max(1));
        if !bounds.is_empty() {
            build_node(&mut nodes, &mut order, 0, bounds, &centers, 0);
        }
        Self { nodes, order }
    }

    /// The box of everything in the tree.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |n| n.bounds)
    }

    /// Closest hit along `origin + t * dir` with `t < t_max`.
    ///
    /// `intersect(primitive, t_max)` must return the primitive's hit distance when it
    /// is below the given `t_max` (which shrinks as hits are found), else `None`; the
    /// last `Some` it returns is therefore the closest hit, so a callback may record
    /// per-hit data (barycentrics) whenever it returns `Some`. Returns
    /// `(primitive, t)` of the closest hit.
    pub fn closest(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        mut intersect: impl FnMut(u32, f32) -> Option<f32>,
    ) -> Option<(u32, f32)> {
        let root = self.nodes.first()?;
        let inv_dir = dir.recip();
        let mut best: Option<(u32, f32)> = None;
        let mut t_max = t_max;
        root.bounds.entry(origin, inv_dir, t_max)?;
        let mut stack = [0u32; MAX_DEPTH + 2];
        let mut top = 0usize;
        let mut node_index = 0usize;
        loop {
            let node = self.nodes[node_index];
            if node.count > 0 {
                let first = node.first as usize;
                for &prim in &self.order[first..first + node.count as usize] {
                    if let Some(t) = intersect(prim, t_max) {
                        t_max = t;
                        best = Some((prim, t));
                    }
                }
            } else {
                let (left, right) = (node_index + 1, node.first as usize);
                let hit_left = self.nodes[left].bounds.entry(origin, inv_dir, t_max);
                let hit_right = self.nodes[right].bounds.entry(origin, inv_dir, t_max);
                match (hit_left, hit_right) {
                    (Some(tl), Some(tr)) => {
                        let (near, far) = if tl <= tr { (left, right) } else { (right, left) };
                        stack[top] = far as u32;
                        top += 1;
                        node_index = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node_index = left;
                        continue;
                    }
                    (None, Some(_)) => {
                        node_index = right;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next subtree that the ray can still reach before the best hit.
            loop {
                if top == 0 {
                    return best;
                }
                top -= 1;
                let candidate = stack[top] as usize;
                if self.nodes[candidate].bounds.entry(origin, inv_dir, t_max).is_some() {
                    node_index = candidate;
                    break;
                }
            }
        }
    }
}

/// Builds the subtree over `order[start..start + prims.len()]` (where `prims` is that
/// sub-slice), pushing its nodes depth first. Returns the subtree root's index.
fn build_node(
    nodes: &mut Vec<Node>,
    prims: &mut [u32],
    start: usize,
    bounds: &[Aabb],
    centers: &[Vec3],
    depth: usize,
) -> usize {
    let node_bounds = prims.iter().fold(Aabb::EMPTY, |b, &p| b.union(bounds[p as usize]));
    let index = nodes.len();
    nodes.push(Node { bounds: node_bounds, first: start as u32, count: prims.len() as u32 });
    if prims.len() <= 1 || depth >= MAX_DEPTH {
        return index;
    }
    let Some(mid) = split(prims, bounds, centers, &node_bounds) else { return index };
    let (left, right) = prims.split_at_mut(mid);
    build_node(nodes, left, start, bounds, centers, depth + 1);
    let right_index = build_node(nodes, right, start + mid, bounds, centers, depth + 1);
    nodes[index].first = right_index as u32;
    nodes[index].count = 0;
    index
}

/// Partitions `prims` by the best binned-SAH plane over all three axes and returns the
/// size of the left part, or `None` when a leaf is cheaper (and allowed). Falls back to
/// a median split when the SAH cannot separate primitives of a too-large leaf.
fn split(prims: &mut [u32], bounds: &[Aabb], centers: &[Vec3], node_bounds: &Aabb) -> Option<usize> {
    let centroid_bounds = prims.iter().fold(Aabb::EMPTY, |b, &p| b.grow(centers[p as usize]));
    let extent = centroid_bounds.max - centroid_bounds.min;
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bins left of the plane)
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / extent[axis];
        let bin_of = |p: u32| {
            (((centers[p as usize][axis] - centroid_bounds.min[axis]) * scale) as usize).min(BINS - 1)
        };
        let mut bin_bounds = [Aabb::EMPTY; BINS];
        let mut bin_counts = [0usize; BINS];
        for &p in prims.iter() {
            let b = bin_of(p);
            bin_bounds[b] = bin_bounds[b].union(bounds[p as usize]);
            bin_counts[b] += 1;
        }
        // Sweep from the right to get each suffix's area and count, then from the left.
        let mut right_area = [0.0f32; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc, mut count) = (Aabb::EMPTY, 0);
        for b in (1..BINS).rev() {
            acc = acc.union(bin_bounds[b]);
            count += bin_counts[b];
            right_area[b] = acc.surface_area();
            right_count[b] = count;
        }
        let (mut acc, mut count) = (Aabb::EMPTY, 0);
        for b in 1..BINS {
            acc = acc.union(bin_bounds[b - 1]);
            count += bin_counts[b - 1];
            if count == 0 || right_count[b] == 0 {
                continue;
            }
            let cost = acc.surface_area() * count as f32 + right_area[b] * right_count[b] as f32;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b));
            }
        }
    }
    let area = node_bounds.surface_area();
    let leaf_cost = prims.len() as f32;
    match best {
        Some((cost, axis, plane)) => {
            let split_cost = if area > 0.0 { TRAVERSAL_COST + cost / area } else { TRAVERSAL_COST };
            if split_cost >= leaf_cost && prims.len() <= MAX_LEAF {
                return None;
            }
            let scale = BINS as f32 / extent[axis];
            let min = centroid_bounds.min[axis];
            let left = partition(prims, |p| {
                (((centers[p as usize][axis] - min) * scale) as usize).min(BINS - 1) < plane
            });
            Some(left)
        }
        // All centroids coincide: SAH cannot help; split by count if the leaf is too big.
        None if prims.len() > MAX_LEAF => Some(prims.len() / 2),
        None => None,
    }
}

/// In-place partition; returns the number of elements for which `left` holds.
fn partition(prims: &mut [u32], left: impl Fn(u32) -> bool) -> usize {
    let mut i = 0;
    for j in 0..prims.len() {
        if left(prims[j]) {
            prims.swap(i, j);
            i += 1;
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::sampling::item_rng;
    use rand::Rng;

    fn random_boxes(n: usize, seed: u64) -> Vec<Aabb> {
        let mut rng = item_rng(seed, 0);
        (0..n)
            .map(|_| {
                let c = Vec3::new(rng.random(), rng.random(), rng.random()) * 10.0;
                let h = Vec3::new(rng.random(), rng.random(), rng.random()) * 0.3;
                Aabb { min: c - h, max: c + h }
            })
            .collect()
    }

    /// Every primitive appears exactly once, every node holds its children's boxes and
    /// leaves respect the size limit.
    #[test]
    fn tree_is_a_valid_partition() {
        let boxes = random_boxes(500, 11);
        let bvh = Bvh::build(&boxes);
        let mut seen = vec![0u32; boxes.len()];
        for (i, node) in bvh.nodes.iter().enumerate() {
            if node.count > 0 {
                assert!(node.count as usize <= MAX_LEAF, "leaf of {}", node.count);
                for &p in &bvh.order[node.first as usize..(node.first + node.count) as usize] {
                    seen[p as usize] += 1;
                    let b = boxes[p as usize];
                    assert!(node.bounds.min.cmple(b.min).all() && node.bounds.max.cmpge(b.max).all());
                }
            } else {
                for child in [i + 1, node.first as usize] {
                    let c = bvh.nodes[child].bounds;
                    assert!(node.bounds.min.cmple(c.min).all() && node.bounds.max.cmpge(c.max).all());
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
    }

    /// Coincident boxes cannot be separated by SAH; the median fallback must still
    /// build a tree with small leaves.
    #[test]
    fn coincident_boxes_split_by_count() {
        let boxes = vec![Aabb { min: Vec3::ZERO, max: Vec3::ONE }; 64];
        let bvh = Bvh::build(&boxes);
        assert!(bvh.nodes.iter().all(|n| n.count as usize <= MAX_LEAF));
        let hits = std::cell::Cell::new(0);
        let hit = bvh.closest(Vec3::new(0.5, 0.5, -1.0), Vec3::Z, f32::INFINITY, |_, _| {
            hits.set(hits.get() + 1);
            None
        });
        assert!(hit.is_none());
        assert_eq!(hits.get(), 64, "every coincident box is visited");
    }

    /// The closest box entry found through the tree equals brute force, for random rays.
    #[test]
    fn closest_box_matches_brute_force() {
        let boxes = random_boxes(300, 12);
        let bvh = Bvh::build(&boxes);
        let mut rng = item_rng(13, 0);
        for _ in 0..2000 {
            let origin = Vec3::new(rng.random(), rng.random(), rng.random()) * 14.0 - 2.0;
            let dir = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let dir = dir.normalize_or(Vec3::X);
            let inv = dir.recip();
            let brute = boxes
                .iter()
                .enumerate()
                .filter_map(|(i, b)| b.entry(origin, inv, f32::INFINITY).map(|t| (i as u32, t)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let tree = bvh.closest(origin, dir, f32::INFINITY, |p, t_max| {
                boxes[p as usize].entry(origin, inv, t_max).filter(|&t| t < t_max)
            });
            assert_eq!(brute.map(|b| b.1), tree.map(|t| t.1));
        }
    }
}
