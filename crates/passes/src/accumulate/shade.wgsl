// Per-receiver shading after accumulation: the HYB SH exponential (PG07 eq. 4, SHEXP),
// the shadowed direct term O_p . Ltilde(N) (PG07 eq. 10) and the overlap normalization
// xi_p (PG07 eq. 12). Ports of `proxygi_core::exp::exp_hyb16` and of the tail of
// `proxygi_core::shader::shade_point`, step by step. Needs `sh_square16` / `sh_mul16` (the
// generated products of `proxygi_core`), `sh.wgsl`, `tables.wgsl` and `proxy_terms.wgsl`.

// XI_MIN_OMEGA of `proxygi_core::indirect`: below it there is no indirect light to normalize.
const XI_MIN_OMEGA: f32 = 1e-12;
// MAX_GROUND_SHADOW of `proxygi_core::ground`: the most of the ground's light one proxy hides.
const MAX_GROUND_SHADOW: f32 = 0.99;

// HYB exponential, `exp_hyb16`'s steps 1-7 with k = params.exp_squarings.
fn exp_hyb16(f: array<f32, 16>) -> array<f32, 16> {
    let k = params.exp_squarings;
    let dc = f[0] * INV_SQRT_4PI;
    let norm2 = f[1] * f[1] + f[2] * f[2] + f[3] * f[3] + f[4] * f[4] + f[5] * f[5] + f[6] * f[6] + f[7] * f[7]
        + f[8] * f[8] + f[9] * f[9] + f[10] * f[10] + f[11] * f[11] + f[12] * f[12] + f[13] * f[13]
        + f[14] * f[14] + f[15] * f[15];
    let s = ldexp(1.0, -i32(k));
    let ab = lut_sample_ol(sqrt(norm2) * s);
    var g = scale16(ab.y * s, f);
    g[0] = ab.x * SQRT_4PI;
    for (var j = 0u; j < k; j++) {
        g = sh_square16(g);
    }
    return scale16(exp(dc), g);
}

// The order-4 SH vector of the constant 1.
fn sh_one16() -> array<f32, 16> {
    var one: array<f32, 16>;
    one[0] = SQRT_4PI;
    return one;
}

// Threads per workgroup of the compute passes that shade (`load_transfer` strides by it).
const SHADE_GROUP: u32 = 64u;

// The lighting's transfer T (`Lighting::transfer`), copied into workgroup memory by
// `load_transfer`; `exitance` reads it from here. On lavapipe a uniform-buffer load
// is a per-lane gather (llvmpipe scalarises uniform loads only in compute shaders outside
// control flow), and the 144 loads of T made the direct term cost ten times its
// arithmetic; a workgroup-memory load outside control flow is one scalar broadcast. Measured
// at 1024^2, lavapipe: 300 ms from a uniform buffer in a fragment shader, 140 ms in a compute
// shader, 60 ms from workgroup memory. On GPUs all three are broadcasts.
var<workgroup> transfer: array<vec4<f32>, 144>;

// The sun's shape u (`Lighting::sun_shape`), copied beside `transfer` by `load_transfer`.
var<workgroup> sun_shape: array<vec4<f32>, 4>;

// Copies T and the sun's shape into workgroup memory. Call it first in a compute entry point
// of SHADE_GROUP threads (it holds a workgroup barrier, so in uniform control flow), and call
// `exitance` outside any branch or loop: inside one, lavapipe
// gathers again.
fn load_transfer(local_index: u32) {
    for (var k = local_index; k < 144u; k += SHADE_GROUP) {
        transfer[k] = lighting.transfer[k];
    }
    if local_index < 4u {
        sun_shape[local_index] = lighting.sun_shape[local_index];
    }
    workgroupBarrier();
}

// What a receiver's direct term needs of its occlusion vector O_p, linear in O_p: the sky's
// exitance e_j = sum_i O_i T_ij and the sun's visibility O_p . u (docs/method.md 5.1).
struct Exitance {
    sky: array<vec3<f32>, 9>,
    sun: f32,
}

