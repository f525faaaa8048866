//! Watertight ray-triangle intersection (Woop, Benthin, Wald, "Watertight Ray/Triangle
//! Intersection", JCGT 2(1), 2013).
//!
//! The ray is sheared so that it runs along +z through the origin; the triangle's 2D
//! edge functions are then evaluated with the same rounding for an edge shared by two
//! triangles, so a ray never slips through the seam between them. Edge functions that
//! round to exactly zero are recomputed in `f64`, as the paper prescribes.

use glam::Vec3;

/// A ray prepared for [`intersect`]: the axis permutation and shear of the paper.
#[derive(Clone, Copy, Debug)]
pub struct ShearedRay {
    origin: Vec3,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
    sz: f32,
}

impl ShearedRay {
    /// Prepares `origin + t * dir` (`dir` non-zero, need not be unit).
    #[must_use]
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        let abs = dir.abs();
        let kz = if abs.x >= abs.y && abs.x >= abs.z {
            0
        } else if abs.y >= abs.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding of the sheared triangle independent of the direction's sign.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Self { origin, kx, ky, kz, sx: dir[kx] / dir[kz], sy: dir[ky] / dir[kz], sz: 1.0 / dir[kz] }
    }
}

/// Where a ray hits a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter (distance in units of the direction's length).
    pub t: f32,
    /// Barycentric weights of the vertices `a`, `b`, `c`; they sum to 1.
    pub barycentric: [f32; 3],
}

