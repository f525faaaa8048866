// Shading at the receiver buffer (PG07 section 4, passes 5-6): direct = O_p . Ltilde(N_p)
// (PG07 eq. 10), xi_p (eq. 12) and the normalized indirect irradiance xi_p sum_i (...).
// A compute pass (see `load_transfer` in shade.wgsl for why), one thread per texel, writing
// every texel of: direct (rgb, a = 1 where a receiver exists), indirect (likewise), xi (r).

@group(1) @binding(0) var occlusion0: texture_2d<f32>;
@group(1) @binding(1) var occlusion1: texture_2d<f32>;
@group(1) @binding(2) var occlusion2: texture_2d<f32>;
@group(1) @binding(3) var occlusion3: texture_2d<f32>;
@group(1) @binding(4) var receiver_normal_depth: texture_2d<f32>;
@group(1) @binding(5) var indirect_sum: texture_2d<f32>;
@group(1) @binding(6) var direct_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(7) var indirect_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(8) var xi_out: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8)
fn coarse_shade(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    load_transfer(local);
    let size = textureDimensions(receiver_normal_depth);
    let texel = vec2<i32>(min(id.xy, size - 1u));
    let normal_depth = textureLoad(receiver_normal_depth, texel, 0);
    let a = textureLoad(occlusion0, texel, 0);
    let o = sh16_from_vec4(a, textureLoad(occlusion1, texel, 0), textureLoad(occlusion2, texel, 0), textureLoad(occlusion3, texel, 0));
    let direct = direct_irradiance(o, normal_depth.xyz);
    let sum = textureLoad(indirect_sum, texel, 0);
    let xi = overlap_xi(a.x, sum.w);
    if any(id.xy >= size) {
        return;
    }
    let receiver = is_receiver(normal_depth);
    textureStore(direct_out, texel, select(vec4<f32>(0.0), vec4<f32>(direct, 1.0), receiver));
    textureStore(indirect_out, texel, select(vec4<f32>(0.0), vec4<f32>(sum.xyz * xi, 1.0), receiver));
    textureStore(xi_out, texel, vec4<f32>(select(0.0, xi, receiver), 0.0, 0.0, 0.0));
}