// The occlusion-weighted transfer e_j = sum_i O_i T_ij (j < 9, rgb; PG07 eq. 10): with the
// lighting's transfer T_ij = sum_k Gamma_ijk L_k (16 x 9 rgb, `GpuLighting::transfer`, built
// once per lighting change) and the clamped cosine H(N) = rot(g_cos, N), which has bands 0-2
// only (its band 3 vanishes), O . Ltilde(N) = O . (H * L) = sum_j e_j H_j(N)
// (`direct_from_exitance`); and the sun's visibility O . u (`proxygi_core::sun::Sun`). Both
// are linear in O, so the resolve interpolates them in place of O (`coarse_sample.wgsl`).
// `o` is the occlusion as shaded (`shaded_occlusion`: 1 with shadows off). Needs
// `load_transfer` first. Written out with constant indices: lavapipe is slow at indexing
// local arrays with a variable.
fn exitance(o: array<f32, 16>) -> Exitance {
    let o0 = o[0];
    let sun = o0 * sun_shape[0].x + o[1] * sun_shape[0].y + o[2] * sun_shape[0].z + o[3] * sun_shape[0].w + o[4] * sun_shape[1].x + o[5] * sun_shape[1].y
        + o[6] * sun_shape[1].z + o[7] * sun_shape[1].w + o[8] * sun_shape[2].x + o[9] * sun_shape[2].y + o[10] * sun_shape[2].z + o[11] * sun_shape[2].w
        + o[12] * sun_shape[3].x + o[13] * sun_shape[3].y + o[14] * sun_shape[3].z + o[15] * sun_shape[3].w;
    let sky = array<vec3<f32>, 9>(
        o0 * transfer[0].xyz + o[1] * transfer[9].xyz + o[2] * transfer[18].xyz + o[3] * transfer[27].xyz + o[4] * transfer[36].xyz + o[5] * transfer[45].xyz + o[6] * transfer[54].xyz + o[7] * transfer[63].xyz + o[8] * transfer[72].xyz + o[9] * transfer[81].xyz + o[10] * transfer[90].xyz + o[11] * transfer[99].xyz + o[12] * transfer[108].xyz + o[13] * transfer[117].xyz + o[14] * transfer[126].xyz + o[15] * transfer[135].xyz,
        o0 * transfer[1].xyz + o[1] * transfer[10].xyz + o[2] * transfer[19].xyz + o[3] * transfer[28].xyz + o[4] * transfer[37].xyz + o[5] * transfer[46].xyz + o[6] * transfer[55].xyz + o[7] * transfer[64].xyz + o[8] * transfer[73].xyz + o[9] * transfer[82].xyz + o[10] * transfer[91].xyz + o[11] * transfer[100].xyz + o[12] * transfer[109].xyz + o[13] * transfer[118].xyz + o[14] * transfer[127].xyz + o[15] * transfer[136].xyz,
        o0 * transfer[2].xyz + o[1] * transfer[11].xyz + o[2] * transfer[20].xyz + o[3] * transfer[29].xyz + o[4] * transfer[38].xyz + o[5] * transfer[47].xyz + o[6] * transfer[56].xyz + o[7] * transfer[65].xyz + o[8] * transfer[74].xyz + o[9] * transfer[83].xyz + o[10] * transfer[92].xyz + o[11] * transfer[101].xyz + o[12] * transfer[110].xyz + o[13] * transfer[119].xyz + o[14] * transfer[128].xyz + o[15] * transfer[137].xyz,
        o0 * transfer[3].xyz + o[1] * transfer[12].xyz + o[2] * transfer[21].xyz + o[3] * transfer[30].xyz + o[4] * transfer[39].xyz + o[5] * transfer[48].xyz + o[6] * transfer[57].xyz + o[7] * transfer[66].xyz + o[8] * transfer[75].xyz + o[9] * transfer[84].xyz + o[10] * transfer[93].xyz + o[11] * transfer[102].xyz + o[12] * transfer[111].xyz + o[13] * transfer[120].xyz + o[14] * transfer[129].xyz + o[15] * transfer[138].xyz,
        o0 * transfer[4].xyz + o[1] * transfer[13].xyz + o[2] * transfer[22].xyz + o[3] * transfer[31].xyz + o[4] * transfer[40].xyz + o[5] * transfer[49].xyz + o[6] * transfer[58].xyz + o[7] * transfer[67].xyz + o[8] * transfer[76].xyz + o[9] * transfer[85].xyz + o[10] * transfer[94].xyz + o[11] * transfer[103].xyz + o[12] * transfer[112].xyz + o[13] * transfer[121].xyz + o[14] * transfer[130].xyz + o[15] * transfer[139].xyz,
        o0 * transfer[5].xyz + o[1] * transfer[14].xyz + o[2] * transfer[23].xyz + o[3] * transfer[32].xyz + o[4] * transfer[41].xyz + o[5] * transfer[50].xyz + o[6] * transfer[59].xyz + o[7] * transfer[68].xyz + o[8] * transfer[77].xyz + o[9] * transfer[86].xyz + o[10] * transfer[95].xyz + o[11] * transfer[104].xyz + o[12] * transfer[113].xyz + o[13] * transfer[122].xyz + o[14] * transfer[131].xyz + o[15] * transfer[140].xyz,
        o0 * transfer[6].xyz + o[1] * transfer[15].xyz + o[2] * transfer[24].xyz + o[3] * transfer[33].xyz + o[4] * transfer[42].xyz + o[5] * transfer[51].xyz + o[6] * transfer[60].xyz + o[7] * transfer[69].xyz + o[8] * transfer[78].xyz + o[9] * transfer[87].xyz + o[10] * transfer[96].xyz + o[11] * transfer[105].xyz + o[12] * transfer[114].xyz + o[13] * transfer[123].xyz + o[14] * transfer[132].xyz + o[15] * transfer[141].xyz,
        o0 * transfer[7].xyz + o[1] * transfer[16].xyz + o[2] * transfer[25].xyz + o[3] * transfer[34].xyz + o[4] * transfer[43].xyz + o[5] * transfer[52].xyz + o[6] * transfer[61].xyz + o[7] * transfer[70].xyz + o[8] * transfer[79].xyz + o[9] * transfer[88].xyz + o[10] * transfer[97].xyz + o[11] * transfer[106].xyz + o[12] * transfer[115].xyz + o[13] * transfer[124].xyz + o[14] * transfer[133].xyz + o[15] * transfer[142].xyz,
        o0 * transfer[8].xyz + o[1] * transfer[17].xyz + o[2] * transfer[26].xyz + o[3] * transfer[35].xyz + o[4] * transfer[44].xyz + o[5] * transfer[53].xyz + o[6] * transfer[62].xyz + o[7] * transfer[71].xyz + o[8] * transfer[80].xyz + o[9] * transfer[89].xyz + o[10] * transfer[98].xyz + o[11] * transfer[107].xyz + o[12] * transfer[116].xyz + o[13] * transfer[125].xyz + o[14] * transfer[134].xyz + o[15] * transfer[143].xyz,
    );
    return Exitance(sky, sun);
}

