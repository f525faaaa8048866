// What one proxy adds at one receiver: the coverage oracle (PG07 section 4.1), SHEXP's
// replacement rules, the rotated log-visibility vector (PG07 eq. 4 and 8) and the indirect
// term `rho_i/pi I_i . H(N)` with `omega_i` (PG07 eq. 12-17).
//
// A step-by-step port of `proxygi_core::shader::shade_point`'s per-proxy loop body (and of
// `proxygi_core::rules::apply_rules`, `proxygi_core::indirect`'s f32 helpers): same oracle,
// same rules, same tables, same order of operations.

// The per-dispatch inputs of the per-proxy terms, loaded once by `proxy_constants` before a
// loop over proxies and passed to the `_with` functions: on lavapipe a uniform-buffer load
// inside a loop is a per-lane gather on every iteration (llvmpipe scalarises uniform loads
// only outside control flow), and the nine irradiance coefficients alone were nine gathers
// per (receiver, proxy) pair, the two tables' descriptors eight more. On GPUs this is merely loop-invariant code motion.
struct ProxyConstants {
    // Expansion factors of the spheres of influence (PG07 section 4.1).
    eta_shadow: f32,
    eta_indirect: f32,
    // The log visibility is accumulated: for the shadows, or for xi_p (PG07 eq. 12) when the
    // indirect term is on (as `shade_point`).
    log_needed: bool,
    indirect_on: bool,
    // The rule set (RULES_*).
    rules: u32,
    // omega_i is the projected solid angle V_i . H(N) (`Normalization::Projected`).
    projected: bool,
    // Irradiance Lhat = L conv g_cos (`Lighting::irradiance`).
    irradiance: array<vec4<f32>, 9>,
    // Where the log-visibility and visibility tables lie in `shading_tables.data`.
    log_visibility: LutDesc,
    visibility: LutDesc,
}

fn proxy_constants() -> ProxyConstants {
    let indirect_on = INDIRECT_OPERATOR != OPERATOR_OFF;
    return ProxyConstants(
        params.eta_shadow,
        params.eta_indirect,
        params.shadows != 0u || indirect_on,
        indirect_on,
        params.rules,
        params.normalization == NORMALIZATION_PROJECTED,
        lighting.irradiance,
        shading_tables.log_visibility,
        shading_tables.visibility,
    );
}

// Order-3 clamped-cosine ZH g_l: [sqrt(pi)/2, sqrt(pi/3), sqrt(5 pi)/8].
const COSINE_ZH: vec3<f32> = vec3<f32>(0.886226925452758, 1.0233267079464885, 0.49541591220075166);
// sqrt(4 pi/(2l+1)) g_l for l = 0, 1, 2: pi, 2 pi/3, pi/4.
const COSINE_ROTATED: vec3<f32> = vec3<f32>(3.141592653589793, 2.0943951023931953, 0.7853981633974483);
const INV_PI: f32 = 0.3183098861837907;

// The sphere a proxy is shaded with at one receiver, after the replacement rules.
struct ProxyView {
    // Unit direction from the receiver to the (replaced) centre; N when they coincide.
    dir: vec3<f32>,
    // sin(theta) = min(r/d, 1).
    alpha: f32,
    // False when the rules drop the proxy.
    valid: bool,
}

// `proxygi_core::rules::BELOW_PLANE_TOLERANCE` (`layout_check::wgsl_constants_match_core`).
const BELOW_PLANE_TOLERANCE: f32 = 1e-4;

// SHEXP's replacement rules (`proxygi_core::rules`): a proxy below the tangent plane, or one
// containing p at or below its centre, is dropped; one straddling the plane is replaced by
// the sphere from the plane to its top. Returns (centre, radius) with radius < 0 if dropped.
fn apply_rules(p: vec3<f32>, n: vec3<f32>, c: vec3<f32>, r: f32) -> vec4<f32> {
    let offset = c - p;
    let h = dot(offset, n);
    if h <= -r * (1.0 - BELOW_PLANE_TOLERANCE) {
        return vec4<f32>(c, -1.0);
    }
    if h <= 0.0 && dot(offset, offset) < r * r {
        return vec4<f32>(c, -1.0);
    }
    if h < r {
        return vec4<f32>(c + n * (0.5 * (r - h)), 0.5 * (r + h));
    }
    return vec4<f32>(c, r);
}

// `proxygi_core::RuleSet::gpu_index`.
const RULES_OFF: u32 = 0u;
const RULES_PAPER: u32 = 1u;
const RULES_RECEIVER_AWARE: u32 = 2u;

// `proxygi_core::same_object`: object ids travel as f32 (exact below 2^24); 0 is none.
fn same_object(receiver: f32, proxy: f32) -> bool {
    return receiver != 0.0 && receiver == proxy;
}

