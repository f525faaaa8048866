//! Rotation of full SH vectors (not just zonal ones, which eq. 8 of PG07 rotates directly),
//! e.g. to bring a proxy's direction to +z for the exact indirect operator (PG07 eq. 16-17:
//! `I_i = R^-1 M(theta_i) R Lhat`).
//!
//! [`ShRotation::new`]`(order, r)` is the block-diagonal matrix `D(r)` that rotates the
//! *function*: if `f` has coefficients `c`, then `D(r) c` are the coefficients of
//! `f'(s) = f(r^T s)`, so `eval(D(r) c, r d) = eval(c, d)`, and `D(a) D(b) = D(a b)`. Each band
//! `l` is an orthogonal `(2l+1) x (2l+1)` block.
//!
//! The blocks come from the Ivanic-Ruedenberg recurrence (J. Phys. Chem. 100, 6342 (1996),
//! with the 1998 erratum) in their real basis, which has no Condon-Shortley phase; ours is
//! `y_lm = (-1)^m y_lm^IR`, so the block entries are `(-1)^(m+m') D^IR_mm'`.

use glam::{DMat3, Mat3};

/// Highest order [`ShRotation::new`] builds (the recurrence is generic; this bounds the cost
/// and what is tested).
pub const ROTATION_MAX_ORDER: usize = crate::basis::MAX_ORDER;

/// Block-diagonal SH rotation matrix of one order, see the module doc for its meaning.
#[derive(Clone, Debug, PartialEq)]
pub struct ShRotation {
    /// Order `n` (bands `0..n`).
    pub order: usize,
    /// `blocks[l]` is band `l`'s `(2l+1) x (2l+1)` block, row-major, rows and columns ordered
    /// `m = -l..=l` (coefficient index `l*l + l + m`).
    pub blocks: Vec<Vec<f64>>,
}

/// Entry `(m, n)` of a centred `(2l+1)^2` row-major block.
#[inline]
fn at(block: &[f64], l: i32, m: i32, n: i32) -> f64 {
    block[((m + l) * (2 * l + 1) + (n + l)) as usize]
}

/// Ivanic-Ruedenberg `P^l_{i, a, b}` from band 1 and band `l - 1` (their convention).
fn p(i: i32, a: i32, b: i32, l: i32, r1: &[f64], prev: &[f64]) -> f64 {
    let lp = l - 1;
    if b == l {
        at(r1, 1, i, 1) * at(prev, lp, a, lp) - at(r1, 1, i, -1) * at(prev, lp, a, -lp)
    } else if b == -l {
        at(r1, 1, i, 1) * at(prev, lp, a, -lp) + at(r1, 1, i, -1) * at(prev, lp, a, lp)
    } else {
        at(r1, 1, i, 0) * at(prev, lp, a, b)
    }
}

/// Band `l >= 2` block (IR convention) from band 1 and band `l - 1`.
fn next_band(l: i32, r1: &[f64], prev: &[f64]) -> Vec<f64> {
    let size = (2 * l + 1) as usize;
    let mut out = vec![0.0; size * size];
    let delta = |a: i32, b: i32| if a == b { 1.0 } else { 0.0 };
    for m in -l..=l {
        for n in -l..=l {
            let d0 = delta(m, 0);
            let denom = if n.abs() == l { (2 * l * (2 * l - 1)) as f64 } else { ((l + n) * (l - n)) as f64 };
            let ma = m.abs();
            let u = (((l + m) * (l - m)) as f64 / denom).sqrt();
            let v = 0.5 * ((1.0 + d0) * ((l + ma - 1) * (l + ma)) as f64 / denom).sqrt() * (1.0 - 2.0 * d0);
            let w = -0.5 * (((l - ma - 1) * (l - ma)) as f64 / denom).sqrt() * (1.0 - d0);
            let big_u = if u != 0.0 { p(0, m, n, l, r1, prev) } else { 0.0 };
            let big_v = if v == 0.0 {
                0.0
            } else if m == 0 {
                p(1, 1, n, l, r1, prev) + p(-1, -1, n, l, r1, prev)
            } else if m > 0 {
                let d1 = delta(m, 1);
                p(1, m - 1, n, l, r1, prev) * (1.0 + d1).sqrt() - p(-1, -m + 1, n, l, r1, prev) * (1.0 - d1)
            } else {
                let d1 = delta(m, -1);
                p(1, m + 1, n, l, r1, prev) * (1.0 - d1) + p(-1, -m - 1, n, l, r1, prev) * (1.0 + d1).sqrt()
            };
            let big_w = if w == 0.0 {
                0.0
            } else if m > 0 {
                p(1, m + 1, n, l, r1, prev) + p(-1, -m - 1, n, l, r1, prev)
            } else {
                p(1, m - 1, n, l, r1, prev) - p(-1, -m + 1, n, l, r1, prev)
            };
            out[((m + l) as usize) * size + (n + l) as usize] = u * big_u + v * big_v + w * big_w;
        }
    }
    out
}