// The occlusion the direct term shades with: O, or 1 with shadows off (arithmetically).
fn shaded_occlusion(occlusion: array<f32, 16>) -> array<f32, 16> {
    let s = select(0.0, 1.0, params.shadows != 0u);
    var o = scale16(s, occlusion);
    o[0] += (1.0 - s) * SQRT_4PI;
    return o;
}

// Cube `cube` of the exact transfer's table at normal n (`lit_cosine_table.rs`).
fn lit_cosine_at(n: vec3<f32>, cube: i32) -> vec4<f32> {
    return textureSampleLevel(lit_cosine, lit_cosine_sampler, n, cube, 0.0);
}

// O . Ltilde_sky(n), the sky's direct term with the exact transfer tabulated at n: per
// channel four vec4 dot products (cube 4 c + q holds coefficients 4q..4q+3 of channel c).
fn exact_sky_direct(o: array<f32, 16>, n: vec3<f32>) -> vec3<f32> {
    let q0 = vec4<f32>(o[0], o[1], o[2], o[3]);
    let q1 = vec4<f32>(o[4], o[5], o[6], o[7]);
    let q2 = vec4<f32>(o[8], o[9], o[10], o[11]);
    let q3 = vec4<f32>(o[12], o[13], o[14], o[15]);
    let r = dot(q0, lit_cosine_at(n, 0)) + dot(q1, lit_cosine_at(n, 1)) + dot(q2, lit_cosine_at(n, 2))
        + dot(q3, lit_cosine_at(n, 3));
    let g = dot(q0, lit_cosine_at(n, 4)) + dot(q1, lit_cosine_at(n, 5)) + dot(q2, lit_cosine_at(n, 6))
        + dot(q3, lit_cosine_at(n, 7));
    let b = dot(q0, lit_cosine_at(n, 8)) + dot(q1, lit_cosine_at(n, 9)) + dot(q2, lit_cosine_at(n, 10))
        + dot(q3, lit_cosine_at(n, 11));
    return vec3<f32>(r, g, b);
}