// `proxygi_core::rules::apply_rule_set`: the paper's rules everywhere (RULES_PAPER), or only
// where the receiver lies on the proxy's own object (`own`) or on or inside the proxy, after
// dropping a proxy wholly below the tangent plane (RULES_RECEIVER_AWARE); unchanged
// otherwise. Returns (centre, radius) with radius < 0 if dropped.
fn apply_rule_set(rules: u32, p: vec3<f32>, n: vec3<f32>, c: vec3<f32>, r: f32, own: bool) -> vec4<f32> {
    if rules == RULES_PAPER {
        return apply_rules(p, n, c, r);
    }
    if rules == RULES_RECEIVER_AWARE {
        let offset = c - p;
        if dot(offset, n) <= -r * (1.0 - BELOW_PLANE_TOLERANCE) {
            return vec4<f32>(c, -1.0);
        }
        let reach = r * (1.0 + BELOW_PLANE_TOLERANCE);
        if own || dot(offset, offset) < reach * reach {
            return apply_rules(p, n, c, r);
        }
    }
    return vec4<f32>(c, r);
}

// The (replaced) sphere as seen from p under the rule set `rules`; `own`: p lies on the
// proxy's own object.
fn proxy_view_with(p: vec3<f32>, n: vec3<f32>, center_radius: vec4<f32>, rules: u32, own: bool) -> ProxyView {
    let sphere = apply_rule_set(rules, p, n, center_radius.xyz, center_radius.w, own);
    if sphere.w < 0.0 {
        return ProxyView(n, 0.0, false);
    }
    let offset = sphere.xyz - p;
    let d = length(offset);
    var dir = n;
    // r/0 is infinite on the CPU, so alpha = 1 there.
    var alpha = 1.0;
    if d > 0.0 {
        dir = offset / d;
        alpha = min(sphere.w / d, 1.0);
    }
    return ProxyView(dir, alpha, true);
}

// `proxy_view_with` under the frame's rule set, for a receiver on object `object` and a
// proxy on `proxy_object`.
fn proxy_view(p: vec3<f32>, n: vec3<f32>, object: f32, center_radius: vec4<f32>, proxy_object: f32) -> ProxyView {
    return proxy_view_with(p, n, center_radius, params.rules, same_object(object, proxy_object));
}

// Eq. 8 for an order-4 ZH: rot(g, d)_lm = sqrt(4 pi/(2l+1)) g_l y_lm(d).
fn rotate_zh4(zh: vec4<f32>, d: vec3<f32>) -> array<f32, 16> {
    let y = sh16(d);
    let s = ZH_SCALE * zh;
    return array<f32, 16>(
        s.x * y[0],
        s.y * y[1], s.y * y[2], s.y * y[3],
        s.z * y[4], s.z * y[5], s.z * y[6], s.z * y[7], s.z * y[8],
        s.w * y[9], s.w * y[10], s.w * y[11], s.w * y[12], s.w * y[13], s.w * y[14], s.w * y[15],
    );
}

// ZH (z0, z1, z2, z3) of the log visibility for sin(theta) = `sin_theta`: tables.wgsl's
// `lut_sample_log_visibility` with the table's descriptor `desc` passed in.
fn log_visibility_zh(desc: LutDesc, sin_theta: f32) -> vec4<f32> {
    let c = lut_coord(desc, 4u, sin_theta);
    return vec4<f32>(lut_lerp(c, 4u, 0u), lut_lerp(c, 4u, 1u), lut_lerp(c, 4u, 2u), lut_lerp(c, 4u, 3u));
}

// ZH (z0, z1, z2) of the blocker's own visibility (cap): tables.wgsl's
// `lut_sample_visibility` with the table's descriptor `desc` passed in.
fn visibility_zh(desc: LutDesc, sin_theta: f32) -> vec3<f32> {
    let c = lut_coord(desc, 3u, sin_theta);
    return vec3<f32>(lut_lerp(c, 3u, 0u), lut_lerp(c, 3u, 1u), lut_lerp(c, 3u, 2u));
}

// The rotated log-visibility vector O_i^log of one proxy (PG07 eq. 4, 8), from the
// log-visibility table `desc` (`ProxyConstants::log_visibility`).
fn shadow_log_with(view: ProxyView, desc: LutDesc) -> array<f32, 16> {
    return rotate_zh4(log_visibility_zh(desc, view.alpha), view.dir);
}

// `shadow_log_with` from the bound tables.
fn shadow_log(view: ProxyView) -> array<f32, 16> {
    return shadow_log_with(view, shading_tables.log_visibility);
}

