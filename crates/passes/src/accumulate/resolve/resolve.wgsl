// The display-resolution resolve (PG07 section 4.2 and the final image): bilateral
// upsampling of the receiver buffer (eq. 11), direct shading with the display normal, the
// fallback of unmatched pixels, and the composite (albedo / pi, environment, tone map), in
// one compute pass that writes each display pixel once.
//
// One thread per receiver-buffer block: the k x k display pixels that interpolate the same
// 2x2 taps (`block_origin` in inputs.wgsl). The thread reads its four coarse samples once
// and loops over its pixels, so the coarse data costs 4 reads per k^2 pixels instead of 4
// per pixel, and each pixel reads only its own normal, depth and albedo. What is
// interpolated is the exitance e = O T (`coarse_sample.wgsl`): interpolating e is
// interpolating O_p exactly (e is linear in O_p), and the pixel's direct term is then
// e . H(N_display), 27 multiply-adds. The indirect shading is interpolated as in PG07.
//
// Branch-free per pixel where it matters (lavapipe runs both sides of every branch): the
// fallback and background are pipeline constants, results are chosen with `select`.
// Fallback pixels (Reshade) are appended to a list that `reshade.wgsl` shades from scratch
// afterwards, overwriting what this pass stored for them.

@group(1) @binding(7) var<storage, read_write> fallback_list: FallbackList;

// Display pixels left to `reshade.wgsl`: the first three words are the indirect dispatch's
// workgroup counts (x grows with the list; y = z = 1), then the count and the pixels
// (x | y << 16). The header is reset from `LIST_HEADER` (mod.rs) every frame. Keep in sync
// with `FallbackPixels` of `reshade.wgsl`.
struct FallbackList {
    groups_x: atomic<u32>,
    groups_y: u32,
    groups_z: u32,
    count: atomic<u32>,
    pixels: array<u32>,
}

@compute @workgroup_size(8, 8)
fn resolve(@builtin(global_invocation_id) id: vec3<u32>) {
    // Everything uniform is read here, outside the loop over the block's pixels.
    frame_composite = composite;
    let upsampling = upsampling();
    let k = i32(params.scale);
    let display = vec2<i32>(textureDimensions(display_normal_depth));
    // Thread (0, 0) serves block (-1, -1): the display pixels before the first tap centre.
    let b = vec2<i32>(id.xy) - 1;
    let origin = block_origin(b, k, upsampling.sample_offset);
    let texels = block_texels(b);
    let t0 = load_tap(texels[0]);
    let t1 = load_tap(texels[1]);
    let t2 = load_tap(texels[2]);
    let t3 = load_tap(texels[3]);
    let nz = array<vec4<f32>, 4>(vec4<f32>(t0.n, t0.z), vec4<f32>(t1.n, t1.z), vec4<f32>(t2.n, t2.z), vec4<f32>(t3.n, t3.z));
    // The taps' own shading, for the interpolate-shaded fallback only.
    var coarse_direct = array<vec3<f32>, 4>();
    if FALLBACK == FALLBACK_INTERPOLATE_SHADED {
        coarse_direct = array<vec3<f32>, 4>(
            direct_from_exitance(t0.e, t0.n),
            direct_from_exitance(t1.e, t1.n),
            direct_from_exitance(t2.e, t2.n),
            direct_from_exitance(t3.e, t3.n),
        );
    }
    for (var dy = 0; dy < k; dy++) {
        for (var dx = 0; dx < k; dx++) {
            let wanted = origin + vec2<i32>(dx, dy);
            let inside = all(wanted >= vec2<i32>(0)) && all(wanted < display);
            let pixel = clamp(wanted, vec2<i32>(0), display - 1);
            let normal_depth = textureLoad(display_normal_depth, pixel, 0);
            let n = normal_depth.xyz;
            let receiver = is_receiver(normal_depth);
            let u = block_position(pixel, k, upsampling.sample_offset);
            let f = clamp(u - vec2<f32>(b), vec2<f32>(0.0), vec2<f32>(1.0));
            let weights = block_weights(f, n, normal_depth.w, nz, upsampling);
            let total = weights.w.x + weights.w.y + weights.w.z + weights.w.w;
            let w = weights.w * safe_inverse(total);
            var e: array<vec3<f32>, 9>;
            e[0] = w.x * t0.e[0] + w.y * t1.e[0] + w.z * t2.e[0] + w.w * t3.e[0];
            e[1] = w.x * t0.e[1] + w.y * t1.e[1] + w.z * t2.e[1] + w.w * t3.e[1];
            e[2] = w.x * t0.e[2] + w.y * t1.e[2] + w.z * t2.e[2] + w.w * t3.e[2];
            e[3] = w.x * t0.e[3] + w.y * t1.e[3] + w.z * t2.e[3] + w.w * t3.e[3];
            e[4] = w.x * t0.e[4] + w.y * t1.e[4] + w.z * t2.e[4] + w.w * t3.e[4];
            e[5] = w.x * t0.e[5] + w.y * t1.e[5] + w.z * t2.e[5] + w.w * t3.e[5];
            e[6] = w.x * t0.e[6] + w.y * t1.e[6] + w.z * t2.e[6] + w.w * t3.e[6];
            e[7] = w.x * t0.e[7] + w.y * t1.e[7] + w.z * t2.e[7] + w.w * t3.e[7];
            e[8] = w.x * t0.e[8] + w.y * t1.e[8] + w.z * t2.e[8] + w.w * t3.e[8];
            var direct = direct_from_exitance(e, n);
            var indirect = w.x * t0.indirect + w.y * t1.indirect + w.z * t2.indirect + w.w * t3.indirect;

            let fallback = takes_fallback(receiver, total, upsampling);
            if FALLBACK == FALLBACK_INTERPOLATE_SHADED {
                let wb = weights.wb * safe_inverse(weights.wb.x + weights.wb.y + weights.wb.z + weights.wb.w);
                let shaded_direct = wb.x * coarse_direct[0] + wb.y * coarse_direct[1] + wb.z * coarse_direct[2] + wb.w * coarse_direct[3];
                let shaded_indirect = wb.x * t0.indirect + wb.y * t1.indirect + wb.z * t2.indirect + wb.w * t3.indirect;
                direct = select(direct, shaded_direct, fallback);
                indirect = select(indirect, shaded_indirect, fallback);
            }
            let albedo = textureLoad(display_albedo, pixel, 0).rgb;
            let radiance = final_radiance(pixel, receiver, albedo, direct + indirect);
            if inside {
                store_pixel(pixel, receiver, radiance, direct, indirect);
                if FALLBACK == FALLBACK_RESHADE && fallback {
                    let index = atomicAdd(&fallback_list.count, 1u);
                    fallback_list.pixels[index] = u32(pixel.x) | (u32(pixel.y) << 16u);
                    atomicMax(&fallback_list.groups_x, index / SHADE_GROUP + 1u);
                }
            }
        }
    }
}
