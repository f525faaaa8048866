// Bind group 0 of every accumulation pass: the technique's parameters, the lighting, the
// shading tables, the proxy list and what each proxy re-radiates. The Rust side is
// `gpu_data.rs` (`GpuParams`, `GpuLighting`, `GpuProxy`, `GpuProxyIrradiance`) and
// `shading_inputs.rs`; the layout test (`layout_check.rs`) compares them.

struct Params {
    // World to clip space of the receivers being accumulated into (the receiver buffer, or
    // the display in `Upsample::Full`).
    clip_from_world: mat4x4<f32>,
    // Expansion factors of the spheres of influence (PG07 section 4.1).
    eta_shadow: f32,
    eta_indirect: f32,
    // HYB squarings of the SH exponential.
    exp_squarings: u32,
    // Number of proxies in `proxies`.
    proxy_count: u32,
    // 1: apply the accumulated shadows to the direct term.
    shadows: u32,
    // The replacement rules (`proxygi_core::RuleSet::gpu_index`): RULES_OFF, RULES_PAPER or
    // RULES_RECEIVER_AWARE (proxy_terms.wgsl).
    rules: u32,
    // The overlap normalization of the indirect light: 0 PG07 eq. 12 (solid angles), 1 its
    // projected form (`proxygi_core::indirect::Normalization`; the indirect operator is the
    // pipeline constant INDIRECT_OPERATOR).
    normalization: u32,
    // 0 bilateral (eq. 11), 1 bilinear.
    upsample: u32,
    // Display pixels by which receiver texel centres sit from (i + 1/2) scale along each
    // axis (`ReceiverTargets::sample_offset`: 0 when rasterized, -1/2 when reduced at even
    // scales).
    sample_offset: f32,
    // Display pixels per accumulation texel per axis.
    scale: u32,
    // eps of eq. 11's depth weight, as a fraction of the target's depth z_p.
    depth_epsilon: f32,
    // Sum of unnormalized weights below which a display pixel takes the fallback.
    fallback_threshold: f32,
    // Number of clusters in `far_clusters` (0 without the far field).
    far_cluster_count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

struct Lighting {
    // Radiance L, order 4: rgb per coefficient.
    sh: array<vec4<f32>, 16>,
    // Irradiance Lhat = L conv g_cos, order 3: rgb per coefficient.
    irradiance: array<vec4<f32>, 9>,
    // Transfer T_ij = sum_k Gamma_ijk L_k of the sky without the sun, i < 16, j < 9, at
    // [9 i + j] (see shade.wgsl).
    transfer: array<vec4<f32>, 144>,
    // The sun split off the sky (`proxygi_core::sun`, docs/method.md section 5.1), all zero
    // without one. xyz: its unit direction.
    sun_direction: vec4<f32>,
    // rgb: its irradiance E.
    sun_irradiance: vec4<f32>,
    // Its normalized order-4 shape u, four coefficients per vec4.
    sun_shape: array<vec4<f32>, 4>,
    // The ground's reflected light (`proxygi_core::ground`, docs/method.md section 6.7), all
    // zero without it. rgb: its radiance g times pi / 2.
    ground_radiance: vec4<f32>,
    // xyz: the ground's unit normal m; w: its offset (m . x = w on it).
    ground_normal: vec4<f32>,
    // The sky the direct term's product shades (`Lighting::sky_sh`), order 4, rgb per
    // coefficient: what the far field's proxies hide (shade.wgsl's `far_field`).
    sky: array<vec4<f32>, 16>,
}

struct Proxy {
    // Centre xyz, radius w.
    center_radius: vec4<f32>,
    // Albedo rgb, w unused.
    albedo: vec4<f32>,
}

// The order-3 irradiance one proxy re-radiates under BOUNCE_SHADOWED (proxy_terms.wgsl):
// rgb per coefficient.
struct ProxyIrradiance {
    l: array<vec4<f32>, 9>,
}

// One object's proxies as one far emitter, or a node of several objects
// (`proxygi_core::far_field::FarCluster`, docs/method.md 6.8).
struct FarCluster {
    // xyz: the centre C; w: `skip` as a float, the index of the cluster after this one and
    // those it stands for (`proxygi_core::far_field::far_tree`).
    center: vec4<f32>,
    // The four levels' reaches t_k, ascending: beyond t_k the terms within t_k are far.
    reach: vec4<f32>,
    // Level k at [4 k, 4 k + 4): xyz its emission S_k = sum_i rho_i r_i^2 a_l Lhat_i
    // (cumulative; rgb per coefficient, order 2), w of the first its hidden area
    // A_k = sum pi r_i^2 (cumulative). Packed: every load in `far_field`'s loop is a gather
    // on lavapipe.
    levels: array<vec4<f32>, 16>,
}

// The indirect operator, fixed per pipeline (a pipeline-overridable constant, so drivers drop
// the other operators' code): 0 off, 1 point (eq. 13), 2 averaged (eq. 14-15, the paper's
// fit), 3 exact (eq. 16-17).
override INDIRECT_OPERATOR: u32 = 2u;

const OPERATOR_OFF: u32 = 0u;
const OPERATOR_POINT: u32 = 1u;
const OPERATOR_AVERAGED: u32 = 2u;
const OPERATOR_EXACT: u32 = 3u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<uniform> lighting: Lighting;
@group(0) @binding(2) var<storage, read> shading_tables: ShadingTables;
@group(0) @binding(3) var<storage, read> proxies: array<Proxy>;
// Written only under BOUNCE_SHADOWED, in the proxies' order.
@group(0) @binding(4) var<storage, read> proxy_irradiance: array<ProxyIrradiance>;
// The exact lighting transfer's table (`lit_cosine_table.rs`), sampled under TRANSFER_EXACT.
@group(0) @binding(5) var lit_cosine: texture_cube_array<f32>;
@group(0) @binding(6) var lit_cosine_sampler: sampler;
// The objects' far field, `params.far_cluster_count` of them in a tree (`far_field` in
// shade.wgsl).
@group(0) @binding(7) var<storage, read> far_clusters: array<FarCluster>;

// The direct term's lighting transfer, fixed per pipeline: 0 PG07's product H(N) * L, 1 the
// exact order-4 projection of L(s) max(0, N.s) (`exitance_at` in shade.wgsl).
override TRANSFER: u32 = 0u;
const TRANSFER_EXACT: u32 = 1u;

// The full-screen triangle of the per-pixel passes.
@vertex
fn fullscreen_vs(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// Whether a receiver texel (`normal_depth`: normal, eye-space depth z_p) holds a receiver:
// every rasterized receiver lies beyond the near plane (z_p >= near > 0, `FrameView`), and
// the receiver passes clear their targets to 0.
fn is_receiver(normal_depth: vec4<f32>) -> bool {
    return normal_depth.w > 0.0;
}