// `zh3_dot_rotated`: rot(g, a) . rot(h, b) = sum_l g_l h_l P_l(a . b).
fn zh3_dot(g: vec3<f32>, h: vec3<f32>, c: f32) -> f32 {
    return g.x * h.x + g.y * h.y * c + g.z * h.z * (1.5 * c * c - 0.5);
}

// Band sums b_l = sum_m y_lm(d) Lhat_lm (rgb), so that Lhat(-d) = b_0 - b_1 + b_2.
fn band_sums(d: vec3<f32>, l: array<vec4<f32>, 9>) -> array<vec3<f32>, 3> {
    let y = sh9(d);
    return array<vec3<f32>, 3>(
        l[0].xyz * y[0],
        l[1].xyz * y[1] + l[2].xyz * y[2] + l[3].xyz * y[3],
        l[4].xyz * y[4] + l[5].xyz * y[5] + l[6].xyz * y[6] + l[7].xyz * y[7] + l[8].xyz * y[8],
    );
}

// PG07's polynomial fit of D(theta) (`proxygi_core::indirect::d_paper_fit_f32`).
fn d_paper_fit(a: f32) -> vec3<f32> {
    return vec3<f32>(
        0.28209,
        (0.08432 * a - 0.25073) * a - 0.32494,
        ((-0.22230 * a + 0.22502) * a + 0.47398) * a + 0.15950,
    );
}

// The order-3 clamped cosine rotated to n (eq. 8).
fn clamped_cosine9(n: vec3<f32>) -> array<f32, 9> {
    let y = sh9(n);
    let g = COSINE_ROTATED;
    return array<f32, 9>(g.x * y[0], g.y * y[1], g.y * y[2], g.y * y[3], g.z * y[4], g.z * y[5], g.z * y[6], g.z * y[7], g.z * y[8]);
}

// Rows t, b, d of a rotation taking the unit vector d to +z (Duff et al. 2017's branchless
// orthonormal basis). Any such rotation serves: the canonical operators are symmetric about z.
fn to_canonical(d: vec3<f32>) -> mat3x3<f32> {
    let s = select(-1.0, 1.0, d.z >= 0.0);
    let a = -1.0 / (s + d.z);
    let b = d.x * d.y * a;
    let t = vec3<f32>(1.0 + s * d.x * d.x * a, s * b, -s * d.x);
    let u = vec3<f32>(b, s + d.y * d.y * a, -d.y);
    return transpose(mat3x3<f32>(t, u, d));
}

// The order-3 SH vector (one colour channel) of f(R^T s), i.e. f rotated by R. Band 1 is the
// linear form C1 v . s with v = (-f3, -f1, f2); band 2 the traceless quadratic form s^T Q s;
// rotating the function maps v to R v and Q to R Q R^T.
fn rotate_sh9(f: array<f32, 9>, r: mat3x3<f32>) -> array<f32, 9> {
    let v = r * vec3<f32>(-f[3], -f[1], f[2]);
    let qxy = 0.5 * SH_C2A * f[4];
    let qyz = -0.5 * SH_C2A * f[5];
    let qxz = -0.5 * SH_C2A * f[7];
    let q6 = SH_C20 * f[6];
    let q8 = SH_C22 * f[8];
    let q = mat3x3<f32>(
        vec3<f32>(q8 - q6, qxy, qxz),
        vec3<f32>(qxy, -q6 - q8, qyz),
        vec3<f32>(qxz, qyz, 2.0 * q6),
    );
    let qr = r * q * transpose(r);
    return array<f32, 9>(
        f[0],
        -v.y,
        v.z,
        -v.x,
        2.0 * qr[0][1] / SH_C2A,
        -2.0 * qr[1][2] / SH_C2A,
        qr[2][2] / (2.0 * SH_C20),
        -2.0 * qr[0][2] / SH_C2A,
        (qr[0][0] - qr[1][1]) / (2.0 * SH_C22),
    );
}

// `apply_exact_f32`: M Lhat with the packed operator, in the canonical frame.
fn apply_exact(m: array<vec4<f32>, 4>, l: array<f32, 9>) -> array<f32, 9> {
    var out: array<f32, 9>;
    out[0] = m[0][0] * l[0] + m[0][1] * l[2] + m[0][2] * l[6];
    out[2] = m[0][3] * l[0] + m[1][0] * l[2] + m[1][1] * l[6];
    out[6] = m[1][2] * l[0] + m[1][3] * l[2] + m[2][0] * l[6];
    out[3] = m[2][1] * l[3] + m[2][2] * l[7];
    out[7] = m[2][3] * l[3] + m[3][0] * l[7];
    out[1] = m[2][1] * l[1] + m[2][2] * l[5];
    out[5] = m[2][3] * l[1] + m[3][0] * l[5];
    out[8] = m[3][1] * l[8];
    out[4] = m[3][1] * l[4];
    return out;
}

