//! Error metrics of the evaluation, all over a mask of pixels (or points) that both images
//! cover:
//!
//! * relative squared error `sum |t - r|^2 / sum |r|^2` (PG07 Fig. 4 and Fig. 5's measure),
//!   over RGB;
//! * relative RMSE, its square root;
//! * bias `sum (t - r) / sum r` over pixels and channels: the mean signed error relative to
//!   the mean reference, negative when the test is too dark;
//! * RMSE `sqrt(mean over pixels and channels (t - r)^2)`, in the images' units;
//! * mean FLIP (Andersson et al. 2020, NVIDIA's `nv-flip`), the perceptual metric: the mean
//!   of FLIP's per-pixel error in `[0, 1]` between two tone-mapped sRGB images viewed at
//!   67 pixels per degree (FLIP's default: a 0.7 m viewing distance from a 24" 4K monitor).

use glam::Vec3;
use proxygi_scene::layers::FrameLayers;

/// Sums of a pairwise comparison over a mask.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorSums {
    /// `sum |t - r|^2`.
    pub squared_error: f64,
    /// `sum |r|^2`.
    pub squared_reference: f64,
    /// `sum (t - r)` over pixels and channels.
    pub signed_error: f64,
    /// `sum r` over pixels and channels.
    pub reference_sum: f64,
    /// Number of pixels compared.
    pub count: usize,
}

impl ErrorSums {
    /// Compares `test` with `reference` where `mask` is true.
    #[must_use]
    pub fn of(test: &[Vec3], reference: &[Vec3], mask: &[bool]) -> Self {
        let mut sums = Self::default();
        for ((t, r), &m) in test.iter().zip(reference).zip(mask) {
            if m {
                sums.add(*t, *r);
            }
        }
        sums
    }

    /// Adds one pair.
    pub fn add(&mut self, test: Vec3, reference: Vec3) {
        self.add_f64(test.as_dvec3(), reference.as_dvec3());
    }

    /// Adds one pair given in f64.
    pub fn add_f64(&mut self, test: glam::DVec3, reference: glam::DVec3) {
        self.squared_error += (test - reference).length_squared();
        self.squared_reference += reference.length_squared();
        self.signed_error += (test - reference).element_sum();
        self.reference_sum += reference.element_sum();
        self.count += 1;
    }

    /// `sum (t - r) / sum r`; 0 for an empty or black reference.
    #[must_use]
    pub fn bias(&self) -> f64 {
        if self.reference_sum.abs() > 0.0 {
            self.signed_error / self.reference_sum
        } else {
            0.0
        }
    }

    /// `sum |t - r|^2 / sum |r|^2`; 0 for an empty comparison.
    #[must_use]
    pub fn relative_squared_error(&self) -> f64 {
        if self.squared_reference > 0.0 {
            self.squared_error / self.squared_reference
        } else {
            0.0
        }
    }

    /// `sqrt(relative_squared_error)`.
    #[must_use]
    pub fn relative_rmse(&self) -> f64 {
        self.relative_squared_error().sqrt()
    }

    /// `sqrt(sum |t - r|^2 / (3 count))`; 0 for an empty comparison.
    #[must_use]
    pub fn rmse(&self) -> f64 {
        if self.count > 0 {
            (self.squared_error / (3.0 * self.count as f64)).sqrt()
        } else {
            0.0
        }
    }
}

/// Pixels covered in every one of `layers`.
///
/// # Panics
/// If the layers differ in size.
#[must_use]
pub fn covered(layers: &[&FrameLayers]) -> Vec<bool> {
    let n = layers[0].pixel_count();
    assert!(layers.iter().all(|l| l.pixel_count() == n), "layers of different sizes");
    (0..n).map(|i| layers.iter().all(|l| l.alpha[i] > 0.5)).collect()
}

/// Pixels of `layers` lying on the plane through `point` with unit normal `normal` (the
/// ground), within 1 mm and with a normal within 1 degree of it.
#[must_use]
pub fn on_plane(layers: &FrameLayers, point: Vec3, normal: Vec3) -> Vec<bool> {
    (0..layers.pixel_count())
        .map(|i| {
            layers.alpha[i] > 0.5
                && (layers.position[i] - point).dot(normal).abs() < 1e-3
                && layers.normal[i].dot(normal) > 0.9998
        })
        .collect()
}