// The exitance of a receiver of normal n (docs/method.md section 5.2): `exitance`, and under
// TRANSFER_EXACT with its sky part made exact at n. The residual r = O . Ltilde_sky(n) -
// e . H(n) of PG07's product is added along H(n), e_j += r H_j(n) / |H(n)|^2, so that
// e . H(n) is the exact value, and at a display normal N beside n (the resolve's bilateral
// taps) the correction is r H(n) . H(N) / |H|^2, fading as N turns away. e stays linear in O.
fn exitance_at(occlusion: array<f32, 16>, n: vec3<f32>) -> Exitance {
    let o = shaded_occlusion(occlusion);
    var x = exitance(o);
    if TRANSFER == TRANSFER_EXACT {
        let h = clamped_cosine9(n);
        let product = h[0] * x.sky[0] + h[1] * x.sky[1] + h[2] * x.sky[2] + h[3] * x.sky[3] + h[4] * x.sky[4]
            + h[5] * x.sky[5] + h[6] * x.sky[6] + h[7] * x.sky[7] + h[8] * x.sky[8];
        let norm2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2] + h[3] * h[3] + h[4] * h[4] + h[5] * h[5]
            + h[6] * h[6] + h[7] * h[7] + h[8] * h[8];
        let r = (exact_sky_direct(o, n) - product) / norm2;
        x.sky[0] += h[0] * r;
        x.sky[1] += h[1] * r;
        x.sky[2] += h[2] * r;
        x.sky[3] += h[3] * r;
        x.sky[4] += h[4] * r;
        x.sky[5] += h[5] * r;
        x.sky[6] += h[6] * r;
        x.sky[7] += h[7] * r;
        x.sky[8] += h[8] * r;
    }
    return x;
}

// The sun's direction and irradiance, read from the lighting once per invocation (outside
// the resolve's loop over its pixels: inside it, lavapipe gathers uniform loads).
struct SunLight {
    direction: vec3<f32>,
    irradiance: vec3<f32>,
}

fn sun_light() -> SunLight {
    return SunLight(lighting.sun_direction.xyz, lighting.sun_irradiance.xyz);
}

// Direct irradiance from an exitance (`exitance`) at normal n: the sky's e . H(N), 27
// multiply-adds, plus the sun's E max(0, N.d) clamp(O . u, 0, 1)
// (`proxygi_core::sun::Sun::irradiance_at`: the order-4 visibility rings below 0 in shadows).
fn direct_from_exitance(e: Exitance, n: vec3<f32>, sun: SunLight) -> vec3<f32> {
    let h = clamped_cosine9(n);
    let sky = h[0] * e.sky[0] + h[1] * e.sky[1] + h[2] * e.sky[2] + h[3] * e.sky[3] + h[4] * e.sky[4]
        + h[5] * e.sky[5] + h[6] * e.sky[6] + h[7] * e.sky[7] + h[8] * e.sky[8];
    return sky + sun.irradiance * (max(dot(n, sun.direction), 0.0) * clamp(e.sun, 0.0, 1.0));
}

// The clamped cosine's integral over the sphere, 1 . H(N) = pi.
const COSINE_INTEGRAL: f32 = 3.141592653589793;