impl ShRotation {
    /// The rotation matrix of order `order` for the rotation `r` (orthonormal, det +1).
    ///
    /// # Panics
    /// If `order` is 0 or above [`ROTATION_MAX_ORDER`].
    #[must_use]
    pub fn new(order: usize, r: DMat3) -> Self {
        assert!(
            (1..=ROTATION_MAX_ORDER).contains(&order),
            "rotation order must be in 1..={ROTATION_MAX_ORDER}"
        );
        let mut blocks = vec![vec![1.0]];
        if order > 1 {
            // Band 1 is the linear function a . s, which rotates to (r a) . s; the IR basis
            // orders it (y, z, x).
            let axis = |m: i32| match m {
                -1 => 1,
                0 => 2,
                _ => 0,
            };
            let mut r1 = vec![0.0; 9];
            for m in -1..=1 {
                for n in -1..=1 {
                    r1[((m + 1) * 3 + n + 1) as usize] = r.col(axis(n))[axis(m)];
                }
            }
            blocks.push(r1);
            for l in 2..order as i32 {
                let band = next_band(l, &blocks[1], &blocks[l as usize - 1]);
                blocks.push(band);
            }
            // Condon-Shortley phase: (-1)^(m + m').
            for (l, block) in blocks.iter_mut().enumerate() {
                let size = 2 * l + 1;
                for (e, v) in block.iter_mut().enumerate() {
                    if ((e / size) + (e % size)) % 2 == 1 {
                        *v = -*v;
                    }
                }
            }
        }
        Self { order, blocks }
    }

    /// [`ShRotation::new`] from an f32 rotation matrix.
    ///
    /// # Panics
    /// As [`ShRotation::new`].
    #[must_use]
    pub fn from_mat3(order: usize, r: Mat3) -> Self {
        Self::new(order, r.as_dmat3())
    }

