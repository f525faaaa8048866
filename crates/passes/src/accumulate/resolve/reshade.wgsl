// The reshade fallback of PG07 section 4.2: the display pixels that no coarse sample matched
// (listed by `resolve.wgsl`) shaded from scratch with the whole proxy list
// (`proxygi_core::shader::shade_point`) and composited, one thread per pixel, dispatched
// indirectly with the list's own workgroup count; it overwrites what the resolve stored for
// those pixels.
//
// Proxies are culled per workgroup: the threads bound their receiver points with a box, test
// the proxies against it 64 at a time (one each: does the larger sphere of influence reach
// the box?) and then loop over the survivors only, in index order, so the sums are those of
// the loop over every proxy, bit for bit. Without it the cost was pixels x proxies (1.5 s at
// 2,000 proxies on lavapipe, where the skipped proxies' code runs anyway, masked).

@group(1) @binding(7) var<storage, read> fallback_pixels: FallbackPixels;

// `FallbackList` of `resolve.wgsl`, read only.
struct FallbackPixels {
    groups_x: u32,
    groups_y: u32,
    groups_z: u32,
    count: u32,
    pixels: array<u32>,
}

// The workgroup's bounding box of receiver points (reduced in place), the chunk's test
// results and survivors.
var<workgroup> box_lo: array<vec3<f32>, SHADE_GROUP>;
var<workgroup> box_hi: array<vec3<f32>, SHADE_GROUP>;
var<workgroup> reaches: array<bool, SHADE_GROUP>;
var<workgroup> survivors: array<u32, SHADE_GROUP>;
var<workgroup> survivor_count: u32;

// Relative slack of the culling test, far above f32 rounding: a culled proxy must miss every
// receiver point of the box by more than rounding.
const CULL_SLACK: f32 = 1e-4;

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

    box_lo[local] = p;
    box_hi[local] = p;
    for (var half = SHADE_GROUP / 2u; half > 0u; half /= 2u) {
        workgroupBarrier();
        if local < half {
            box_lo[local] = min(box_lo[local], box_lo[local + half]);
            box_hi[local] = max(box_hi[local], box_hi[local + half]);
        }
    }
    workgroupBarrier();
    let lo = box_lo[0];
    let hi = box_hi[0];
    let eta = max(params.eta_shadow, params.eta_indirect) * (1.0 + CULL_SLACK);

    var sums = no_proxies();
    for (var first = 0u; first < params.proxy_count; first += SHADE_GROUP) {
        let i = first + local;
        let sphere = proxies[min(i, params.proxy_count - 1u)].center_radius;
        reaches[local] = i < params.proxy_count && length(sphere.xyz - clamp(sphere.xyz, lo, hi)) < eta * sphere.w;
        workgroupBarrier();
        if local == 0u {
            var kept = 0u;
            for (var j = 0u; j < SHADE_GROUP; j++) {
                if reaches[j] {
                    survivors[kept] = first + j;
                    kept++;
                }
            }
            survivor_count = kept;
        }
        let kept = workgroupUniformLoad(&survivor_count);
        for (var s = 0u; s < kept; s++) {
            sums = add_proxy(sums, p, n, proxies[survivors[s]]);
        }
        workgroupBarrier();
    }
    let shade = finish_shade(sums, n);
    let albedo = textureLoad(display_albedo, texel, 0).rgb;
    let radiance = final_radiance(texel, true, albedo, shade.direct + shade.indirect);
    if id.x < count {
        store_pixel(texel, true, radiance, shade.direct, shade.indirect);
    }
}