// The overlap normalization at a receiver of normal n, clamped to [0, 1] and 1 without
// proxies: xi_p = (1 - O_p)_0 / (omega_p / sqrt(4 pi)) (PG07 eq. 12,
// `proxygi_core::indirect::xi`), or (pi - O_p . H(N)) / omega_p with omega_p the summed
// projected solid angles (`xi_projected`). `outside`: the (projected) solid angles of the
// proxies that give indirect light outside their shadow sphere of influence, which O_p does
// not hold; they join the union as they are (`shade_point`'s `outside`).
fn overlap_xi(occlusion: array<f32, 16>, n: vec3<f32>, omega_sum: f32, outside: f32) -> f32 {
    if omega_sum < XI_MIN_OMEGA {
        return 1.0;
    }
    if params.normalization == NORMALIZATION_PROJECTED {
        let h = clamped_cosine9(n);
        let unoccluded = occlusion[0] * h[0] + occlusion[1] * h[1] + occlusion[2] * h[2] + occlusion[3] * h[3]
            + occlusion[4] * h[4] + occlusion[5] * h[5] + occlusion[6] * h[6] + occlusion[7] * h[7]
            + occlusion[8] * h[8];
        return clamp((COSINE_INTEGRAL - (unoccluded - outside)) / omega_sum, 0.0, 1.0);
    }
    return clamp((SQRT_4PI - (occlusion[0] - outside / SQRT_4PI)) * SQRT_4PI / omega_sum, 0.0, 1.0);
}

// Everything shaded at one receiver from the whole proxy list.
struct Shade {
    direct: vec3<f32>,
    indirect: vec3<f32>,
}

// The running sums of `shade_point` over the proxies added so far.
struct ShadeSums {
    log_sum: array<f32, 16>,
    shadowing: bool,
    indirect_sum: vec3<f32>,
    omega_sum: f32,
    // The part of omega_sum from proxies outside their shadow sphere of influence.
    outside: f32,
    // The summed `ground_shadow_log` of the proxies whose indirect sphere of influence holds p.
    ground_log: f32,
}

fn no_proxies() -> ShadeSums {
    return ShadeSums(array<f32, 16>(), false, vec3<f32>(0.0), 0.0, 0.0, 0.0);
}

// `sums` plus `proxy`'s rotated log visibility at receiver p with normal n on object `object`
// (PG07 eq. 4, 8) where p lies in its shadow sphere of influence and the rules keep it (`c`
// from `proxy_constants`, loaded before the loop).
fn add_shadow(sums: ShadeSums, p: vec3<f32>, n: vec3<f32>, object: f32, proxy: Proxy, c: ProxyConstants) -> ShadeSums {
    let in_shadow = in_sphere_of_influence(p, proxy.center_radius, c.eta_shadow);
    let view = proxy_view_with(p, n, proxy.center_radius, c.rules, same_object(object, proxy.albedo.w));
    var out = sums;
    if in_shadow && view.valid {
        out.log_sum = add16(out.log_sum, shadow_log_with(view, c.log_visibility));
        out.shadowing = true;
    }
    return out;
}

// `sums` plus proxy `index`'s indirect term and omega_i at p (PG07 eq. 12-17) where p lies in
// its indirect sphere of influence and the rules keep it.
fn add_indirect(sums: ShadeSums, p: vec3<f32>, n: vec3<f32>, object: f32, index: u32, c: ProxyConstants) -> ShadeSums {
    let proxy = proxies[index];
    let in_indirect = in_sphere_of_influence(p, proxy.center_radius, c.eta_indirect);
    let in_shadow = c.log_needed && in_sphere_of_influence(p, proxy.center_radius, c.eta_shadow);
    let view = proxy_view_with(p, n, proxy.center_radius, c.rules, same_object(object, proxy.albedo.w));
    var out = sums;
    out.ground_log += select(0.0, ground_shadow_log(p, n, proxy.center_radius), in_indirect);
    if in_indirect && view.valid {
        let term = indirect_term_with(view, n, proxy.albedo.xyz, index, c);
        out.omega_sum += term.w;
        out.outside += select(term.w, 0.0, in_shadow);
        out.indirect_sum += term.xyz;
    }
    return out;
}

// `sums` plus proxy `index`'s terms at receiver p with normal n: its rotated log visibility where p
// lies in its shadow sphere of influence, its indirect term where p lies in its indirect one
// (`c` from `proxy_constants`, loaded before the loop).
fn add_proxy(sums: ShadeSums, p: vec3<f32>, n: vec3<f32>, object: f32, index: u32, c: ProxyConstants) -> ShadeSums {
    let proxy = proxies[index];
    let in_shadow = c.log_needed && in_sphere_of_influence(p, proxy.center_radius, c.eta_shadow);
    let in_indirect = c.indirect_on && in_sphere_of_influence(p, proxy.center_radius, c.eta_indirect);
    if !(in_shadow || in_indirect) {
        return sums;
    }
    var out = sums;
    out.ground_log += select(0.0, ground_shadow_log(p, n, proxy.center_radius), in_indirect);
    let view = proxy_view_with(p, n, proxy.center_radius, c.rules, same_object(object, proxy.albedo.w));
    if !view.valid {
        return out;
    }
    if in_shadow {
        out.log_sum = add16(out.log_sum, shadow_log_with(view, c.log_visibility));
        out.shadowing = true;
    }
    if in_indirect {
        let term = indirect_term_with(view, n, proxy.albedo.xyz, index, c);
        out.omega_sum += term.w;
        out.outside += select(term.w, 0.0, in_shadow);
        out.indirect_sum += term.xyz;
    }
    return out;
}

