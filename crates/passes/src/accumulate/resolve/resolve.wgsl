// The display-resolution resolve (PG07 section 4.2 and the final image): bilateral
// upsampling of the receiver buffer (eq. 11), direct shading with the display normal, the
// fallback of unmatched pixels, and the composite (albedo / pi, environment, tone map), in
// one compute pass that writes each display pixel once.
//
// One thread per receiver-buffer block: the k x k display pixels that interpolate the same
// 2x2 taps (`block_origin` in inputs.wgsl). The thread reads its four coarse samples once
// and loops over its pixels, so the coarse data costs 4 reads per k^2 pixels instead of 4
// per pixel, and each pixel reads only its own normal, depth and albedo. What is
// interpolated is the exitance e = O T and the sun's visibility O . u (`coarse_sample.wgsl`):
// interpolating them is interpolating O_p exactly (both are linear in O_p), and the pixel's
// direct term is then e . H(N_display), 27 multiply-adds, plus the sun's E max(0, N.d) (O . u).
// The indirect shading is interpolated as in PG07.
//
// Branch-free per pixel where it matters (lavapipe runs both sides of every branch): the
// fallback and background are pipeline constants, results are chosen with `select`.
// Fallback pixels (Reshade) are listed for `reshade.wgsl`, which shades them from scratch
// afterwards, overwriting what this pass stored for them. Each workgroup reserves one
// contiguous range of the list for its pixels (a (8k)^2 display region), so a reshade
// workgroup's 64 pixels come from one or two such regions and its culling box stays tight:
// appended pixel by pixel, concurrent workgroups interleaved their pixels across the screen.

@group(1) @binding(7) var<storage, read_write> fallback_list: FallbackList;

// Display pixels left to `reshade.wgsl`: the first three words are the indirect dispatch's
// workgroup counts (x grows with the list; y = z = 1), then the count and the pixels
// (x | y << 16). The header is reset from `LIST_HEADER` (mod.rs) every frame; `FallbackPixels`
// of `reshade.wgsl` reads the same layout (both checked by the layout test).
struct FallbackList {
    groups_x: atomic<u32>,
    groups_y: u32,
    groups_z: u32,
    count: atomic<u32>,
    pixels: array<u32>,
}

// The fallback pixels the workgroup's threads found, then where its range of the list starts.
var<workgroup> group_fallbacks: atomic<u32>;
var<workgroup> group_base: u32;

// A display pixel's own normal and depth and its eq. 11 weights against block b's taps.
struct PixelWeights {
    normal_depth: vec4<f32>,
    weights: BlockWeights,
    // The unnormalized weights' sum.
    total: f32,
}

fn pixel_weights(pixel: vec2<i32>, b: vec2<i32>, k: i32, u: Upsampling, nz: array<vec4<f32>, 4>) -> PixelWeights {
    let normal_depth = textureLoad(display_normal_depth, pixel, 0);
    let f = clamp(block_position(pixel, k, u.sample_offset) - vec2<f32>(b), vec2<f32>(0.0), vec2<f32>(1.0));
    let weights = block_weights(f, normal_depth.xyz, normal_depth.w, nz, u);
    return PixelWeights(normal_depth, weights, weights.w.x + weights.w.y + weights.w.z + weights.w.w);
}

@compute @workgroup_size(8, 8)
fn resolve(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    // Everything uniform is read here, outside the loop over the block's pixels.
    frame_composite = composite;
    let upsampling = upsampling();
    let sun = sun_light();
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
    let taps = array<CoarseTap, 4>(t0, t1, t2, t3);
    var fallbacks = 0u;
    for (var dy = 0; dy < k; dy++) {
        for (var dx = 0; dx < k; dx++) {
            let p = resolve_pixel(origin + vec2<i32>(dx, dy), display, b, k, upsampling, sun, taps);
            if p.inside {
                store_pixel(p.pixel, p.receiver, p.radiance, p.direct, p.indirect);
            }
            fallbacks += select(0u, 1u, p.inside && p.fallback);
        }
    }
    if FALLBACK == FALLBACK_RESHADE {
        list_fallbacks(b, origin, k, display, upsampling, nz, local, fallbacks);
    }
}

// A display pixel of block b resolved from the block's taps (display pixel `wanted`, clamped
// to the display to read it; `inside` whether it lies in it).
struct ResolvedPixel {
    pixel: vec2<i32>,
    inside: bool,
    receiver: bool,
    // Eq. 11's weights sum below the threshold (the fallback's pixels).
    fallback: bool,
    radiance: vec3<f32>,
    direct: vec3<f32>,
    indirect: vec3<f32>,
}

