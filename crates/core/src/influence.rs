//! The coverage oracle of PG07 section 4.1 (docs/method.md section 7): a proxy of centre `c`
//! and radius `r` reaches a receiver `p` only inside its *sphere of influence*, the sphere of
//! radius `eta r` about `c`.
//!
//! The GPU splats a mesh bounding that sphere and runs this test per covered pixel
//! (`in_sphere_of_influence` in the passes' `proxy_terms.wgsl`); the CPU shader
//! ([`crate::shader`]) runs it per proxy. Both test the *original* proxy, before the
//! replacement rules ([`crate::rules`]) move or shrink it, because the splat covers the
//! original sphere of influence. The expansion factors come from [`crate::eta`]; a proxy
//! that passes is smoothly faded out near the boundary by the clamped tables, not here.

use glam::{DVec3, Vec3};

/// Whether the receiver `p` lies strictly inside the sphere of influence of the proxy
/// `(center, radius)` with expansion factor `eta`: `|p - c| < eta r`. f32, as the GPU tests it.
#[inline]
#[must_use]
pub fn in_sphere_of_influence(p: Vec3, center: Vec3, radius: f32, eta: f32) -> bool {
    (center - p).length() < eta * radius
}

/// [`in_sphere_of_influence`] in f64.
#[inline]
#[must_use]
pub fn in_sphere_of_influence_f64(p: DVec3, center: DVec3, radius: f64, eta: f64) -> bool {
    (center - p).length() < eta * radius
}

#[cfg(test)]
mod tests {
    use super::*;

    // The boundary itself is outside (strict test), in both precisions.
    #[test]
    fn inside_strictly_within_eta_r() {
        let c = Vec3::new(1.0, 2.0, -0.5);
        assert!(in_sphere_of_influence(c + Vec3::X * 2.9, c, 0.2, 15.0));
        assert!(!in_sphere_of_influence(c + Vec3::X * 3.0, c, 0.2, 15.0));
        assert!(!in_sphere_of_influence(c + Vec3::Y * 3.1, c, 0.2, 15.0));
        let c64 = c.as_dvec3();
        assert!(in_sphere_of_influence_f64(c64 + DVec3::Z * 1.99, c64, 0.2, 10.0));
        assert!(!in_sphere_of_influence_f64(c64 + DVec3::Z * 2.0, c64, 0.2, 10.0));
    }
}
