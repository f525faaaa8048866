// Exponentiation (PG07 section 4, pass 5): O_p = exp*(sum_i O_i^log) with SHEXP's HYB method
// (PG07 eq. 4), per receiver-buffer texel, into four Rgba32Float targets.

@group(1) @binding(0) var log_sh0: texture_2d<f32>;
@group(1) @binding(1) var log_sh1: texture_2d<f32>;
@group(1) @binding(2) var log_sh2: texture_2d<f32>;
@group(1) @binding(3) var log_sh3: texture_2d<f32>;

@fragment
fn fs(@builtin(position) frag: vec4<f32>) -> Sh16Targets {
    let texel = vec2<i32>(frag.xy);
    let a = textureLoad(log_sh0, texel, 0);
    let b = textureLoad(log_sh1, texel, 0);
    let c = textureLoad(log_sh2, texel, 0);
    let d = textureLoad(log_sh3, texel, 0);
    return sh16_targets(exp_hyb16(sh16_from_vec4(a, b, c, d)));
}
