//! Inside/outside classification of a triangle mesh on a voxel grid, by ray parity, and
//! the fit report that compares a mesh's volume with the union of its proxy spheres.
//!
//! Parity is counted along grid columns parallel to each of the three axes (every
//! triangle is rasterized once into the columns it covers, so the cost is about the
//! number of triangles plus the number of voxels); a voxel is inside when at least two
//! of the three axes say so, which tolerates small holes in meshes that are not watertight.

use glam::Vec3;
use proxygi_core::Proxy;

/// A box split into `dims` cubic voxels of side `h` from corner `lo`.
#[derive(Clone, Debug, PartialEq)]
pub struct VoxelGrid {
    pub lo: Vec3,
    pub h: f32,
    pub dims: [usize; 3],
}

impl VoxelGrid {
    /// A grid over `[lo, hi]` with `res` voxels along the longest side (at least one per axis).
    #[must_use]
    pub fn covering(lo: Vec3, hi: Vec3, res: usize) -> Self {
        let size = (hi - lo).max(Vec3::splat(1e-6));
        let h = size.max_element() / res.max(1) as f32;
        let dims = [0, 1, 2].map(|a| ((size[a] / h).ceil() as usize).max(1));
        Self { lo, h, dims }
    }

    /// Number of voxels.
    #[must_use]
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// True when the grid has no voxels (never, for grids built by [`Self::covering`]).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Linear index of voxel `(i, j, k)`.
    #[must_use]
    pub fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Centre of voxel `(i, j, k)`.
    #[must_use]
    pub fn center(&self, c: [usize; 3]) -> Vec3 {
        self.lo + self.h * (Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) + 0.5)
    }

    /// Centre of voxel with linear index `i`.
    #[must_use]
    pub fn center_of(&self, i: usize) -> Vec3 {
        let x = i % self.dims[0];
        let y = (i / self.dims[0]) % self.dims[1];
        let z = i / (self.dims[0] * self.dims[1]);
        self.center([x, y, z])
    }
}

/// For every voxel of `grid`, whether its centre is inside the triangles (majority vote
/// of ray parity along +X, +Y and +Z).
#[must_use]
pub fn inside_voxels(grid: &VoxelGrid, triangles: &[[Vec3; 3]]) -> Vec<bool> {
    let mut votes = vec![0u8; grid.len()];
    for axis in 0..3 {
        parity_along(grid, triangles, axis, &mut votes);
    }
    votes.into_iter().map(|v| v >= 2).collect()
}

/// Adds 1 to `votes` of every voxel whose centre has odd parity along `axis`.
fn parity_along(grid: &VoxelGrid, triangles: &[[Vec3; 3]], axis: usize, votes: &mut [u8]) {
    let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
    let (nb, nc) = (grid.dims[b], grid.dims[c]);
    // Column positions are nudged by irrational fractions of a voxel so that rays never
    // pass exactly through the edges of axis-aligned or grid-aligned geometry.
    let (jb, jc) = (0.5 + 1.234_567e-3, 0.5 - 2.718_281e-3);
    let col = |i: usize, lo: f32, j: f32| lo + grid.h * (i as f32 + j);
    let mut hits: Vec<Vec<f32>> = vec![Vec::new(); nb * nc];
    for t in triangles {
        let (p0, p1, p2) = (t[0], t[1], t[2]);
        let (bmin, bmax) = (p0[b].min(p1[b]).min(p2[b]), p0[b].max(p1[b]).max(p2[b]));
        let (cmin, cmax) = (p0[c].min(p1[c]).min(p2[c]), p0[c].max(p1[c]).max(p2[c]));
        let range = |lo: f32, min: f32, max: f32, j: f32, n: usize| {
            let first = ((min - lo) / grid.h - j).ceil().max(0.0) as usize;
            let last = ((max - lo) / grid.h - j).floor();
            if last < 0.0 {
                return first..first;
            }
            first..((last as usize) + 1).min(n)
        };
        let area = (p1[b] - p0[b]) * (p2[c] - p0[c]) - (p2[b] - p0[b]) * (p1[c] - p0[c]);
        if area.abs() < 1e-20 {
            continue;
        }
        for ib in range(grid.lo[b], bmin, bmax, jb, nb) {
            let y = col(ib, grid.lo[b], jb);
            for ic in range(grid.lo[c], cmin, cmax, jc, nc) {
                let z = col(ic, grid.lo[c], jc);
                // Barycentric coordinates of the column in the triangle's projection.
                let w1 = ((y - p0[b]) * (p2[c] - p0[c]) - (p2[b] - p0[b]) * (z - p0[c])) / area;
                let w2 = ((p1[b] - p0[b]) * (z - p0[c]) - (y - p0[b]) * (p1[c] - p0[c])) / area;
                let w0 = 1.0 - w1 - w2;
                if w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0 {
                    hits[ic * nb + ib].push(w0 * p0[axis] + w1 * p1[axis] + w2 * p2[axis]);
                }
            }
        }
    }
    let na = grid.dims[axis];
    for ic in 0..nc {
        for ib in 0..nb {
            let column = &mut hits[ic * nb + ib];
            if column.is_empty() {
                continue;
            }
            column.sort_by(f32::total_cmp);
            let mut crossed = 0;
            for ia in 0..na {
                let a = grid.lo[axis] + grid.h * (ia as f32 + 0.5);
                while crossed < column.len() && column[crossed] < a {
                    crossed += 1;
                }
                if crossed % 2 == 1 {
                    let mut cell = [0; 3];
                    cell[axis] = ia;
                    cell[b] = ib;
                    cell[c] = ic;
                    votes[grid.index(cell)] += 1;
                }
            }
        }
    }
}

