//! Named intermediate images of a frame, for the inspector and for debugging.
//!
//! Every pass exposes the textures it writes as [`NamedBuffer`]s; the inspector lists them
//! and maps each to a displayable colour according to its [`BufferKind`].

/// How the channels of a [`NamedBuffer`] are to be read (and shown).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BufferKind {
    /// Linear RGB (radiance, irradiance, albedo) in `rgb`; `a` unused.
    Rgb,
    /// Display-ready colour (already tone mapped and sRGB encoded).
    Display,
    /// One scalar in `r` (a solid angle, a normalization factor, a depth).
    Scalar,
    /// Four coefficients `first_of_four .. first_of_four + 4` of a 16-coefficient SH vector
    /// (order 4, index `l*l + l + m`) in `rgba`.
    Sh16 {
        /// Index of the coefficient held in `r`: 0, 4, 8 or 12.
        first_of_four: u32,
    },
    /// A unit vector in `xyz` (shown as `0.5 + 0.5 v`).
    Vector,
    /// A world-space position in `xyz`, `w` = 1 where a receiver exists.
    Position,
    /// A unit normal in `xyz` and the eye-space depth `z_p` in `w`.
    NormalDepth,
    /// Four weights in `rgba` (e.g. the bilateral weights of a 2x2 block).
    Weights,
    /// A mask: 0 or 1 in `r`.
    Mask,
}

/// One intermediate texture of the frame.
#[derive(Clone, Debug)]
pub struct NamedBuffer {
    /// Short unique name ("receivers.position", "accumulate.log_sh.0").
    pub name: String,
    /// The texture (a cheap handle; it stays valid while the owner keeps it).
    pub texture: wgpu::Texture,
    /// How to read its channels.
    pub kind: BufferKind,
    /// One line saying what it holds, citing the paper where it helps.
    pub description: &'static str,
}

impl NamedBuffer {
    /// Convenience constructor.
    #[must_use]
    pub fn new(
        name: impl Into<String>,
        texture: &wgpu::Texture,
        kind: BufferKind,
        description: &'static str,
    ) -> Self {
        Self { name: name.into(), texture: texture.clone(), kind, description }
    }
}