    /// Number of coefficients, `order*order`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.order * self.order
    }

    /// Always false (an order is at least 1).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.order == 0
    }

    /// Rotates `f` (length `order*order`).
    ///
    /// # Panics
    /// If `f` has the wrong length.
    #[must_use]
    pub fn apply(&self, f: &[f64]) -> Vec<f64> {
        assert_eq!(
            f.len(),
            self.len(),
            "rotation of order {} applied to {} coefficients",
            self.order,
            f.len()
        );
        let mut out = vec![0.0; f.len()];
        for (l, block) in self.blocks.iter().enumerate() {
            let (base, size) = (l * l, 2 * l + 1);
            for row in 0..size {
                out[base + row] = (0..size).map(|c| block[row * size + c] * f[base + c]).sum();
            }
        }
        out
    }

    /// Rotates an order-3 f32 vector with bands 0-2 of this rotation.
    ///
    /// # Panics
    /// If `order < 3`.
    #[must_use]
    pub fn apply9(&self, f: &[f32; 9]) -> [f32; 9] {
        let mut out = [0.0; 9];
        self.apply_f32(f, &mut out);
        out
    }

    /// Rotates an order-4 f32 vector with bands 0-3 of this rotation.
    ///
    /// # Panics
    /// If `order < 4`.
    #[must_use]
    pub fn apply16(&self, f: &[f32; 16]) -> [f32; 16] {
        let mut out = [0.0; 16];
        self.apply_f32(f, &mut out);
        out
    }

    fn apply_f32(&self, f: &[f32], out: &mut [f32]) {
        let order = crate::basis::order_from_len(f.len());
        assert!(order <= self.order, "rotation of order {} applied to order {order}", self.order);
        for (l, block) in self.blocks.iter().take(order).enumerate() {
            let (base, size) = (l * l, 2 * l + 1);
            for row in 0..size {
                out[base + row] = (0..size).map(|c| block[row * size + c] as f32 * f[base + c]).sum();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::project::{eval, project};
    use crate::quadrature::SphereQuadrature;
    use crate::zonal::rotate_zh;
    use glam::{DQuat, DVec3};
    use proptest::prelude::*;

    fn rot(x: f64, y: f64, z: f64, w: f64) -> DMat3 {
        DMat3::from_quat(DQuat::from_xyzw(x, y, z, w).normalize())
    }

    fn sample_f(order: usize) -> Vec<f64> {
        (0..order * order).map(|i| ((i * 29 % 13) as f64 - 6.0) / 5.0).collect()
    }

    fn arb_rotation() -> impl Strategy<Value = DMat3> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.1..1.0f64).prop_map(|(x, y, z, w)| rot(x, y, z, w))
    }

    #[test]
    fn rotation_rotates_the_function() {
        // eval(D f, r d) = eval(f, d), and D f is the projection of f(r^T s): exact quadrature
        // (degree 2(order-1)), so rounding only: 1e-12.
        let order = 6;
        let f = sample_f(order);
        let r = rot(0.3, -0.5, 0.8, 0.4);
        let d_f = ShRotation::new(order, r).apply(&f);
        for d in [DVec3::X, DVec3::new(0.2, 0.9, -0.1).normalize(), DVec3::new(-0.6, 0.3, 0.7).normalize()] {
            assert!((eval(&d_f, r * d) - eval(&f, d)).abs() < 1e-12);
        }
        let q = SphereQuadrature::exact_for_degree(2 * (order - 1));
        let want = project(order, &q, |s| eval(&f, r.transpose() * s));
        for (a, b) in d_f.iter().zip(&want) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn rotation_of_z_aligned_zh_is_eq_8() {
        // r maps +z to the axis; its D applied to the z-aligned ZH equals eq. 8: 1e-13.
        let zh = [0.9, -0.4, 0.25, 0.6];
        let axis = DVec3::new(-0.3, 0.5, 0.8).normalize();
        let r = DMat3::from_quat(DQuat::from_rotation_arc(DVec3::Z, axis));
        let mut z_aligned = vec![0.0; 16];
        for (l, g) in zh.iter().enumerate() {
            z_aligned[l * l + l] = *g;
        }
        let by_matrix = ShRotation::new(4, r).apply(&z_aligned);
        let by_eq8 = rotate_zh(&zh, axis);
        for (a, b) in by_matrix.iter().zip(&by_eq8) {
            assert!((a - b).abs() < 1e-13);
        }
    }

    #[test]
    fn identity_and_f32_paths() {
        let id = ShRotation::new(5, DMat3::IDENTITY);
        for (l, block) in id.blocks.iter().enumerate() {
            let size = 2 * l + 1;
            for (e, v) in block.iter().enumerate() {
                assert!((v - if e / size == e % size { 1.0 } else { 0.0 }).abs() < 1e-15);
            }
        }
        let m = rot(0.1, 0.7, -0.2, 0.5).as_mat3();
        let r = ShRotation::from_mat3(4, m);
        let f: Vec<f64> = sample_f(4);
        let f32s: [f32; 16] = std::array::from_fn(|i| f[i] as f32);
        let want = r.apply(&f);
        // f32: values O(1), 7 terms per row: 1e-5.
        let got = r.apply16(&f32s);
        assert!(got.iter().zip(&want).all(|(a, b)| (f64::from(*a) - b).abs() < 1e-5));
        let got9 = r.apply9(&std::array::from_fn(|i| f32s[i]));
        let want9 = ShRotation::from_mat3(3, m).apply(&f[..9]);
        assert!(got9.iter().zip(&want9).all(|(a, b)| (f64::from(*a) - b).abs() < 1e-5));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        // Each block is orthogonal (1e-12), so band energy is preserved.
        #[test]
        fn blocks_are_orthogonal(r in arb_rotation()) {
            let d = ShRotation::new(ROTATION_MAX_ORDER, r);
            for (l, b) in d.blocks.iter().enumerate() {
                let size = 2 * l + 1;
                for i in 0..size {
                    for j in 0..size {
                        let dot: f64 = (0..size).map(|k| b[i * size + k] * b[j * size + k]).sum();
                        prop_assert!((dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12, "band {l}");
                    }
                }
            }
        }

        #[test]
        fn rotation_preserves_band_energy(r in arb_rotation(), f in prop::collection::vec(-1.0..1.0f64, 25)) {
            let g = ShRotation::new(5, r).apply(&f);
            for l in 0..5 {
                let e = |v: &[f64]| v[l * l..(l + 1) * (l + 1)].iter().map(|x| x * x).sum::<f64>();
                prop_assert!((e(&f) - e(&g)).abs() < 1e-12);
            }
        }

        // D(a) D(b) = D(a b), checked on a vector: 1e-12.
        #[test]
        fn rotations_compose(a in arb_rotation(), b in arb_rotation(), f in prop::collection::vec(-1.0..1.0f64, 16)) {
            let ab = ShRotation::new(4, a * b).apply(&f);
            let a_b = ShRotation::new(4, a).apply(&ShRotation::new(4, b).apply(&f));
            for (x, y) in ab.iter().zip(&a_b) {
                prop_assert!((x - y).abs() < 1e-12);
            }
        }
    }
}
