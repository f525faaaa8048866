//! Fast SH products and squares of orders 3 and 4, f32 and f64 (docs/method.md section 2; SHEXP's
//! product series and HYB squaring, PG07 eq. 4).
//!
//! The kernels are straight-line code generated from the sparse Gaunt tensor by
//! [`crate::codegen`] (see there for the scheme and operation counts) and checked in as
//! `product_gen.rs`; they equal [`crate::gaunt::Gaunt::product`] up to rounding.

#[rustfmt::skip]
#[path = "product_gen.rs"]
mod generated;

pub use generated::{mul16, mul16_f64, mul9, mul9_f64, square16, square16_f64, square9, square9_f64};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gaunt::Gaunt;
    use proptest::prelude::*;

    fn norm(v: &[f64]) -> f64 {
        v.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// Asserts `fast` (f64) equals `dense` to 1e-12 absolute (inputs in [-1, 1]; both are
    /// sums of the same ~100 terms in different orders).
    fn close_f64(fast: &[f64], dense: &[f64]) -> Result<(), TestCaseError> {
        for (i, (a, b)) in fast.iter().zip(dense).enumerate() {
            prop_assert!((a - b).abs() < 1e-12, "index {i}: {a} vs {b}");
        }
        Ok(())
    }

    /// Asserts the f32 result is within 1e-5 of the f64 reference relative to the scale
    /// `|a| |b|` of the product (individual outputs can cancel to near zero).
    fn close_f32(fast: &[f32], dense: &[f64], scale: f64) -> Result<(), TestCaseError> {
        for (i, (a, b)) in fast.iter().zip(dense).enumerate() {
            prop_assert!((f64::from(*a) - b).abs() <= 1e-5 * scale, "index {i}: {a} vs {b}");
        }
        Ok(())
    }

    fn arb<const N: usize>() -> impl Strategy<Value = [f64; N]> {
        prop::array::uniform(-1.0..1.0f64)
    }

    proptest! {
        #[test]
        fn mul16_matches_gaunt(a in arb::<16>(), b in arb::<16>()) {
            let dense = Gaunt::new(4).product(&a, &b);
            close_f64(&mul16_f64(&a, &b), &dense)?;
            let (a32, b32) = (a.map(|v| v as f32), b.map(|v| v as f32));
            close_f32(&mul16(&a32, &b32), &dense, norm(&a) * norm(&b))?;
        }

        #[test]
        fn square16_matches_gaunt(a in arb::<16>()) {
            let dense = Gaunt::new(4).product(&a, &a);
            close_f64(&square16_f64(&a), &dense)?;
            close_f32(&square16(&a.map(|v| v as f32)), &dense, norm(&a) * norm(&a))?;
        }

        #[test]
        fn mul9_and_square9_match_gaunt(a in arb::<9>(), b in arb::<9>()) {
            let g = Gaunt::new(3);
            let dense = g.product(&a, &b);
            close_f64(&mul9_f64(&a, &b), &dense)?;
            let (a32, b32) = (a.map(|v| v as f32), b.map(|v| v as f32));
            close_f32(&mul9(&a32, &b32), &dense, norm(&a) * norm(&b))?;
            let sq = g.product(&a, &a);
            close_f64(&square9_f64(&a), &sq)?;
            close_f32(&square9(&a32), &sq, norm(&a) * norm(&a))?;
        }

        // Commutativity, and square(a) = mul(a, a) (same terms, grouped differently: 1e-14).
        #[test]
        fn products_commute_and_square_is_self_product(a in arb::<16>(), b in arb::<16>()) {
            let (ab, ba) = (mul16_f64(&a, &b), mul16_f64(&b, &a));
            let (sq, aa) = (square16_f64(&a), mul16_f64(&a, &a));
            for i in 0..16 {
                prop_assert!((ab[i] - ba[i]).abs() < 1e-14);
                prop_assert!((sq[i] - aa[i]).abs() < 1e-14);
            }
        }
    }
}