// One colour channel of eq. 17 through `apply_exact`'s identity: (M R Lhat) . H(R N).
fn exact_channel(m: array<vec4<f32>, 4>, lhat: array<f32, 9>, r: mat3x3<f32>, h: array<f32, 9>) -> f32 {
    let i = apply_exact(m, rotate_sh9(lhat, r));
    return i[0] * h[0] + i[1] * h[1] + i[2] * h[2] + i[3] * h[3] + i[4] * h[4] + i[5] * h[5] + i[6] * h[6]
        + i[7] * h[7] + i[8] * h[8];
}

// Eq. 17 per channel, with any rotation R taking d to +z.
fn exact_indirect(m: array<vec4<f32>, 4>, d: vec3<f32>, n: vec3<f32>, l: array<vec4<f32>, 9>) -> vec3<f32> {
    let r = to_canonical(d);
    let h = clamped_cosine9(r * n);
    return vec3<f32>(
        exact_channel(m, array<f32, 9>(l[0].x, l[1].x, l[2].x, l[3].x, l[4].x, l[5].x, l[6].x, l[7].x, l[8].x), r, h),
        exact_channel(m, array<f32, 9>(l[0].y, l[1].y, l[2].y, l[3].y, l[4].y, l[5].y, l[6].y, l[7].y, l[8].y), r, h),
        exact_channel(m, array<f32, 9>(l[0].z, l[1].z, l[2].z, l[3].z, l[4].z, l[5].z, l[6].z, l[7].z, l[8].z), r, h),
    );
}

// `params.normalization` (`proxygi_core::indirect::Normalization`).
const NORMALIZATION_PROJECTED: u32 = 1u;

// What the proxies re-radiate, fixed per pipeline like INDIRECT_OPERATOR: 0 the frame's
// irradiance `lighting.irradiance` (PG07 section 5), 1 each proxy's own `proxy_irradiance`,
// shadowed by the other proxies and the ground (`proxygi_core::bounce`).
override BOUNCE: u32 = 0u;
const BOUNCE_SHADOWED: u32 = 1u;

// The irradiance proxy `index` re-radiates (BOUNCE): the environment's, loaded once into
// `c`, or its own.
fn proxy_lhat(index: u32, c: ProxyConstants) -> array<vec4<f32>, 9> {
    if BOUNCE == BOUNCE_SHADOWED {
        return proxy_irradiance[index].l;
    }
    return c.irradiance;
}

// `rho_i/pi I_i . H(N)` (rgb) and `omega_i` (w) of proxy `index`, with the selected operator,
// under its re-radiated irradiance (`proxy_lhat`) and the tables of `c` (`proxy_constants`);
// omega_i is the projected V_i . H(N) under the projected normalization.
fn indirect_term_with(view: ProxyView, n: vec3<f32>, albedo: vec3<f32>, index: u32, c: ProxyConstants) -> vec4<f32> {
    let l = proxy_lhat(index, c);
    let v = visibility_zh(c.visibility, view.alpha);
    let omega = select(SQRT_4PI * v.x, zh3_dot(v, COSINE_ZH, dot(view.dir, n)), c.projected);
    var radiance_dot_h = vec3<f32>(0.0);
    switch INDIRECT_OPERATOR {
        case OPERATOR_POINT: {
            let b = band_sums(view.dir, l);
            radiance_dot_h = (b[0] - b[1] + b[2]) * zh3_dot(v, COSINE_ZH, dot(view.dir, n));
        }
        case OPERATOR_AVERAGED: {
            let b = band_sums(view.dir, l);
            let dz = d_paper_fit(view.alpha);
            let k = b[0] * (ZH_SCALE.x * dz.x) + b[1] * (ZH_SCALE.y * dz.y) + b[2] * (ZH_SCALE.z * dz.z);
            radiance_dot_h = k * zh3_dot(v, COSINE_ZH, dot(view.dir, n));
        }
        case OPERATOR_EXACT: {
            radiance_dot_h = exact_indirect(lut_sample_exact_m(view.alpha), view.dir, n, l);
        }
        default: {}
    }
    return vec4<f32>(albedo * INV_PI * radiance_dot_h, omega);
}

// `indirect_term_with` under the frame's lighting and tables.
fn indirect_term(view: ProxyView, n: vec3<f32>, albedo: vec3<f32>, index: u32) -> vec4<f32> {
    return indirect_term_with(view, n, albedo, index, proxy_constants());
}

// The coverage oracle on the original sphere: |p - c| < eta r.
fn in_sphere_of_influence(p: vec3<f32>, center_radius: vec4<f32>, eta: f32) -> bool {
    return length(center_radius.xyz - p) < eta * center_radius.w;
}
