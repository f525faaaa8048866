// The resolve's own intermediates, on demand (captured frames only): per display pixel the
// four unnormalized weights of its 2x2 block (PG07 eq. 11) and whether it took the fallback,
// computed exactly as `resolve.wgsl` computes them. One thread per display pixel.

@group(2) @binding(0) var weights_out: texture_storage_2d<rgba32float, write>;
@group(2) @binding(1) var fallback_out: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8)
fn resolve_weights(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = i32(params.scale);
    let display = vec2<i32>(textureDimensions(display_normal_depth));
    let pixel = min(vec2<i32>(id.xy), display - 1);
    let upsampling = upsampling();
    let u = block_position(pixel, k, upsampling.sample_offset);
    let b = vec2<i32>(floor(u));
    let nz = block_normal_depths(b);
    let normal_depth = textureLoad(display_normal_depth, pixel, 0);
    let receiver = is_receiver(normal_depth);
    let f = clamp(u - vec2<f32>(b), vec2<f32>(0.0), vec2<f32>(1.0));
    let weights = block_weights(f, normal_depth.xyz, normal_depth.w, nz, upsampling);
    let total = weights.w.x + weights.w.y + weights.w.z + weights.w.w;
    if any(vec2<i32>(id.xy) >= display) {
        return;
    }
    textureStore(weights_out, pixel, select(vec4<f32>(0.0), weights.w, receiver));
    textureStore(fallback_out, pixel, vec4<f32>(select(0.0, 1.0, takes_fallback(receiver, total, upsampling)), 0.0, 0.0, 0.0));
}
