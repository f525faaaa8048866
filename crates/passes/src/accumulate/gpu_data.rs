//! The accumulation passes' GPU structs, each defined once here (crate-visible, for every pass
//! that includes `common.wgsl`): `Params`, `Lighting`, `Proxy`, `ProxyIrradiance` of
//! `common.wgsl` and `CoarseSample` of `coarse_sample.wgsl`, whose offsets and sizes the
//! layout test (`layout_check`) compares with the WGSL.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};
use proxygi_core::far_field::{FarCluster, FAR_COEFFICIENTS, FAR_LEVELS};
use proxygi_core::indirect::Normalization;
use proxygi_core::shader::Lighting;
use proxygi_core::{Proxy, ShadeParams};

use super::{AccumulationMode, Upsample};

/// `Params` of `common.wgsl`: the technique's parameters and the per-frame values.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuParams {
    pub clip_from_world: [f32; 16],
    pub eta_shadow: f32,
    pub eta_indirect: f32,
    pub exp_squarings: u32,
    pub proxy_count: u32,
    pub shadows: u32,
    pub rules: u32,
    pub normalization: u32,
    pub upsample: u32,
    pub sample_offset: f32,
    pub scale: u32,
    pub depth_epsilon: f32,
    pub fallback_threshold: f32,
    pub far_cluster_count: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

const _: () = assert!(std::mem::size_of::<GpuParams>() == 128);

impl GpuParams {
    /// The uniform for `params` and `mode`, accumulating into receivers rasterized with
    /// `clip_from_world` at `scale` display pixels per texel, whose texel centres sit
    /// `sample_offset` display pixels from `(i + 1/2) scale` (`ReceiverTargets::sample_offset`),
    /// with `counts` = (proxies, far clusters) uploaded.
    pub fn new(
        params: &ShadeParams,
        mode: &AccumulationMode,
        clip_from_world: Mat4,
        (proxy_count, far_cluster_count): (u32, u32),
        scale: u32,
        sample_offset: f32,
    ) -> Self {
        Self {
            clip_from_world: clip_from_world.to_cols_array(),
            eta_shadow: params.eta_shadow,
            eta_indirect: params.eta_indirect,
            exp_squarings: params.exp_squarings,
            proxy_count,
            shadows: u32::from(params.shadows),
            rules: params.rules.gpu_index(),
            normalization: match params.normalization {
                Normalization::SolidAngle => 0,
                Normalization::Projected => 1,
            },
            upsample: match mode.upsample {
                Upsample::Bilateral | Upsample::Full => 0,
                Upsample::Bilinear => 1,
            },
            sample_offset,
            scale,
            depth_epsilon: mode.depth_epsilon,
            fallback_threshold: mode.fallback_threshold,
            far_cluster_count,
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
        }
    }
}

/// `Lighting` of `common.wgsl`: radiance (order 4) and irradiance (order 3), rgb per
/// coefficient padded to `vec4`, the direct-light transfer matrix of `shade.wgsl`, and the sun
/// split off the sky (all zero without one).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuLighting {
    pub sh: [[f32; 4]; 16],
    pub irradiance: [[f32; 4]; 9],
    /// `T_ij = sum_k Gamma_ijk L_k` of the sky without the sun (`Lighting::sky_sh`) at
    /// `[9 i + j]`: `O . (H(N) * L) = sum_ij O_i T_ij H_j` because `H(N)` has bands 0-2 only
    /// (PG07 eq. 10).
    pub transfer: [[f32; 4]; 144],
    /// xyz: the sun's unit direction.
    pub sun_direction: [f32; 4],
    /// rgb: its irradiance `E`.
    pub sun_irradiance: [f32; 4],
    /// Its normalized order-4 shape `u`.
    pub sun_shape: [[f32; 4]; 4],
    /// rgb: the ground's reflected radiance times `pi / 2` (`proxygi_core::ground`), all
    /// zero without it.
    pub ground_radiance: [f32; 4],
    /// xyz: the ground's unit normal `m`; w: its offset (`m . x = w` on it).
    pub ground_normal: [f32; 4],
    /// The sky the direct term's product shades (`Lighting::sky_sh`), for the far field.
    pub sky: [[f32; 4]; 16],
}

const _: () = assert!(std::mem::size_of::<GpuLighting>() == (25 + 144 + 8 + 16) * 16);

/// `ProxyIrradiance` of `common.wgsl`: the order-3 irradiance one proxy re-radiates under
/// `Bounce::Shadowed` (`proxygi_core::bounce::proxy_irradiance`), rgb per coefficient.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuProxyIrradiance {
    pub irradiance: [[f32; 4]; 9],
}

const _: () = assert!(std::mem::size_of::<GpuProxyIrradiance>() == 9 * 16);

/// `FarCluster` of `common.wgsl` (`proxygi_core::far_field::FarCluster`): each level's
/// emission and hidden area packed into [`FAR_COEFFICIENTS`] vec4s, the fewest loads in the
/// shader's loop over the objects.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuFarCluster {
    /// xyz: the centre; w: `skip`, as a float (exact below 2^24; its bits as a u32 would be a
    /// denormal, which GPUs may flush).
    pub center: [f32; 4],
    /// The levels' reaches.
    pub reach: [f32; 4],
    /// Level `k` at `[4 k, 4 k + 4)`: xyz the emission's rgb per coefficient; w of the first
    /// the level's hidden area.
    pub levels: [[f32; 4]; FAR_LEVELS * FAR_COEFFICIENTS],
}

const _: () =
    assert!(FAR_LEVELS == 4 && FAR_COEFFICIENTS == 4 && std::mem::size_of::<GpuFarCluster>() == 18 * 16);