/// Hit of the ray with triangle `(a, b, c)`, either side, with `0 < t < t_max`.
#[must_use]
pub fn intersect(ray: &ShearedRay, a: Vec3, b: Vec3, c: Vec3, t_max: f32) -> Option<TriangleHit> {
    let (kx, ky, kz) = (ray.kx, ray.ky, ray.kz);
    let a = a - ray.origin;
    let b = b - ray.origin;
    let c = c - ray.origin;
    let ax = a[kx] - ray.sx * a[kz];
    let ay = a[ky] - ray.sy * a[kz];
    let bx = b[kx] - ray.sx * b[kz];
    let by = b[ky] - ray.sy * b[kz];
    let cx = c[kx] - ray.sx * c[kz];
    let cy = c[ky] - ray.sy * c[kz];
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        let (ax, ay, bx, by, cx, cy) =
            (f64::from(ax), f64::from(ay), f64::from(bx), f64::from(by), f64::from(cx), f64::from(cy));
        u = (cx * by - cy * bx) as f32;
        v = (ax * cy - ay * cx) as f32;
        w = (bx * ay - by * ax) as f32;
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let t_scaled = u * (ray.sz * a[kz]) + v * (ray.sz * b[kz]) + w * (ray.sz * c[kz]);
    // Compare t_scaled with 0 and t_max * det without dividing, respecting det's sign.
    let inside = if det > 0.0 {
        t_scaled > 0.0 && t_scaled < t_max * det
    } else {
        t_scaled < 0.0 && t_scaled > t_max * det
    };
    if !inside {
        return None;
    }
    let inv = 1.0 / det;
    Some(TriangleHit { t: t_scaled * inv, barycentric: [u * inv, v * inv, w * inv] })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::sampling::item_rng;
    use rand::Rng;

    /// Independent check in f64: Möller-Trumbore, both sides, no epsilon.
    fn moller_trumbore(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<(f64, [f64; 3])> {
        let [o, d, a, b, c] = [o, d, a, b, c].map(|v| v.as_dvec3());
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-14 {
            return None;
        }
        let s = o - a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        let t = e2.dot(q) / det;
        (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some((t, [1.0 - u - v, u, v]))
    }

    #[test]
    fn agrees_with_moller_trumbore_away_from_edges() {
        let mut rng = item_rng(21, 0);
        let mut point = || {
            Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))
        };
        let mut hits = 0;
        for _ in 0..20_000 {
            let (a, b, c, o) = (point(), point(), point(), point() * 3.0);
            // Aim near the triangle (barycentrics in [-0.5, 1.5]) so about half the rays hit.
            let (wb, wc) = (point() * 1.0 + Vec3::splat(0.5), point());
            let target = a + (b - a) * wb.x + (c - a) * (wc.x + 0.5) * 0.5;
            let Some(d) = (target - o).try_normalize() else { continue };
            let reference = moller_trumbore(o, d, a, b, c);
            // Skip grazing cases where f32 and f64 may legitimately disagree: any
            // barycentric within 1e-4 of 0.
            if reference.is_some_and(|(_, w)| w.iter().any(|x| x.abs() < 1e-4)) {
                continue;
            }
            let hit = intersect(&ShearedRay::new(o, d), a, b, c, f32::INFINITY);
            assert_eq!(hit.is_some(), reference.is_some(), "o {o} d {d} tri {a} {b} {c}");
            if let (Some(h), Some((t, w))) = (hit, reference) {
                hits += 1;
                // f32 evaluation of products of O(1) coordinates: 1e-4 relative.
                assert!((f64::from(h.t) - t).abs() < 1e-4 * t.max(1.0), "t {} vs {t}", h.t);
                for (got, exact) in h.barycentric.iter().zip(w) {
                    assert!((f64::from(*got) - exact).abs() < 1e-3);
                }
                let p = a * h.barycentric[0] + b * h.barycentric[1] + c * h.barycentric[2];
                assert!((p - (o + d * h.t)).length() < 1e-4);
            }
        }
        assert!(hits > 2000, "too few hits ({hits}) to mean anything");
    }

    /// A fan of triangles around a vertex: every ray through the fan's interior hits at
    /// least one of them, including rays through shared edges and the shared vertex.
    #[test]
    fn shared_edges_are_watertight() {
        let n = 7;
        let center = Vec3::new(0.1, 0.2, 0.0);
        let rim: Vec<Vec3> = (0..n)
            .map(|k| {
                let phi = std::f32::consts::TAU * k as f32 / n as f32;
                Vec3::new(phi.cos(), phi.sin(), 0.3 * (3.0 * phi).sin())
            })
            .collect();
        let tris: Vec<[Vec3; 3]> = (0..n).map(|k| [center, rim[k], rim[(k + 1) % n]]).collect();
        let mut rng = item_rng(22, 0);
        let mut targets: Vec<Vec3> =
            (0..n).map(|k| center.lerp(rim[k], rng.random_range(0.0..0.9))).collect();
        targets.push(center);
        for _ in 0..2000 {
            let k = rng.random_range(0..n);
            targets.push(center.lerp(rim[k], rng.random_range(0.0..0.9)));
        }
        for target in targets {
            let origin = Vec3::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), 3.0);
            let ray = ShearedRay::new(origin, target - origin);
            let any = tris.iter().any(|t| intersect(&ray, t[0], t[1], t[2], f32::INFINITY).is_some());
            assert!(any, "ray from {origin} to shared edge point {target} leaked");
        }
    }

    #[test]
    fn respects_t_range_and_both_sides() {
        let (a, b, c) = (Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
        let down = ShearedRay::new(Vec3::new(0.0, 0.0, 2.0), -Vec3::Z);
        assert_eq!(intersect(&down, a, b, c, f32::INFINITY).map(|h| h.t), Some(2.0));
        assert!(intersect(&down, a, b, c, 1.5).is_none());
        let up = ShearedRay::new(Vec3::new(0.0, 0.0, -2.0), Vec3::Z);
        assert_eq!(intersect(&up, a, b, c, f32::INFINITY).map(|h| h.t), Some(2.0));
        let away = ShearedRay::new(Vec3::new(0.0, 0.0, 2.0), Vec3::Z);
        assert!(intersect(&away, a, b, c, f32::INFINITY).is_none());
    }
}
