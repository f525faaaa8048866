// Per-receiver shading after accumulation: the HYB SH exponential (PG07 eq. 4, SHEXP),
// the shadowed direct term O_p . Ltilde(N) (PG07 eq. 10) and the overlap normalization
// xi_p (PG07 eq. 12). Ports of `proxygi_core::exp::exp_hyb16` and of the tail of
// `proxygi_core::shader::shade_point`, step by step. Needs `sh_square16` / `sh_mul16` (the
// generated products of `proxygi_core`), `sh.wgsl`, `tables.wgsl` and `proxy_terms.wgsl`.

// XI_MIN_OMEGA of `proxygi_core::indirect`: below it there is no indirect light to normalize.
const XI_MIN_OMEGA: f32 = 1e-12;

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

// Shadowed direct irradiance O . Ltilde(N), Ltilde = H(N) * L per channel (order-4
// products); with shadows off, 1 . Ltilde(N).
fn direct_irradiance(occlusion: array<f32, 16>, n: vec3<f32>) -> vec3<f32> {
    var o = occlusion;
    if params.shadows == 0u {
        o = sh_one16();
    }
    let h = rotate_zh4(vec4<f32>(COSINE_ZH, 0.0), n);
    let l = lighting.sh;
    let r = array<f32, 16>(l[0].x, l[1].x, l[2].x, l[3].x, l[4].x, l[5].x, l[6].x, l[7].x, l[8].x, l[9].x, l[10].x, l[11].x, l[12].x, l[13].x, l[14].x, l[15].x);
    let g = array<f32, 16>(l[0].y, l[1].y, l[2].y, l[3].y, l[4].y, l[5].y, l[6].y, l[7].y, l[8].y, l[9].y, l[10].y, l[11].y, l[12].y, l[13].y, l[14].y, l[15].y);
    let b = array<f32, 16>(l[0].z, l[1].z, l[2].z, l[3].z, l[4].z, l[5].z, l[6].z, l[7].z, l[8].z, l[9].z, l[10].z, l[11].z, l[12].z, l[13].z, l[14].z, l[15].z);
    return vec3<f32>(dot16(o, sh_mul16(h, r)), dot16(o, sh_mul16(h, g)), dot16(o, sh_mul16(h, b)));
}

// xi_p = (1 - O_p)_0 / (omega_p / sqrt(4 pi)), clamped to [0, 1]; 1 without proxies.
fn overlap_xi(occlusion_dc: f32, omega_sum: f32) -> f32 {
    if omega_sum < XI_MIN_OMEGA {
        return 1.0;
    }
    return clamp((SQRT_4PI - occlusion_dc) * SQRT_4PI / omega_sum, 0.0, 1.0);
}

// Everything shaded at one receiver from the whole proxy list.
struct Shade {
    direct: vec3<f32>,
    indirect: vec3<f32>,
}

// `shade_point` from scratch, looping over every proxy (the fallback for display pixels
// that no coarse sample matches, PG07 section 4.2).
fn shade_from_scratch(p: vec3<f32>, n: vec3<f32>) -> Shade {
    let indirect_on = INDIRECT_OPERATOR != OPERATOR_OFF;
    let log_needed = params.shadows != 0u || indirect_on;
    var log_sum: array<f32, 16>;
    var shadowing = false;
    var indirect_sum = vec3<f32>(0.0);
    var omega_sum = 0.0;
    for (var i = 0u; i < params.proxy_count; i++) {
        let proxy = proxies[i];
        let in_shadow = log_needed && in_sphere_of_influence(p, proxy.center_radius, params.eta_shadow);
        let in_indirect = indirect_on && in_sphere_of_influence(p, proxy.center_radius, params.eta_indirect);
        if !(in_shadow || in_indirect) {
            continue;
        }
        let view = proxy_view(p, n, proxy.center_radius);
        if !view.valid {
            continue;
        }
        if in_shadow {
            log_sum = add16(log_sum, shadow_log(view));
            shadowing = true;
        }
        if in_indirect {
            let term = indirect_term(view, n, proxy.albedo.xyz);
            omega_sum += term.w;
            indirect_sum += term.xyz;
        }
    }
    var occlusion = sh_one16();
    if shadowing {
        occlusion = exp_hyb16(log_sum);
    }
    let xi = overlap_xi(occlusion[0], omega_sum);
    return Shade(direct_irradiance(occlusion, n), indirect_sum * xi);
}
