//! False-colour maps for scalar buffers, on the CPU (legend, hover swatch, glyphs).
//!
//! The same polynomials are written out in `visualize.wgsl`, which the GPU uses to colour
//! whole buffers; `visualize.rs`' GPU test checks that the two agree. Outputs are
//! sRGB-encoded display values in `[0, 1]`, which is what egui textures hold.

use serde::{Deserialize, Serialize};

/// A map from `t` in `[0, 1]` to a display colour.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Colormap {
    /// Black to white.
    Grey,
    /// Matplotlib's perceptually uniform viridis (polynomial fit by Matt Zucker).
    #[default]
    Viridis,
    /// Google's Turbo (polynomial fit by Ruofei Du).
    Turbo,
    /// Blue, white, red around `t = 0.5`: for signed quantities such as SH coefficients.
    Diverging,
}

impl Colormap {
    /// Every map, in the order the UI lists them.
    pub const ALL: [Self; 4] = [Self::Grey, Self::Viridis, Self::Turbo, Self::Diverging];

    /// The index `visualize.wgsl` switches on.
    #[must_use]
    pub fn shader_index(self) -> u32 {
        match self {
            Self::Grey => 0,
            Self::Viridis => 1,
            Self::Turbo => 2,
            Self::Diverging => 3,
        }
    }

    /// Name shown in the UI.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Grey => "grey",
            Self::Viridis => "viridis",
            Self::Turbo => "turbo",
            Self::Diverging => "diverging",
        }
    }

    /// The colour at `t` (clamped to `[0, 1]`; NaN maps to 0), sRGB-encoded.
    #[must_use]
    pub fn eval(self, t: f32) -> [f32; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let rgb = match self {
            Self::Grey => [t; 3],
            Self::Viridis => viridis(t),
            Self::Turbo => turbo(t),
            Self::Diverging => diverging(t),
        };
        rgb.map(|c| c.clamp(0.0, 1.0))
    }

    /// The colour at `t` as an egui colour.
    #[must_use]
    pub fn color32(self, t: f32) -> egui::Color32 {
        let [r, g, b] = self.eval(t).map(|c| (c * 255.0).round() as u8);
        egui::Color32::from_rgb(r, g, b)
    }
}

/// Horner evaluation of a degree-6 polynomial per channel (coefficients low to high).
fn poly6(c: &[[f32; 3]; 7], t: f32) -> [f32; 3] {
    let mut out = c[6];
    for k in (0..6).rev() {
        for ch in 0..3 {
            out[ch] = out[ch] * t + c[k][ch];
        }
    }
    out
}

fn viridis(t: f32) -> [f32; 3] {
    const C: [[f32; 3]; 7] = [
        [0.277_727_33, 0.005_407_344_5, 0.334_099_8],
        [0.105_093_04, 1.404_613_5, 1.384_590_2],
        [-0.330_861_83, 0.214_847_56, 0.095_095_165],
        [-4.634_230_5, -5.799_101, -19.332_441],
        [6.228_27, 14.179_933, 56.690_55],
        [4.776_385, -13.745_145, -65.353_03],
        [-5.435_456, 4.645_852_6, 26.312_435],
    ];
    poly6(&C, t)
}

fn turbo(t: f32) -> [f32; 3] {
    // Ruofei Du's fit: dot((1, t, t^2, t^3), k4) + dot((t^4, t^5), k2) per channel.
    const R: [f32; 6] = [0.135_721_38, 4.615_392_6, -42.660_324, 132.131_08, -152.942_39, 59.286_38];
    const G: [f32; 6] = [0.091_402_61, 2.194_188_4, 4.842_966_6, -14.185_033, 4.277_298_5, 2.829_566];
    const B: [f32; 6] = [0.106_673_3, 12.641_946, -60.582_047, 110.362_77, -89.903_11, 27.348_25];
    let eval = |k: &[f32; 6]| k.iter().rev().fold(0.0, |acc, &c| acc * t + c);
    [eval(&R), eval(&G), eval(&B)]
}

fn diverging(t: f32) -> [f32; 3] {
    // Linear ramps through white: (0.23, 0.30, 0.75) at 0, white at 0.5, (0.71, 0.02,
    // 0.15) at 1 (the end colours of Moreland's cool-warm map).
    const COOL: [f32; 3] = [0.230, 0.299, 0.754];
    const WARM: [f32; 3] = [0.706, 0.016, 0.150];
    let (end, s) = if t < 0.5 { (COOL, 1.0 - 2.0 * t) } else { (WARM, 2.0 * t - 1.0) };
    end.map(|c| 1.0 + (c - 1.0) * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f32; 3], b: [f32; 3], tol: f32) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn viridis_matches_the_published_anchor_colours() {
        // Matplotlib's viridis at 0, 0.5, 1 is #440154, #21918c, #fde725. The degree-6 fit
        // stays within about 0.01 of the table; 0.02 allows for 8-bit rounding of anchors.
        let hex = |h: u32| [(h >> 16) & 255, (h >> 8) & 255, h & 255].map(|c| c as f32 / 255.0);
        for (t, h) in [(0.0, 0x44_01_54), (0.5, 0x21_91_8c), (1.0, 0xfd_e7_25)] {
            let got = Colormap::Viridis.eval(t);
            assert!(close(got, hex(h), 0.02), "viridis({t}) = {got:?}, table {:?}", hex(h));
        }
    }

    #[test]
    fn turbo_matches_the_published_end_colours() {
        // Turbo's table starts at (0.18995, 0.07176, 0.23217) and ends at (0.47960, 0.01583,
        // 0.01055); the polynomial fit is worst at the ends, where it is off by up to 0.13
        // (blue at 0: 0.107 against 0.232).
        let first = Colormap::Turbo.eval(0.0);
        let last = Colormap::Turbo.eval(1.0);
        assert!(close(first, [0.18995, 0.07176, 0.23217], 0.15), "{first:?}");
        assert!(close(last, [0.47960, 0.01583, 0.01055], 0.15), "{last:?}");
    }

    #[test]
    fn maps_clamp_their_argument_and_grey_is_the_identity() {
        for map in Colormap::ALL {
            assert_eq!(map.eval(-3.0), map.eval(0.0), "{map:?}");
            assert_eq!(map.eval(7.0), map.eval(1.0), "{map:?}");
            assert_eq!(map.eval(f32::NAN), map.eval(0.0), "{map:?}");
        }
        assert_eq!(Colormap::Grey.eval(0.25), [0.25; 3]);
        assert_eq!(Colormap::Diverging.eval(0.5), [1.0; 3]);
    }
}
