// Shading at the receiver buffer (PG07 section 4, passes 5-6): direct = O_p . Ltilde(N_p)
// (PG07 eq. 10), xi_p (eq. 12) and the normalized indirect irradiance xi_p sum_i (...).
// Targets: direct (rgb, a = 1 where a receiver exists), indirect (likewise), xi (r).

@group(1) @binding(0) var occlusion0: texture_2d<f32>;
@group(1) @binding(1) var occlusion1: texture_2d<f32>;
@group(1) @binding(2) var occlusion2: texture_2d<f32>;
@group(1) @binding(3) var occlusion3: texture_2d<f32>;
@group(1) @binding(4) var receiver_position: texture_2d<f32>;
@group(1) @binding(5) var receiver_normal_depth: texture_2d<f32>;
@group(1) @binding(6) var indirect_sum: texture_2d<f32>;

struct CoarseShade {
    @location(0) direct: vec4<f32>,
    @location(1) indirect: vec4<f32>,
    @location(2) xi: f32,
}

@fragment
fn fs(@builtin(position) frag: vec4<f32>) -> CoarseShade {
    let texel = vec2<i32>(frag.xy);
    if textureLoad(receiver_position, texel, 0).w <= 0.0 {
        return CoarseShade(vec4<f32>(0.0), vec4<f32>(0.0), 0.0);
    }
    let n = textureLoad(receiver_normal_depth, texel, 0).xyz;
    let a = textureLoad(occlusion0, texel, 0);
    let b = textureLoad(occlusion1, texel, 0);
    let c = textureLoad(occlusion2, texel, 0);
    let d = textureLoad(occlusion3, texel, 0);
    let o = sh16_from_vec4(a, b, c, d);
    let sum = textureLoad(indirect_sum, texel, 0);
    let xi = overlap_xi(a.x, sum.w);
    return CoarseShade(vec4<f32>(direct_irradiance(o, n), 1.0), vec4<f32>(sum.xyz * xi, 1.0), xi);
}