/// Element-wise `a && b`.
#[must_use]
pub fn and(a: &[bool], b: &[bool]) -> Vec<bool> {
    a.iter().zip(b).map(|(x, y)| *x && *y).collect()
}

/// `layers` sampled at the pixel centres of an image `factor` times smaller per axis:
/// pixel `(x, y)` of the result is pixel `(factor x + (factor - 1)/2, ...)` of `layers`. For
/// an odd `factor` the two pixel centres are the same point of the image plane, so a GPU
/// frame rendered `factor` times larger than a reference compares with it point by point.
///
/// # Panics
/// If `factor` is even or does not divide the size.
#[must_use]
pub fn centre_samples(layers: &FrameLayers, factor: u32) -> FrameLayers {
    assert!(!factor.is_multiple_of(2), "centre sampling needs an odd factor");
    assert!(
        layers.width.is_multiple_of(factor) && layers.height.is_multiple_of(factor),
        "factor must divide the size"
    );
    let (w, h) = (layers.width / factor, layers.height / factor);
    let mut out = FrameLayers::zeroed(w, h);
    let half = (factor - 1) / 2;
    for y in 0..h {
        for x in 0..w {
            let src = layers.index(factor * x + half, factor * y + half);
            let dst = out.index(x, y);
            out.beauty[dst] = layers.beauty[src];
            out.irradiance[dst] = layers.irradiance[src];
            out.direct[dst] = layers.direct[src];
            out.indirect[dst] = layers.indirect[src];
            out.position[dst] = layers.position[src];
            out.normal[dst] = layers.normal[src];
            out.alpha[dst] = layers.alpha[src];
        }
    }
    out
}

/// Mean FLIP error and the per-pixel error map between two sRGB8 RGB images of
/// `width x height` (`test` against `reference`).
#[must_use]
pub fn flip(test: &[u8], reference: &[u8], width: u32, height: u32) -> (f64, Vec<f32>) {
    let reference = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let test = nv_flip::FlipImageRgb8::with_data(width, height, test);
    let error = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let pool = nv_flip::FlipPool::from_image(&error);
    (f64::from(pool.mean()), error.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_errors_of_known_pairs() {
        let r = [Vec3::ONE, Vec3::new(2.0, 0.0, 0.0)];
        let t = [Vec3::ONE * 1.1, Vec3::new(2.0, 0.0, 0.0)];
        let e = ErrorSums::of(&t, &r, &[true, true]);
        // |0.1 (1,1,1)|^2 = 0.03; |r|^2 = 3 + 4.
        assert!((e.relative_squared_error() - 0.03 / 7.0).abs() < 1e-7);
        assert!((e.rmse() - (0.03f64 / 6.0).sqrt()).abs() < 1e-7);
        let masked = ErrorSums::of(&t, &r, &[false, true]);
        assert_eq!(masked.relative_squared_error(), 0.0);
        assert_eq!(masked.count, 1);
    }

    #[test]
    fn centre_samples_pick_the_middle_pixel() {
        let mut big = FrameLayers::zeroed(6, 3);
        for i in 0..big.pixel_count() {
            big.direct[i] = Vec3::splat(i as f32);
        }
        let small = centre_samples(&big, 3);
        assert_eq!((small.width, small.height), (2, 1));
        assert_eq!(small.direct[0], Vec3::splat(big.index(1, 1) as f32));
        assert_eq!(small.direct[1], Vec3::splat(big.index(4, 1) as f32));
    }

    #[test]
    fn flip_is_zero_for_identical_images_and_positive_otherwise() {
        let a = vec![128u8; 16 * 16 * 3];
        let mut b = a.clone();
        for v in b.iter_mut().step_by(7) {
            *v = 255;
        }
        assert_eq!(flip(&a, &a, 16, 16).0, 0.0);
        assert!(flip(&b, &a, 16, 16).0 > 0.01);
    }
}