// Display pixel `wanted` of block b (scale k): eq. 11's weights against the taps, e and the
// indirect term interpolated, the direct term at the pixel's normal (or, under the
// interpolate-shaded fallback, the taps' shading where the weights fail), the composite.
fn resolve_pixel(
    wanted: vec2<i32>,
    display: vec2<i32>,
    b: vec2<i32>,
    k: i32,
    u: Upsampling,
    sun: SunLight,
    taps: array<CoarseTap, 4>,
) -> ResolvedPixel {
    let nz = array<vec4<f32>, 4>(
        vec4<f32>(taps[0].n, taps[0].z),
        vec4<f32>(taps[1].n, taps[1].z),
        vec4<f32>(taps[2].n, taps[2].z),
        vec4<f32>(taps[3].n, taps[3].z),
    );
    let inside = all(wanted >= vec2<i32>(0)) && all(wanted < display);
    let pixel = clamp(wanted, vec2<i32>(0), display - 1);
    let pw = pixel_weights(pixel, b, k, u, nz);
    let n = pw.normal_depth.xyz;
    let receiver = is_receiver(pw.normal_depth);
    let weights = pw.weights;
    let w = weights.w * safe_inverse(pw.total);
    let e = interpolated_exitance(w, taps[0].e, taps[1].e, taps[2].e, taps[3].e);
    var direct = direct_from_exitance(e, n, sun);
    var indirect = w.x * taps[0].indirect + w.y * taps[1].indirect + w.z * taps[2].indirect + w.w * taps[3].indirect;

    let fallback = takes_fallback(receiver, pw.total, u);
    if FALLBACK == FALLBACK_INTERPOLATE_SHADED {
        // The taps' own shading, bilinearly.
        let wb = weights.wb * safe_inverse(weights.wb.x + weights.wb.y + weights.wb.z + weights.wb.w);
        var shaded_direct = vec3<f32>(0.0);
        var shaded_indirect = vec3<f32>(0.0);
        for (var i = 0; i < 4; i++) {
            shaded_direct += wb[i] * direct_from_exitance(taps[i].e, taps[i].n, sun);
            shaded_indirect += wb[i] * taps[i].indirect;
        }
        direct = select(direct, shaded_direct, fallback);
        indirect = select(indirect, shaded_indirect, fallback);
    }
    let albedo = textureLoad(display_albedo, pixel, 0).rgb;
    let radiance = final_radiance(pixel, receiver, albedo, direct + indirect);
    return ResolvedPixel(pixel, inside, receiver, fallback, radiance, direct, indirect);
}

// The exitance interpolated with the normalized weights w of taps a, b, c, d.
fn interpolated_exitance(w: vec4<f32>, a: Exitance, b: Exitance, c: Exitance, d: Exitance) -> Exitance {
    var sky: array<vec3<f32>, 9>;
    sky[0] = w.x * a.sky[0] + w.y * b.sky[0] + w.z * c.sky[0] + w.w * d.sky[0];
    sky[1] = w.x * a.sky[1] + w.y * b.sky[1] + w.z * c.sky[1] + w.w * d.sky[1];
    sky[2] = w.x * a.sky[2] + w.y * b.sky[2] + w.z * c.sky[2] + w.w * d.sky[2];
    sky[3] = w.x * a.sky[3] + w.y * b.sky[3] + w.z * c.sky[3] + w.w * d.sky[3];
    sky[4] = w.x * a.sky[4] + w.y * b.sky[4] + w.z * c.sky[4] + w.w * d.sky[4];
    sky[5] = w.x * a.sky[5] + w.y * b.sky[5] + w.z * c.sky[5] + w.w * d.sky[5];
    sky[6] = w.x * a.sky[6] + w.y * b.sky[6] + w.z * c.sky[6] + w.w * d.sky[6];
    sky[7] = w.x * a.sky[7] + w.y * b.sky[7] + w.z * c.sky[7] + w.w * d.sky[7];
    sky[8] = w.x * a.sky[8] + w.y * b.sky[8] + w.z * c.sky[8] + w.w * d.sky[8];
    return Exitance(sky, w.x * a.sun + w.y * b.sun + w.z * c.sun + w.w * d.sun);
}

// Lists the thread's `count` fallback pixels in its workgroup's range of the list: the
// workgroup's total reserved once, each thread's share from its offset in it. The pixels are
// found again from their weights (only threads that have some loop). Call in uniform control
// flow from every invocation.
fn list_fallbacks(
    b: vec2<i32>,
    origin: vec2<i32>,
    k: i32,
    display: vec2<i32>,
    u: Upsampling,
    nz: array<vec4<f32>, 4>,
    local: u32,
    count: u32,
) {
    var next = atomicAdd(&group_fallbacks, count);
    workgroupBarrier();
    if local == 0u {
        let total = atomicLoad(&group_fallbacks);
        group_base = atomicAdd(&fallback_list.count, total);
        if total > 0u {
            atomicMax(&fallback_list.groups_x, (group_base + total - 1u) / SHADE_GROUP + 1u);
        }
    }
    next += workgroupUniformLoad(&group_base);
    if count == 0u {
        return;
    }
    for (var dy = 0; dy < k; dy++) {
        for (var dx = 0; dx < k; dx++) {
            let wanted = origin + vec2<i32>(dx, dy);
            let inside = all(wanted >= vec2<i32>(0)) && all(wanted < display);
            let pixel = clamp(wanted, vec2<i32>(0), display - 1);
            let pw = pixel_weights(pixel, b, k, u, nz);
            if inside && takes_fallback(is_receiver(pw.normal_depth), pw.total, u) {
                fallback_list.pixels[next] = u32(pixel.x) | (u32(pixel.y) << 16u);
                next += 1u;
            }
        }
    }
}
