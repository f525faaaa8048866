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
    var norm2 = 0.0;
    for (var i = 1u; i < 16u; i++) {
        norm2 += f[i] * f[i];
    }
    let s = ldexp(1.0, -i32(k));
    let ab = lut_sample_ol(sqrt(norm2) * s);
    let bs = ab.y * s;
    var g: array<f32, 16>;
    for (var i = 0u; i < 16u; i++) {
        g[i] = bs * f[i];
    }
    g[0] = ab.x * SQRT_4PI;
    for (var j = 0u; j < k; j++) {
        g = sh_square16(g);
    }
    let e = exp(dc);
    for (var i = 0u; i < 16u; i++) {
        g[i] = e * g[i];
    }
    return g;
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
    var out = vec3<f32>(0.0);
    for (var c = 0u; c < 3u; c++) {
        var lc: array<f32, 16>;
        for (var k = 0u; k < 16u; k++) {
            lc[k] = lighting.sh[k][c];
        }
        let ltilde = sh_mul16(h, lc);
        var sum = 0.0;
        for (var k = 0u; k < 16u; k++) {
            sum += o[k] * ltilde[k];
        }
        out[c] = sum;
    }
    return out;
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
    let indirect_on = params.indirect_operator != OPERATOR_OFF;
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
            let rotated = shadow_log(view);
            for (var k = 0u; k < 16u; k++) {
                log_sum[k] += rotated[k];
            }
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
