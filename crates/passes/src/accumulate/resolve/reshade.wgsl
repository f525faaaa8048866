// The reshade fallback of PG07 section 4.2: the display pixels that no coarse sample matched
// (listed by `resolve.wgsl`) shaded from scratch with the whole proxy list
// (`proxygi_core::shader::shade_point`) and composited, one thread per pixel, dispatched
// indirectly with the list's own workgroup count; it overwrites what the resolve stored for
// those pixels. Proxies are culled per workgroup against the box of its pixels' receiver
// points (`culled_sums` of `cull.wgsl`, shared with the tiled accumulation): the sums are
// those of the loop over every proxy, bit for bit. Without it the cost was pixels x proxies
// (1.5 s at 2,000 proxies on lavapipe, where the skipped proxies' code runs anyway, masked).
// Under adaptive sampling, pixels that a finer level of the pyramid resolved after the list
// was made are left out of the box and not stored, and a workgroup of only such pixels
// returns at once.

@group(1) @binding(7) var<storage, read> fallback_pixels: FallbackPixels;
// Per display pixel, the adaptive pyramid's finer level that resolved it (low byte; 0: none,
// and always 0 under uniform sampling): those pixels are not shaded again.
@group(1) @binding(9) var<storage, read> resolved_levels: array<u32>;

// How many of the workgroup's pixels are left to shade, then that count as read once.
var<workgroup> pending: atomic<u32>;
var<workgroup> group_pending: u32;

// `FallbackList` of `resolve.wgsl`, read only.
struct FallbackPixels {
    groups_x: u32,
    groups_y: u32,
    groups_z: u32,
    count: u32,
    pixels: array<u32>,
}

@compute @workgroup_size(SHADE_GROUP)
fn reshade(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    load_transfer(local);
    frame_composite = composite;
    // The dispatch covers the list, so count >= 1 here; the surplus threads shade the last
    // pixel again and store nothing.
    let count = fallback_pixels.count;
    let packed = fallback_pixels.pixels[min(id.x, count - 1u)];
    let texel = vec2<i32>(i32(packed & 0xffffu), i32(packed >> 16u));
    let width = textureDimensions(display_position).x;
    let resolved = (resolved_levels[u32(texel.y) * width + u32(texel.x)] & 0xffu) != 0u;
    let shaded = id.x < count && !resolved;
    atomicAdd(&pending, select(0u, 1u, shaded));
    workgroupBarrier();
    if local == 0u {
        group_pending = atomicLoad(&pending);
    }
    if workgroupUniformLoad(&group_pending) == 0u {
        return;
    }
    let position = textureLoad(display_position, texel, 0);
    let n = textureLoad(display_normal_depth, texel, 0).xyz;
    let sums = culled_sums(local, position.xyz, n, position.w, shaded);
    let shade = finish_shade(sums, position.xyz, n);
    let albedo = textureLoad(display_albedo, texel, 0).rgb;
    let radiance = final_radiance(texel, true, albedo, shade.direct + shade.indirect);
    if shaded {
        store_pixel(texel, true, radiance, shade.direct, shade.indirect);
    }
}
