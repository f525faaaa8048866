// Exponentiation and shading at the receiver buffer (PG07 section 4, passes 5-6), the raster
// path's last coarse pass: O_p = exp*(sum_i O_i^log) with HYB (PG07 eq. 4), the exitance
// e = O_p T that the resolve interpolates (`coarse_sample.wgsl`; direct = e . H(N_p),
// PG07 eq. 10) and the normalized indirect irradiance xi_p sum_i (...) (eq. 12) with the
// ground's light and the far field (shade.wgsl's `far_field`), into one
// `CoarseSample` per texel. A compute pass (see `load_transfer` in shade.wgsl for why),
// one thread per texel. With CAPTURE it also writes the inspector's coarse images: direct
// (rgb, a = 1 where a receiver exists), indirect (likewise) and xi (r).

@group(1) @binding(0) var log_sh0: texture_2d<f32>;
@group(1) @binding(1) var log_sh1: texture_2d<f32>;
@group(1) @binding(2) var log_sh2: texture_2d<f32>;
@group(1) @binding(3) var log_sh3: texture_2d<f32>;
@group(1) @binding(4) var receiver_normal_depth: texture_2d<f32>;
@group(1) @binding(5) var indirect_sum: texture_2d<f32>;
@group(1) @binding(6) var<storage, read_write> samples_out: array<CoarseSample>;
@group(1) @binding(7) var direct_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(8) var indirect_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(9) var xi_out: texture_storage_2d<r32float, write>;
// The indirect splat's extra sums: `ground_shadow_log` (r), the solid angles outside the
// shadow spheres (g).
@group(1) @binding(10) var indirect_extras: texture_2d<f32>;
// The receivers' world positions (xyz), for the far field.
@group(1) @binding(11) var receiver_position: texture_2d<f32>;

// 1: also write `direct_out`, `indirect_out` and `xi_out`.
override CAPTURE: u32 = 0u;

@compute @workgroup_size(8, 8)
fn coarse_shade(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    load_transfer(local);
    let size = textureDimensions(receiver_normal_depth);
    let texel = vec2<i32>(min(id.xy, size - 1u));
    let normal_depth = textureLoad(receiver_normal_depth, texel, 0);
    let log_sum = sh16_from_vec4(
        textureLoad(log_sh0, texel, 0),
        textureLoad(log_sh1, texel, 0),
        textureLoad(log_sh2, texel, 0),
        textureLoad(log_sh3, texel, 0),
    );
    let o = exp_hyb16(log_sum);
    let p = textureLoad(receiver_position, texel, 0).xyz;
    let far = far_field(p, normal_depth.xyz);
    let e = with_far_shadow(exitance_at(o, normal_depth.xyz), far);
    let sum = textureLoad(indirect_sum, texel, 0);
    let extras = textureLoad(indirect_extras, texel, 0);
    let xi = overlap_xi(o, normal_depth.xyz, sum.w, extras.y);
    let indirect = sum.xyz * xi + ground_irradiance(normal_depth.xyz, extras.x) + far.light;
    if any(id.xy >= size) {
        return;
    }
    let receiver = is_receiver(normal_depth);
    samples_out[u32(texel.y) * size.x + u32(texel.x)] = coarse_sample(e, indirect, receiver);
    if CAPTURE != 0u {
        let zero = vec4<f32>(0.0);
        let direct = direct_from_exitance(e, normal_depth.xyz, sun_light());
        textureStore(direct_out, texel, select(zero, vec4<f32>(direct, 1.0), receiver));
        textureStore(indirect_out, texel, select(zero, vec4<f32>(indirect, 1.0), receiver));
        textureStore(xi_out, texel, vec4<f32>(select(0.0, xi, receiver), 0.0, 0.0, 0.0));
    }
}
