//! Named intermediate images of a frame, for the inspector, the tests and debugging.
//!
//! Every texture a pass writes has one [`BufferId`] here: its name (the wgpu label, the
//! inspector's catalog key, the tests' key), what it holds and how to read it. The four-texture
//! SH families (`accumulate.log_sh.0..3`, `accumulate.occlusion.0..3`) are [`BufferFamily`]s,
//! whose members [`BufferFamily::member`] names. The inspector lists them as [`NamedBuffer`]s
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

/// One intermediate texture of the frame: its name, what it holds, how to read it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BufferId {
    /// The name, or the family's name for a member of a [`BufferFamily`].
    base: &'static str,
    /// The member's index within its family.
    index: Option<u32>,
    /// One line saying what it holds, citing the paper where it helps.
    pub description: &'static str,
    /// How to read its channels.
    pub kind: BufferKind,
}

impl BufferId {
    const fn new(name: &'static str, kind: BufferKind, description: &'static str) -> Self {
        Self { base: name, index: None, description, kind }
    }

    /// The short unique name ("receivers.display.position", "accumulate.log_sh.0"), also the
    /// texture's wgpu label.
    #[must_use]
    pub fn name(&self) -> String {
        match self.index {
            Some(i) => format!("{}.{i}", self.base),
            None => self.base.to_owned(),
        }
    }
}

impl std::fmt::Display for BufferId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

/// Four textures holding one 16-coefficient SH vector, four coefficients each
/// ([`BufferKind::Sh16`]), named `name.0` to `name.3`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BufferFamily {
    /// The members' common name before their index.
    pub name: &'static str,
    /// What the members hold together.
    pub description: &'static str,
}

impl BufferFamily {
    /// Member `i` (`0..4`): coefficients `4 i .. 4 i + 4`.
    #[must_use]
    pub const fn member(self, i: u32) -> BufferId {
        BufferId {
            base: self.name,
            index: Some(i),
            description: self.description,
            kind: BufferKind::Sh16 { first_of_four: 4 * i },
        }
    }

    /// The four members in order.
    #[must_use]
    pub const fn members(self) -> [BufferId; 4] {
        [self.member(0), self.member(1), self.member(2), self.member(3)]
    }
}

