//! The display tone curve, on the CPU: the composite pass's ACES fit (docs/method.md section
//! 9), for the figures' images and the composite's tests.
//!
//! The GPU's copy is `aces_fitted` in the passes' `composite/composite.wgsl`; this is the one
//! Rust definition. Stephen Hill's fit of the ACES reference rendering and output transforms
//! ("ACESFitted", BakingLab, MIT licence): linear sRGB/Rec.709 in, the input matrix to the
//! RRT's working space, a rational fit of RRT + ODT, the output matrix back, clamped to
//! display-referred linear `[0, 1]`.

use glam::{Mat3, Vec3};

/// The rational fit of the RRT and ODT, per channel.
fn rrt_and_odt_fit(v: Vec3) -> Vec3 {
    let a = v * (v + 0.024_578_6) - 0.000_090_537;
    let b = v * (0.983_729 * v + 0.432_951) + 0.238_081;
    a / b
}

/// The composite pass's ACES fit: linear sRGB in, display-referred linear in `[0, 1]` out.
/// The matrices are Hill's row-major ones, written as glam columns (transposed).
#[must_use]
pub fn aces_fitted(colour: Vec3) -> Vec3 {
    let input = Mat3::from_cols(
        Vec3::new(0.597_19, 0.076_00, 0.028_40),
        Vec3::new(0.354_58, 0.908_34, 0.133_83),
        Vec3::new(0.048_23, 0.015_66, 0.837_77),
    );
    let output = Mat3::from_cols(
        Vec3::new(1.604_75, -0.102_08, -0.003_27),
        Vec3::new(-0.531_08, 1.108_13, -0.072_76),
        Vec3::new(-0.073_67, -0.006_05, 1.076_02),
    );
    (output * rrt_and_odt_fit(input * colour)).clamp(Vec3::ZERO, Vec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Black stays black (to the fit's offset, 0.000090537/0.238081 = 3.8e-4, clamped at 0),
    // grey stays grey (each matrix row sums to 1 within 1e-5), and bright light saturates
    // (the fit tends to 1/0.983729 > 1 before the clamp).
    #[test]
    fn black_grey_and_white() {
        assert_eq!(aces_fitted(Vec3::ZERO), Vec3::ZERO);
        let grey = aces_fitted(Vec3::splat(0.18));
        assert!((grey.x - grey.y).abs() < 1e-4 && (grey.y - grey.z).abs() < 1e-4, "{grey}");
        assert_eq!(aces_fitted(Vec3::splat(1e4)), Vec3::ONE);
    }
}