impl From<&FarCluster> for GpuFarCluster {
    fn from(cluster: &FarCluster) -> Self {
        Self {
            center: cluster.center.extend(cluster.skip as f32).to_array(),
            reach: cluster.reach,
            levels: std::array::from_fn(|i| {
                let (k, j) = (i / FAR_COEFFICIENTS, i % FAR_COEFFICIENTS);
                let area = if j == 0 { cluster.area[k] } else { 0.0 };
                cluster.emission[k][j].extend(area).to_array()
            }),
        }
    }
}

impl From<&[Vec3; 9]> for GpuProxyIrradiance {
    fn from(irradiance: &[Vec3; 9]) -> Self {
        Self { irradiance: irradiance.map(padded) }
    }
}

/// The order-4 Gaunt tensor, built once.
fn gaunt4() -> &'static proxygi_core::gaunt::Gaunt {
    static GAUNT: std::sync::OnceLock<proxygi_core::gaunt::Gaunt> = std::sync::OnceLock::new();
    GAUNT.get_or_init(|| proxygi_core::gaunt::Gaunt::new(4))
}

/// `T_ij = sum_k Gamma_ijk L_k` for `i < 16`, `j < 9` (f64 sums, rounded once).
fn direct_transfer(sh: &[Vec3; 16]) -> [[f32; 4]; 144] {
    let mut t = [glam::DVec3::ZERO; 144];
    for &(i, j, k, value) in &gaunt4().entries {
        if j < 9 {
            t[9 * usize::from(i) + usize::from(j)] += value * sh[usize::from(k)].as_dvec3();
        }
    }
    t.map(|v| padded(v.as_vec3()))
}

fn padded(v: Vec3) -> [f32; 4] {
    v.extend(0.0).to_array()
}

impl From<&Lighting> for GpuLighting {
    fn from(lighting: &Lighting) -> Self {
        let (sun_direction, sun_irradiance, sun_shape) =
            lighting.sun().map_or(([0.0; 4], [0.0; 4], [[0.0; 4]; 4]), |sun| {
                (padded(sun.direction), padded(sun.irradiance), bytemuck::cast(sun.shape))
            });
        Self {
            sh: lighting.sh().map(padded),
            irradiance: lighting.irradiance().map(padded),
            transfer: direct_transfer(lighting.sky_sh()),
            sun_direction,
            sun_irradiance,
            sun_shape,
            ground_radiance: lighting
                .ground()
                .map_or([0.0; 4], |g| padded(g.radiance * std::f32::consts::FRAC_PI_2)),
            ground_normal: lighting
                .ground()
                .map_or([0.0; 4], |g| [g.normal.x, g.normal.y, g.normal.z, g.offset]),
            sky: lighting.sky_sh().map(padded),
        }
    }
}

/// An object id as the GPU carries it: an `f32`, exact below [`proxygi_core::MAX_OBJECT_ID`]
/// (larger ids, which no scene file can create, saturate and may then compare equal).
#[allow(clippy::cast_precision_loss)]
pub(crate) fn object_id(object: proxygi_core::ObjectId) -> f32 {
    object.min(proxygi_core::MAX_OBJECT_ID) as f32
}

/// `Proxy` of `common.wgsl`, also the splats' per-instance vertex data.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub(crate) struct GpuProxy {
    pub center_radius: [f32; 4],
    /// rgb: albedo; w: the proxy's object id as an `f32` (exact below
    /// [`proxygi_core::MAX_OBJECT_ID`]).
    pub albedo: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<GpuProxy>() == 32);

impl From<&Proxy> for GpuProxy {
    fn from(proxy: &Proxy) -> Self {
        Self {
            center_radius: proxy.center.extend(proxy.radius).to_array(),
            albedo: proxy.albedo.extend(object_id(proxy.object)).to_array(),
        }
    }
}

impl GpuProxy {
    /// The splats' instance vertex layout: `center_radius` at location 1, `albedo` at 2.
    pub const INSTANCE_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
        wgpu::vertex_attr_array![1 => Float32x4, 2 => Float32x4];
}

/// `CoarseSample` of `coarse_sample.wgsl`: one receiver-buffer sample as the resolve reads it,
/// the exitance `e_j` (27 floats), the normalized indirect irradiance (3) and the sun's
/// visibility (1), packed in order into eight vec4.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuCoarseSample {
    pub words: [[f32; 4]; 8],
}

const _: () = assert!(std::mem::size_of::<GpuCoarseSample>() == 128);

impl GpuCoarseSample {
    /// The 31 packed floats and one zero.
    fn floats(&self) -> [f32; 32] {
        bytemuck::cast(self.words)
    }

    /// The exitance `e_j = sum_i O_i T_ij`, `j < 9` (rgb): the direct irradiance is
    /// `e . H(N)` (PG07 eq. 10).
    #[must_use]
    pub fn exitance(&self) -> [Vec3; 9] {
        let f = self.floats();
        std::array::from_fn(|j| Vec3::new(f[3 * j], f[3 * j + 1], f[3 * j + 2]))
    }

    /// The normalized indirect irradiance `xi_p sum_i (...)` (PG07 eq. 12).
    #[must_use]
    pub fn indirect(&self) -> Vec3 {
        let f = self.floats();
        Vec3::new(f[27], f[28], f[29])
    }

    /// The sun's visibility `O_p . u` (`proxygi_core::sun::Sun::visibility`).
    #[must_use]
    pub fn sun_visibility(&self) -> f32 {
        self.floats()[30]
    }
}