/// Receiver position at display resolution.
pub const DISPLAY_POSITION: BufferId = BufferId::new(
    "receivers.display.position",
    BufferKind::Position,
    "receiver position p (world), w = the surface's object id (> 0) where one is (PG07 sec. 4)",
);
/// Receiver normal and depth at display resolution.
pub const DISPLAY_NORMAL_DEPTH: BufferId = BufferId::new(
    "receivers.display.normal_depth",
    BufferKind::NormalDepth,
    "receiver normal N_p (world) and eye-space depth z_p = (p - e) . E (PG07 sec. 4)",
);
/// Receiver albedo at display resolution.
pub const DISPLAY_ALBEDO: BufferId = BufferId::new(
    "receivers.display.albedo",
    BufferKind::Rgb,
    "linear albedo: base colour factor times texture",
);
/// Receiver position at receiver-buffer resolution.
pub const COARSE_POSITION: BufferId = BufferId::new(
    "receivers.coarse.position",
    BufferKind::Position,
    "receiver position p (world), w = the surface's object id (> 0) where one is (PG07 sec. 4)",
);
/// Receiver normal and depth at receiver-buffer resolution.
pub const COARSE_NORMAL_DEPTH: BufferId = BufferId::new(
    "receivers.coarse.normal_depth",
    BufferKind::NormalDepth,
    "receiver normal N_p (world) and eye-space depth z_p = (p - e) . E (PG07 sec. 4)",
);
/// The summed log visibility.
pub const LOG_SH: BufferFamily = BufferFamily {
    name: "accumulate.log_sh",
    description: "accumulated log visibility sum_i O_i^log (PG07 eq. 4), four coefficients",
};
/// The unnormalized indirect sums.
pub const INDIRECT_SUM: BufferId = BufferId::new(
    "accumulate.indirect_sum",
    BufferKind::Rgb,
    "unnormalized indirect sum_i rho_i/pi I_i . H(N) (rgb) and omega_p = sum_i omega_i (a) (PG07 eq. 12)",
);
/// The indirect term's two extra sums: the ground's shadow and the solid angles outside
/// the shadow spheres.
pub const INDIRECT_EXTRAS: BufferId = BufferId::new(
    "accumulate.indirect_extras",
    BufferKind::Scalar,
    "r: summed ln(1 - F_i) of the ground's light each proxy hides in its indirect sphere of influence, the ground term is scaled by its exp (docs/method.md 6.7); g: the solid angles of the proxies outside their shadow sphere, which join xi_p's union as they are (6.5)",
);
/// The exponentiated visibility `O_p`.
pub const OCCLUSION: BufferFamily = BufferFamily {
    name: "accumulate.occlusion",
    description: "O_p = exp*(sum_i O_i^log), HYB (PG07 eq. 4), four coefficients",
};
/// Direct irradiance at the accumulation resolution.
pub const SHADE_DIRECT: BufferId = BufferId::new(
    "accumulate.shade.direct",
    BufferKind::Rgb,
    "direct irradiance O_p . Ltilde(N_p) at the accumulation resolution (PG07 eq. 10)",
);
/// Indirect irradiance at the accumulation resolution.
pub const SHADE_INDIRECT: BufferId = BufferId::new(
    "accumulate.shade.indirect",
    BufferKind::Rgb,
    "indirect irradiance xi_p sum_i rho_i/pi I_i . H(N_p) at the accumulation resolution",
);
/// The overlap normalization.
pub const XI: BufferId = BufferId::new(
    "accumulate.xi",
    BufferKind::Scalar,
    "overlap normalization xi_p = (1 - O_p)_0 / (omega_p / sqrt(4 pi)) (PG07 eq. 12)",
);
/// Direct irradiance at display resolution.
pub const UPSAMPLED_DIRECT: BufferId = BufferId::new(
    "accumulate.upsampled.direct",
    BufferKind::Rgb,
    "direct irradiance at display resolution, e = O_p T upsampled and shaded with the display normal (PG07 sec. 4.2)",
);
/// Indirect irradiance at display resolution.
pub const UPSAMPLED_INDIRECT: BufferId = BufferId::new(
    "accumulate.upsampled.indirect",
    BufferKind::Rgb,
    "indirect irradiance upsampled to display resolution (PG07 sec. 4.2)",
);
/// The upsampling weights.
pub const UPSAMPLE_WEIGHTS: BufferId = BufferId::new(
    "accumulate.upsample.weights",
    BufferKind::Weights,
    "unnormalized upsampling weights of the 2x2 coarse block (PG07 eq. 11)",
);
/// The fallback mask.
pub const UPSAMPLE_FALLBACK: BufferId = BufferId::new(
    "accumulate.upsample.fallback",
    BufferKind::Mask,
    "1 where no coarse sample matched and the fallback shaded the pixel (PG07 sec. 4.2)",
);
/// The adaptive pyramid's level each display pixel reads.
pub const SAMPLING_LEVEL: BufferId = BufferId::new(
    "sampling.level",
    BufferKind::Scalar,
    "the pyramid level each pixel is interpolated from: 0 the receiver buffer at 1/k, j at 1/(k/2^j) (docs/method.md 8.1)",
);
/// The adaptive pyramid's refinement mask.
pub const SAMPLING_REFINED: BufferId = BufferId::new(
    "sampling.refined",
    BufferKind::Scalar,
    "the finest pyramid level shaded at each pixel: the refinement mask (docs/method.md 8.1)",
);
/// The linear beauty.
pub const BEAUTY: BufferId = BufferId::new(
    "composite.beauty",
    BufferKind::Rgb,
    "outgoing radiance albedo/pi (direct + indirect), environment behind (linear)",
);
/// The final image.
pub const FINAL: BufferId = BufferId::new(
    "composite.final",
    BufferKind::Display,
    "exposed, ACES-fitted tone-mapped, sRGB-encoded final image",
);

/// Every buffer, in the order the inspector lists them.
pub const ALL: [BufferId; 26] = [
    DISPLAY_POSITION,
    DISPLAY_NORMAL_DEPTH,
    COARSE_POSITION,
    COARSE_NORMAL_DEPTH,
    DISPLAY_ALBEDO,
    LOG_SH.member(0),
    LOG_SH.member(1),
    LOG_SH.member(2),
    LOG_SH.member(3),
    INDIRECT_SUM,
    INDIRECT_EXTRAS,
    OCCLUSION.member(0),
    OCCLUSION.member(1),
    OCCLUSION.member(2),
    OCCLUSION.member(3),
    SHADE_DIRECT,
    SHADE_INDIRECT,
    XI,
    UPSAMPLED_DIRECT,
    UPSAMPLED_INDIRECT,
    UPSAMPLE_WEIGHTS,
    UPSAMPLE_FALLBACK,
    SAMPLING_LEVEL,
    SAMPLING_REFINED,
    BEAUTY,
    FINAL,
];

/// One intermediate texture of the frame.
#[derive(Clone, Debug)]
pub struct NamedBuffer {
    /// Which buffer it is.
    pub id: BufferId,
    /// [`BufferId::name`].
    pub name: String,
    /// The texture (a cheap handle; it stays valid while the owner keeps it).
    pub texture: wgpu::Texture,
    /// How to read its channels.
    pub kind: BufferKind,
    /// One line saying what it holds, citing the paper where it helps.
    pub description: &'static str,
}

impl NamedBuffer {
    /// `texture` as the buffer `id`.
    #[must_use]
    pub fn new(id: BufferId, texture: &wgpu::Texture) -> Self {
        Self { id, name: id.name(), texture: texture.clone(), kind: id.kind, description: id.description }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique() {
        let mut names: Vec<String> = ALL.iter().map(BufferId::name).collect();
        let count = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), count);
        assert_eq!(LOG_SH.member(2).name(), "accumulate.log_sh.2");
        assert_eq!(OCCLUSION.member(3).kind, BufferKind::Sh16 { first_of_four: 12 });
    }
}
