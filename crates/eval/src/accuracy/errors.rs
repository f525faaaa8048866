//! The measures of `proxygi accuracy`, over the pixels of one region (the ground, or the
//! proxies' own surfaces): the evaluation's relative RMSE and bias ([`ErrorSums`]), both
//! fractions (the table prints per cent).

use glam::{DVec3, Vec3};
use proxygi_scene::layers::FrameLayers;
use serde::Serialize;

use crate::figures::metrics::{covered, on_plane, ErrorSums};

/// One comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Error {
    /// Relative RMSE, a fraction.
    pub relative_rmse: f64,
    /// `sum (t - r) / sum r`, a fraction.
    pub bias: f64,
}

impl Error {
    /// `test` against `reference` where `mask` holds; zero for an empty or black region.
    #[must_use]
    pub fn of(test: impl Fn(usize) -> DVec3, reference: &[DVec3], mask: &[bool]) -> Self {
        let mut sums = ErrorSums::default();
        for (i, r) in reference.iter().enumerate().filter(|(i, _)| mask[*i]) {
            sums.add_f64(test(i), *r);
        }
        Self { relative_rmse: sums.relative_rmse(), bias: sums.bias() }
    }

    /// A GPU layer against a reference.
    #[must_use]
    pub fn of_layer(test: &[Vec3], reference: &[DVec3], mask: &[bool]) -> Self {
        Self::of(|i| test[i].as_dvec3(), reference, mask)
    }
}

/// The same comparison on the two regions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RegionErrors {
    /// Pixels on the ground plane.
    pub ground: Error,
    /// Every other covered pixel: the spheres' meshes, the mannequins' surfaces.
    pub objects: Error,
}

impl RegionErrors {
    /// `f` on each region's mask.
    #[must_use]
    pub fn of(regions: &Regions, f: impl Fn(&[bool]) -> Error) -> Self {
        Self { ground: f(&regions.ground), objects: f(&regions.objects) }
    }

    /// `self - ideal`, relative RMSE only (the bias of a difference of errors means nothing,
    /// so it is zero).
    #[must_use]
    pub fn excess_over(&self, ideal: &Self) -> PerRegion {
        PerRegion {
            ground: self.ground.relative_rmse - ideal.ground.relative_rmse,
            objects: self.objects.relative_rmse - ideal.objects.relative_rmse,
        }
    }
}

/// One number per region: a relative RMSE above the order-4 ideal's, or a reference's
/// noise (fractions).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PerRegion {
    pub ground: f64,
    pub objects: f64,
}

/// The pixels each region compares.
pub struct Regions {
    pub ground: Vec<bool>,
    pub objects: Vec<bool>,
    /// The objects' lower halves: object pixels whose normal points down (`n.y < -0.3`),
    /// which see the ground.
    pub lower: Vec<bool>,
}

/// `normal.y` below which an object pixel is on its lower half.
pub const LOWER_NORMAL_Y: f32 = -0.3;

impl Regions {
    /// Pixels covered in every one of `layers`, split into those on the ground plane `y = 0`
    /// (by the first layers' positions and normals) and the rest.
    ///
    /// # Panics
    /// If the layers differ in size.
    #[must_use]
    pub fn of(layers: &[&FrameLayers]) -> Self {
        let all = covered(layers);
        let plane = on_plane(layers[0], Vec3::ZERO, Vec3::Y);
        let objects: Vec<bool> = all.iter().zip(&plane).map(|(c, g)| *c && !*g).collect();
        let lower = objects.iter().zip(&layers[0].normal).map(|(o, n)| *o && n.y < LOWER_NORMAL_Y).collect();
        Self { ground: all.iter().zip(&plane).map(|(c, g)| *c && *g).collect(), objects, lower }
    }

    /// Pixels of each region.
    #[must_use]
    pub fn counts(&self) -> (usize, usize) {
        let n = |m: &[bool]| m.iter().filter(|&&b| b).count();
        (n(&self.ground), n(&self.objects))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_of_known_pairs() {
        let reference = [DVec3::ONE, DVec3::splat(2.0), DVec3::splat(5.0)];
        let test = [DVec3::splat(1.1), DVec3::splat(1.8), DVec3::ZERO];
        let e = Error::of(|i| test[i], &reference, &[true, true, false]);
        // |t - r|^2 = 3 (0.01 + 0.04), |r|^2 = 3 (1 + 4); signed 3 (0.1 - 0.2) over 3 (1 + 2).
        assert!((e.relative_rmse - (0.05f64 / 5.0).sqrt()).abs() < 1e-12);
        assert!((e.bias + 0.1 / 3.0).abs() < 1e-12);
        assert_eq!(Error::of(|i| test[i], &reference, &[false; 3]), Error::default());
    }
}