/// How well a mesh's proxies cover it, estimated on a voxel grid.
#[derive(Clone, Debug, PartialEq)]
pub struct FitReport {
    /// The mesh instance ("CesiumMan").
    pub mesh: String,
    /// Number of proxy spheres.
    pub proxies: usize,
    /// Fraction of the mesh's volume inside at least one proxy: `|M and S| / |M|`.
    pub volume_covered_fraction: f32,
    /// Fraction of the proxies' union volume outside the mesh: `|S - M| / |S|`.
    pub volume_overshoot_fraction: f32,
}

/// Voxels along the longest side of the box a fit report samples.
pub const REPORT_GRID: usize = 64;

/// Compares the volume inside `triangles` with the union of `proxies` on a grid of
/// [`REPORT_GRID`] voxels along the longest side of their common bounding box.
#[must_use]
pub fn fit_report(mesh: String, triangles: &[[Vec3; 3]], proxies: &[Proxy]) -> FitReport {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in triangles.iter().flatten() {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    for s in proxies {
        lo = lo.min(s.center - s.radius);
        hi = hi.max(s.center + s.radius);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return FitReport {
            mesh,
            proxies: proxies.len(),
            volume_covered_fraction: 0.0,
            volume_overshoot_fraction: 0.0,
        };
    }
    let grid = VoxelGrid::covering(lo, hi, REPORT_GRID);
    let inside = inside_voxels(&grid, triangles);
    let (mut mesh_n, mut both, mut spheres_n) = (0usize, 0usize, 0usize);
    for (i, &in_mesh) in inside.iter().enumerate() {
        let p = grid.center_of(i);
        let in_spheres = proxies.iter().any(|s| (p - s.center).length_squared() <= s.radius * s.radius);
        mesh_n += usize::from(in_mesh);
        spheres_n += usize::from(in_spheres);
        both += usize::from(in_mesh && in_spheres);
    }
    let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f32 / b as f32 };
    FitReport {
        mesh,
        proxies: proxies.len(),
        volume_covered_fraction: ratio(both, mesh_n),
        volume_overshoot_fraction: ratio(spheres_n - both, spheres_n),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::unit_sphere;
    use proxygi_core::NO_OBJECT;

    fn sphere_triangles(center: Vec3, radius: f32) -> Vec<[Vec3; 3]> {
        let (v, idx) = unit_sphere(64, 32);
        idx.chunks_exact(3).map(|t| [0, 1, 2].map(|k| center + radius * v[t[k] as usize].position)).collect()
    }

    #[test]
    fn voxels_inside_a_sphere_mesh_measure_its_volume() {
        let tris = sphere_triangles(Vec3::new(0.3, -0.2, 0.1), 1.0);
        let grid = VoxelGrid::covering(Vec3::splat(-1.5), Vec3::splat(1.5), 60);
        let inside = inside_voxels(&grid, &tris);
        let volume = inside.iter().filter(|&&b| b).count() as f32 * grid.h.powi(3);
        // 4/3 pi = 4.18879; a 60^3 grid over 3^3 has voxels of 0.05: the staircase error
        // on a unit sphere is about 1%.
        assert!((volume / 4.18879 - 1.0).abs() < 0.02, "{volume}");
    }

    #[test]
    fn a_sphere_proxy_on_its_own_mesh_covers_it_exactly() {
        let c = Vec3::new(1.0, 2.0, 3.0);
        let tris = sphere_triangles(c, 0.5);
        let exact = fit_report(
            "s".into(),
            &tris,
            &[Proxy { center: c, radius: 0.5, albedo: Vec3::ONE, object: NO_OBJECT }],
        );
        // The tessellation is inscribed, so a few boundary voxels differ: allow 3%.
        assert!(exact.volume_covered_fraction > 0.97, "{exact:?}");
        assert!(exact.volume_overshoot_fraction < 0.03, "{exact:?}");
        let half = fit_report(
            "s".into(),
            &tris,
            &[Proxy { center: c, radius: 0.5 * 0.5f32.cbrt(), albedo: Vec3::ONE, object: NO_OBJECT }],
        );
        // A concentric sphere with half the volume covers half of it and never overshoots.
        assert!((half.volume_covered_fraction - 0.5).abs() < 0.04, "{half:?}");
        assert!(half.volume_overshoot_fraction < 0.01, "{half:?}");
    }
}
