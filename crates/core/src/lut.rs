//! Uniformly sampled 1D lookup tables, sampled exactly as the GPU samples them.
//!
//! The GPU passes read these tables from storage buffers and interpolate by hand (no
//! texture filtering), with the formula in [`Lut::sample`]: the CPU reference shader and
//! the WGSL code therefore agree to f32 rounding.

use serde::{Deserialize, Serialize};

/// `N` values per entry, tabulated at `x_k = x_min + k * (x_max - x_min) / (len - 1)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lut<const N: usize> {
    /// Abscissa of the first entry.
    pub x_min: f32,
    /// Abscissa of the last entry.
    pub x_max: f32,
    /// Entries, at least two.
    #[serde(with = "serde_arrays")]
    pub values: Vec<[f32; N]>,
}

impl<const N: usize> Lut<N> {
    /// Tabulates `f` at `len` evenly spaced points of `[x_min, x_max]`.
    ///
    /// # Panics
    /// If `len < 2` or the range is empty.
    #[must_use]
    pub fn tabulate(x_min: f64, x_max: f64, len: usize, mut f: impl FnMut(f64) -> [f64; N]) -> Self {
        assert!(len >= 2 && x_max > x_min, "a table needs two entries and a non-empty range");
        let values = (0..len)
            .map(|k| {
                let x = x_min + (x_max - x_min) * k as f64 / (len - 1) as f64;
                f(x).map(|v| v as f32)
            })
            .collect();
        Self { x_min: x_min as f32, x_max: x_max as f32, values }
    }

    /// Number of entries.
    #[must_use]
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always false: a table has at least two entries.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Abscissa of entry `k`.
    #[must_use]
    pub fn x(&self, k: usize) -> f32 {
        self.x_min + (self.x_max - self.x_min) * k as f32 / (self.len() - 1) as f32
    }

    /// Linear interpolation, clamped to the end entries: what the tables' WGSL `lut_sample`
    /// computes on the GPU (the passes' tests compare the two through the shaders).
    #[must_use]
    pub fn sample(&self, x: f32) -> [f32; N] {
        let last = (self.len() - 1) as f32;
        let t = ((x - self.x_min) / (self.x_max - self.x_min) * last).clamp(0.0, last);
        let k = (t.floor() as usize).min(self.len() - 2);
        let f = t - k as f32;
        let (a, b) = (self.values[k], self.values[k + 1]);
        std::array::from_fn(|i| a[i] + (b[i] - a[i]) * f)
    }

    /// The same interpolation in f64, for the f64 reference path.
    #[must_use]
    pub fn sample_f64(&self, x: f64) -> [f64; N] {
        let last = (self.len() - 1) as f64;
        let t = ((x - self.x_min as f64) / (self.x_max as f64 - self.x_min as f64) * last).clamp(0.0, last);
        let k = (t.floor() as usize).min(self.len() - 2);
        let f = t - k as f64;
        let (a, b) = (self.values[k], self.values[k + 1]);
        std::array::from_fn(|i| a[i] as f64 + (b[i] as f64 - a[i] as f64) * f)
    }
}

/// serde for `Vec<[f32; N]>` with const `N` (serde derives arrays only up to 32 and not
/// for const generics).
mod serde_arrays {
    use serde::de::Error;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer, const N: usize>(v: &[[f32; N]], s: S) -> Result<S::Ok, S::Error> {
        let rows: Vec<&[f32]> = v.iter().map(|r| r.as_slice()).collect();
        rows.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Vec<[f32; N]>, D::Error> {
        let rows = Vec::<Vec<f32>>::deserialize(d)?;
        rows.into_iter()
            .map(|r| {
                <[f32; N]>::try_from(r.as_slice())
                    .map_err(|_| D::Error::custom(format!("expected rows of {N} values")))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_linear_functions_exactly_and_clamps() {
        let lut = Lut::<2>::tabulate(0.0, 1.0, 11, |x| [2.0 * x + 1.0, -x]);
        for &x in &[0.0f32, 0.05, 0.33, 0.71, 1.0] {
            let v = lut.sample(x);
            assert!((v[0] - (2.0 * x + 1.0)).abs() < 1e-6);
            assert!((v[1] + x).abs() < 1e-6);
        }
        assert_eq!(lut.sample(-3.0), [1.0, 0.0]);
        assert_eq!(lut.sample(7.0), [3.0, -1.0]);
    }
}