// O_p = exp*(sum of logs) from the sums (PG07 eq. 4, HYB); the exact 1 vector without
// shadowing proxies, as `shade_point`.
fn sums_occlusion(sums: ShadeSums) -> array<f32, 16> {
    var occlusion = sh_one16();
    if sums.shadowing {
        occlusion = exp_hyb16(sums.log_sum);
    }
    return occlusion;
}

// The ground's light at normal n, g pi (1 - n.m) / 2 (`GroundLight::irradiance_at`; zero on
// the ground itself and without a ground), dimmed by exp(shadow_log), the summed
// `ground_shadow_log` of the proxies.
fn ground_irradiance(n: vec3<f32>, shadow_log: f32) -> vec3<f32> {
    return lighting.ground_radiance.xyz * (1.0 - dot(n, lighting.ground_normal.xyz)) * exp(shadow_log);
}

// `GroundLight::shadow_log`: ln(1 - F), F = r^2 / (|c - q|^2 + h^2) cos(beta), the share of a
// uniform sky's irradiance that the sphere `sphere` (xyz centre, w radius) hides at the ground
// point q a receiver at p (height h) with normal n looks at along n - m (docs/method.md 6.7).
fn ground_shadow_log(p: vec3<f32>, n: vec3<f32>, sphere: vec4<f32>) -> f32 {
    let m = lighting.ground_normal.xyz;
    let height = max(dot(m, p) - lighting.ground_normal.w, 0.0);
    let along = n - m;
    let length_along = length(along);
    let dir = select(-m, along / max(length_along, 1e-20), length_along > 1e-6);
    let q = p + dir * (height / max(-dot(dir, m), 1e-3));
    let v = sphere.xyz - q;
    let d2 = max(dot(v, v), 1e-12);
    let f = sphere.w * sphere.w / (d2 + height * height) * max(dot(v, m) / sqrt(d2), 0.0);
    return log(1.0 - min(f, MAX_GROUND_SHADOW));
}

// What the far field adds at a receiver (`proxygi_core::far_field::FarField`): indirect
// light, and the exitance increments of the sky the far proxies hide.
struct FarField {
    light: vec3<f32>,
    shadow: array<vec3<f32>, 9>,
}

