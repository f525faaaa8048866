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

// Shadowed direct irradiance O . Ltilde(N), Ltilde = H(N) * L per channel (PG07 eq. 10,
// order-4 products); with shadows off, 1 . Ltilde(N). H(N) = rot(g_cos, N) has bands 0-2
// only (the clamped cosine's band 3 vanishes), so O . (H * L) = sum_ij O_i T_ij H_j with
// the lighting's transfer T_ij = sum_k Gamma_ijk L_k (16 x 9 rgb, `GpuLighting::transfer`,
// built once per lighting change): 144 rgb multiply-adds per pixel instead of three full
// order-4 products. Written out with constant indices: lavapipe is slow at indexing local
// arrays with a variable.
fn direct_irradiance(occlusion: array<f32, 16>, n: vec3<f32>) -> vec3<f32> {
    var o = occlusion;
    if params.shadows == 0u {
        o = sh_one16();
    }
    let h = rotate_zh4(vec4<f32>(COSINE_ZH, 0.0), n);
    var u = vec3<f32>(0.0);
    u += o[0] * (h[0] * lighting.transfer[0].xyz + h[1] * lighting.transfer[1].xyz + h[2] * lighting.transfer[2].xyz + h[3] * lighting.transfer[3].xyz + h[4] * lighting.transfer[4].xyz + h[5] * lighting.transfer[5].xyz + h[6] * lighting.transfer[6].xyz + h[7] * lighting.transfer[7].xyz + h[8] * lighting.transfer[8].xyz);
    u += o[1] * (h[0] * lighting.transfer[9].xyz + h[1] * lighting.transfer[10].xyz + h[2] * lighting.transfer[11].xyz + h[3] * lighting.transfer[12].xyz + h[4] * lighting.transfer[13].xyz + h[5] * lighting.transfer[14].xyz + h[6] * lighting.transfer[15].xyz + h[7] * lighting.transfer[16].xyz + h[8] * lighting.transfer[17].xyz);
    u += o[2] * (h[0] * lighting.transfer[18].xyz + h[1] * lighting.transfer[19].xyz + h[2] * lighting.transfer[20].xyz + h[3] * lighting.transfer[21].xyz + h[4] * lighting.transfer[22].xyz + h[5] * lighting.transfer[23].xyz + h[6] * lighting.transfer[24].xyz + h[7] * lighting.transfer[25].xyz + h[8] * lighting.transfer[26].xyz);
    u += o[3] * (h[0] * lighting.transfer[27].xyz + h[1] * lighting.transfer[28].xyz + h[2] * lighting.transfer[29].xyz + h[3] * lighting.transfer[30].xyz + h[4] * lighting.transfer[31].xyz + h[5] * lighting.transfer[32].xyz + h[6] * lighting.transfer[33].xyz + h[7] * lighting.transfer[34].xyz + h[8] * lighting.transfer[35].xyz);
    u += o[4] * (h[0] * lighting.transfer[36].xyz + h[1] * lighting.transfer[37].xyz + h[2] * lighting.transfer[38].xyz + h[3] * lighting.transfer[39].xyz + h[4] * lighting.transfer[40].xyz + h[5] * lighting.transfer[41].xyz + h[6] * lighting.transfer[42].xyz + h[7] * lighting.transfer[43].xyz + h[8] * lighting.transfer[44].xyz);
    u += o[5] * (h[0] * lighting.transfer[45].xyz + h[1] * lighting.transfer[46].xyz + h[2] * lighting.transfer[47].xyz + h[3] * lighting.transfer[48].xyz + h[4] * lighting.transfer[49].xyz + h[5] * lighting.transfer[50].xyz + h[6] * lighting.transfer[51].xyz + h[7] * lighting.transfer[52].xyz + h[8] * lighting.transfer[53].xyz);
    u += o[6] * (h[0] * lighting.transfer[54].xyz + h[1] * lighting.transfer[55].xyz + h[2] * lighting.transfer[56].xyz + h[3] * lighting.transfer[57].xyz + h[4] * lighting.transfer[58].xyz + h[5] * lighting.transfer[59].xyz + h[6] * lighting.transfer[60].xyz + h[7] * lighting.transfer[61].xyz + h[8] * lighting.transfer[62].xyz);
    u += o[7] * (h[0] * lighting.transfer[63].xyz + h[1] * lighting.transfer[64].xyz + h[2] * lighting.transfer[65].xyz + h[3] * lighting.transfer[66].xyz + h[4] * lighting.transfer[67].xyz + h[5] * lighting.transfer[68].xyz + h[6] * lighting.transfer[69].xyz + h[7] * lighting.transfer[70].xyz + h[8] * lighting.transfer[71].xyz);
    u += o[8] * (h[0] * lighting.transfer[72].xyz + h[1] * lighting.transfer[73].xyz + h[2] * lighting.transfer[74].xyz + h[3] * lighting.transfer[75].xyz + h[4] * lighting.transfer[76].xyz + h[5] * lighting.transfer[77].xyz + h[6] * lighting.transfer[78].xyz + h[7] * lighting.transfer[79].xyz + h[8] * lighting.transfer[80].xyz);
    u += o[9] * (h[0] * lighting.transfer[81].xyz + h[1] * lighting.transfer[82].xyz + h[2] * lighting.transfer[83].xyz + h[3] * lighting.transfer[84].xyz + h[4] * lighting.transfer[85].xyz + h[5] * lighting.transfer[86].xyz + h[6] * lighting.transfer[87].xyz + h[7] * lighting.transfer[88].xyz + h[8] * lighting.transfer[89].xyz);
    u += o[10] * (h[0] * lighting.transfer[90].xyz + h[1] * lighting.transfer[91].xyz + h[2] * lighting.transfer[92].xyz + h[3] * lighting.transfer[93].xyz + h[4] * lighting.transfer[94].xyz + h[5] * lighting.transfer[95].xyz + h[6] * lighting.transfer[96].xyz + h[7] * lighting.transfer[97].xyz + h[8] * lighting.transfer[98].xyz);
    u += o[11] * (h[0] * lighting.transfer[99].xyz + h[1] * lighting.transfer[100].xyz + h[2] * lighting.transfer[101].xyz + h[3] * lighting.transfer[102].xyz + h[4] * lighting.transfer[103].xyz + h[5] * lighting.transfer[104].xyz + h[6] * lighting.transfer[105].xyz + h[7] * lighting.transfer[106].xyz + h[8] * lighting.transfer[107].xyz);
    u += o[12] * (h[0] * lighting.transfer[108].xyz + h[1] * lighting.transfer[109].xyz + h[2] * lighting.transfer[110].xyz + h[3] * lighting.transfer[111].xyz + h[4] * lighting.transfer[112].xyz + h[5] * lighting.transfer[113].xyz + h[6] * lighting.transfer[114].xyz + h[7] * lighting.transfer[115].xyz + h[8] * lighting.transfer[116].xyz);
    u += o[13] * (h[0] * lighting.transfer[117].xyz + h[1] * lighting.transfer[118].xyz + h[2] * lighting.transfer[119].xyz + h[3] * lighting.transfer[120].xyz + h[4] * lighting.transfer[121].xyz + h[5] * lighting.transfer[122].xyz + h[6] * lighting.transfer[123].xyz + h[7] * lighting.transfer[124].xyz + h[8] * lighting.transfer[125].xyz);
    u += o[14] * (h[0] * lighting.transfer[126].xyz + h[1] * lighting.transfer[127].xyz + h[2] * lighting.transfer[128].xyz + h[3] * lighting.transfer[129].xyz + h[4] * lighting.transfer[130].xyz + h[5] * lighting.transfer[131].xyz + h[6] * lighting.transfer[132].xyz + h[7] * lighting.transfer[133].xyz + h[8] * lighting.transfer[134].xyz);
    u += o[15] * (h[0] * lighting.transfer[135].xyz + h[1] * lighting.transfer[136].xyz + h[2] * lighting.transfer[137].xyz + h[3] * lighting.transfer[138].xyz + h[4] * lighting.transfer[139].xyz + h[5] * lighting.transfer[140].xyz + h[6] * lighting.transfer[141].xyz + h[7] * lighting.transfer[142].xyz + h[8] * lighting.transfer[143].xyz);
    return u;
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
