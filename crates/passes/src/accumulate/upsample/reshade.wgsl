// The reshade fallback of PG07 section 4.2: the display pixels that no coarse sample matched
// (listed by `upsample.wgsl`) shaded from scratch with the whole proxy list
// (`proxygi_core::shader::shade_point`), one thread per pixel, dispatched indirectly with the
// list's own workgroup count.
//
// Proxies are culled per workgroup against the box of its receiver points (`culled_sums` of
// cull.wgsl): the sums are those of the loop over every proxy, bit for bit. Without it the
// cost was pixels x proxies (1.5 s at 2,000 proxies on lavapipe, where the skipped proxies'
// code runs anyway, masked).

@group(1) @binding(0) var display_position: texture_2d<f32>;
@group(1) @binding(1) var display_normal_depth: texture_2d<f32>;
@group(1) @binding(2) var<storage, read> fallback_pixels: FallbackPixels;
@group(1) @binding(3) var direct_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(4) var indirect_out: texture_storage_2d<rgba32float, write>;

// `FallbackList` of `upsample.wgsl`, read only.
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
    // The dispatch covers the list, so count >= 1 here; the surplus threads shade the last
    // pixel again and store nothing.
    let count = fallback_pixels.count;
    let packed = fallback_pixels.pixels[min(id.x, count - 1u)];
    let texel = vec2<i32>(i32(packed & 0xffffu), i32(packed >> 16u));
    let p = textureLoad(display_position, texel, 0).xyz;
    let n = textureLoad(display_normal_depth, texel, 0).xyz;

    let sums = culled_sums(local, p, n, true);
    let shade = finish_shade(sums, n);
    if id.x < count {
        textureStore(direct_out, texel, vec4<f32>(shade.direct, 1.0));
        textureStore(indirect_out, texel, vec4<f32>(shade.indirect, 1.0));
    }
}