// The far field at receiver p with normal n (`proxygi_core::far_field::far_field`, same order
// of operations): over the clusters' tree, at the last level whose reach p lies beyond,
// S_k(d) H3(N . d) / D^2 of light and -A_k L_sky(d) y(d) / D^2 of exitance. The sums over
// coefficients are written out: on lavapipe a local array indexed by a loop counter lives
// in memory (the first version, with loops, cost the raster path's coarse shading 25 ms at
// 256^2 receivers and three objects), with constant indices in registers. Each vec4 loaded
// in the loop is a per-lane gather there, uniform index or not, about 12 ns per
// evaluation: six per cluster (centre, reaches, the level's four), against twelve with an
// order-3 emission (the raster path's far field on the 15-mannequin crowd, 65536
// receivers: 95 ms against 137 ms).
fn far_field(p: vec3<f32>, n: vec3<f32>) -> FarField {
    var light = vec3<f32>(0.0);
    var shadow = array<vec3<f32>, 9>();
    // The sky, loaded once outside the loop (lavapipe gathers uniform loads inside loops).
    let sky = lighting.sky;
    let count = params.far_cluster_count;
    // Depth first through the tree: beyond a cluster, use it and skip what it stands for;
    // inside, go on to the next (a node's first half).
    for (var i = 0u; i < count;) {
        let center = far_clusters[i].center;
        let offset = center.xyz - p;
        let d2 = dot(offset, offset);
        let t = far_clusters[i].reach;
        if d2 < t.x * t.x {
            i += 1u;
            continue;
        }
        let k = select(select(select(0u, 1u, d2 >= t.y * t.y), 2u, d2 >= t.z * t.z), 3u, d2 >= t.w * t.w);
        let dir = offset / sqrt(d2);
        let y = sh16(dir);
        let level0 = far_clusters[i].levels[4u * k];
        let s = level0.xyz * y[0] + far_clusters[i].levels[4u * k + 1u].xyz * y[1]
            + far_clusters[i].levels[4u * k + 2u].xyz * y[2] + far_clusters[i].levels[4u * k + 3u].xyz * y[3];
        let behind = sky[0].xyz * y[0] + sky[1].xyz * y[1] + sky[2].xyz * y[2] + sky[3].xyz * y[3]
            + sky[4].xyz * y[4] + sky[5].xyz * y[5] + sky[6].xyz * y[6] + sky[7].xyz * y[7]
            + sky[8].xyz * y[8] + sky[9].xyz * y[9] + sky[10].xyz * y[10] + sky[11].xyz * y[11]
            + sky[12].xyz * y[12] + sky[13].xyz * y[13] + sky[14].xyz * y[14] + sky[15].xyz * y[15];
        let c = dot(n, dir);
        let h = 0.25 + 0.5 * c + 0.3125 * (1.5 * c * c - 0.5);
        light += s * (h / d2);
        let hidden = behind * (-level0.w / d2);
        shadow[0] += hidden * y[0];
        shadow[1] += hidden * y[1];
        shadow[2] += hidden * y[2];
        shadow[3] += hidden * y[3];
        shadow[4] += hidden * y[4];
        shadow[5] += hidden * y[5];
        shadow[6] += hidden * y[6];
        shadow[7] += hidden * y[7];
        shadow[8] += hidden * y[8];
        i = u32(center.w);
    }
    return FarField(light, shadow);
}

// `e` with the sky the far proxies hide (none with shadows off: the clusters carry no area
// then, `proxygi_core::far_field::clusters_for`).
fn with_far_shadow(e: Exitance, far: FarField) -> Exitance {
    var out = e;
    out.sky[0] += far.shadow[0];
    out.sky[1] += far.shadow[1];
    out.sky[2] += far.shadow[2];
    out.sky[3] += far.shadow[3];
    out.sky[4] += far.shadow[4];
    out.sky[5] += far.shadow[5];
    out.sky[6] += far.shadow[6];
    out.sky[7] += far.shadow[7];
    out.sky[8] += far.shadow[8];
    return out;
}

// The normalized indirect term at receiver p with normal n: xi_p sum_i (...) (eq. 12), the
// ground's light and the far field's (none without indirect light: the clusters carry no
// emission then).
fn indirect_light(sums: ShadeSums, xi: f32, n: vec3<f32>, far: FarField) -> vec3<f32> {
    return sums.indirect_sum * xi + ground_irradiance(n, sums.ground_log) + far.light;
}

// The shade from the sums: O_p (`sums_occlusion`), the direct term and the normalized
// indirect term with the ground's light and the far field. Calls `exitance_at`, so
// outside any branch or loop (shade.wgsl's `load_transfer`).
fn finish_shade(sums: ShadeSums, p: vec3<f32>, n: vec3<f32>) -> Shade {
    let occlusion = sums_occlusion(sums);
    let xi = overlap_xi(occlusion, n, sums.omega_sum, sums.outside);
    let far = far_field(p, n);
    let e = with_far_shadow(exitance_at(occlusion, n), far);
    return Shade(direct_from_exitance(e, n, sun_light()), indirect_light(sums, xi, n, far));
}

// `shade_point` from scratch, looping over every proxy (the vertex baseline; the reshade
// fallback loops over the proxies it culled per workgroup).
fn shade_from_scratch(p: vec3<f32>, n: vec3<f32>, object: f32) -> Shade {
    let c = proxy_constants();
    var sums = no_proxies();
    for (var i = 0u; i < params.proxy_count; i++) {
        sums = add_proxy(sums, p, n, object, i, c);
    }
    return finish_shade(sums, p, n);
}
