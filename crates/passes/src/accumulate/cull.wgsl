// Per-workgroup proxy culling for the compute passes that loop over the proxy list themselves
// (the tiled accumulation and the reshade fallback): what engines do for capsule shadows.
//
// The SHADE_GROUP invocations of a workgroup bound their receiver points with a box (with
// workgroup atomics), then test the proxies against it SHADE_GROUP at a time, one each: does the
// shadow sphere of influence (eta_s r, PG07 section 4.1) reach the box, and does the indirect
// one (eta_i r)? The survivors of a chunk form two bit masks that every invocation walks in
// index order, the shadow terms over the first, the indirect terms over the second, so each
// receiver's sums are those of `shade_point`'s loop over every proxy, bit for bit (a proxy
// that reaches no point of the box passes no point's coverage oracle; the log and indirect
// sums are separate, so summing them in two loops changes neither), and the cost is
// proportional to the (workgroup, proxy) pairs that touch, per term, instead of points x
// proxies. Needs `shade.wgsl` (SHADE_GROUP, `add_shadow`, `add_indirect`). SHADE_GROUP must be
// 64: a chunk's mask is two words.

// The box of the workgroup's receiver points as order-preserving keys of f32 (`order_key`):
// the maxima of the keys of -p (x, y, z: the box's low corner) and of p (the high corner).
// Zero-initialized, and every invocation contributes, so zero is never the result.
var<workgroup> box_keys: array<atomic<u32>, 6>;
// The survivor masks being built (word w: bit j is proxy first + 32 w + j; words 0-1 for the
// shadow spheres, 2-3 for the indirect ones), and the finished ones, read back with
// `workgroupUniformLoad` (`cull_chunk`).
var<workgroup> reach_masks: array<atomic<u32>, 4>;
var<workgroup> kept_masks: vec4<u32>;

// Relative slack of the culling test, far above f32 rounding: a culled proxy must miss every
// receiver point of the box by more than rounding.
const CULL_SLACK: f32 = 1e-4;
// Half-width of the empty box's inverted bounds (points that are not receivers do not count).
const NO_POINT: f32 = 1e30;

// The workgroup's box of receiver points and the culling radius factors (with the slack) of
// the shadow and indirect spheres, 0 where that term is not accumulated.
struct CullBounds {
    lo: vec3<f32>,
    hi: vec3<f32>,
    eta_shadow: f32,
    eta_indirect: f32,
}

// A u32 that orders as the f32 `f` does (for finite f): the sign bit set on positive
// floats, every bit flipped on negative ones.
fn order_key(f: f32) -> u32 {
    let u = bitcast<u32>(f);
    return select(u | 0x80000000u, ~u, (u & 0x80000000u) != 0u);
}

// The f32 of `order_key`'s result.
fn key_float(k: u32) -> f32 {
    return bitcast<f32>(select(~k, k & 0x7fffffffu, (k & 0x80000000u) != 0u));
}

// The box of the workgroup's points `p` where `counted`. Call in uniform control flow from
// every invocation. Six workgroup atomics per invocation and one barrier: the tree reduction
// it replaces took six barriers, and on lavapipe its `if local < half` steps ran for every
// lane, gathering from workgroup memory (a quarter of the tiled pass without proxies at
// 256^2; the atomics made the pass without proxies 7-10% faster there). A box without points is inverted and every proxy's distance to
// it is huge (or, where `clamp` takes the median, zero: the proxy is kept, which is merely
// slower).
fn workgroup_bounds(p: vec3<f32>, counted: bool, c: ProxyConstants) -> CullBounds {
    let lo = select(vec3<f32>(NO_POINT), p, counted);
    let hi = select(vec3<f32>(-NO_POINT), p, counted);
    atomicMax(&box_keys[0], order_key(-lo.x));
    atomicMax(&box_keys[1], order_key(-lo.y));
    atomicMax(&box_keys[2], order_key(-lo.z));
    atomicMax(&box_keys[3], order_key(hi.x));
    atomicMax(&box_keys[4], order_key(hi.y));
    atomicMax(&box_keys[5], order_key(hi.z));
    workgroupBarrier();
    let box_lo = -vec3<f32>(
        key_float(atomicLoad(&box_keys[0])),
        key_float(atomicLoad(&box_keys[1])),
        key_float(atomicLoad(&box_keys[2])),
    );
    let box_hi = vec3<f32>(
        key_float(atomicLoad(&box_keys[3])),
        key_float(atomicLoad(&box_keys[4])),
        key_float(atomicLoad(&box_keys[5])),
    );
    let slack = 1.0 + CULL_SLACK;
    return CullBounds(
        box_lo,
        box_hi,
        select(0.0, c.eta_shadow * slack, c.log_needed),
        select(0.0, c.eta_indirect * slack, c.indirect_on),
    );
}

// The survivor masks of proxies `first .. first + SHADE_GROUP`: xy those whose shadow spheres
// reach the box, zw those whose indirect spheres do. Call in uniform control flow. The masks
// are workgroup-uniform, and read with `workgroupUniformLoad` so that compilers know it: on a
// GPU the loops over their bits are then uniform branches and the survivors' loads scalar
// loads (lavapipe, which masks every loop, measured the same either way).
fn cull_chunk(local: u32, first: u32, bounds: CullBounds) -> vec4<u32> {
    let i = first + local;
    let sphere = proxies[min(i, params.proxy_count - 1u)].center_radius;
    let distance = length(sphere.xyz - clamp(sphere.xyz, bounds.lo, bounds.hi));
    let exists = i < params.proxy_count;
    let bit = 1u << (local % 32u);
    atomicOr(&reach_masks[local / 32u], select(0u, bit, exists && distance < bounds.eta_shadow * sphere.w));
    atomicOr(&reach_masks[2u + local / 32u], select(0u, bit, exists && distance < bounds.eta_indirect * sphere.w));
    workgroupBarrier();
    if local == 0u {
        kept_masks = vec4<u32>(
            atomicExchange(&reach_masks[0], 0u),
            atomicExchange(&reach_masks[1], 0u),
            atomicExchange(&reach_masks[2], 0u),
            atomicExchange(&reach_masks[3], 0u),
        );
    }
    return workgroupUniformLoad(&kept_masks);
}

// The lowest set bit of the 64-bit mask m (low word x), and m without it: one loop walks both
// words (on lavapipe every loop costs at least one pass, masked, even with nothing to do).
fn lowest_bit(m: vec2<u32>) -> u32 {
    return select(32u + firstTrailingBit(m.y), firstTrailingBit(m.x), m.x != 0u);
}

fn without_lowest_bit(m: vec2<u32>) -> vec2<u32> {
    return select(vec2<u32>(0u, m.y & (m.y - 1u)), vec2<u32>(m.x & (m.x - 1u), m.y), m.x != 0u);
}

// `shade_point`'s sums at the point p (normal n) over the proxies that reach the workgroup's
// box of points, in index order: `no_proxies`, then per chunk `add_shadow` over the shadow
// survivors and `add_indirect` over the indirect ones (shade.wgsl), so each loop body computes
// one term, and the indirect one only for the proxies whose smaller indirect sphere reaches
// the box (10-15% faster than one loop computing both, on lavapipe). `object`: p's object id (position.w). `counted`: whether p is a receiver point the box must contain. Call in uniform
// control flow from every invocation of the workgroup.
fn culled_sums(local: u32, p: vec3<f32>, n: vec3<f32>, object: f32, counted: bool) -> ShadeSums {
    let c = proxy_constants();
    let bounds = workgroup_bounds(p, counted, c);
    var sums = no_proxies();
    for (var first = 0u; first < params.proxy_count; first += SHADE_GROUP) {
        let kept = cull_chunk(local, first, bounds);
        for (var m = kept.xy; any(m != vec2<u32>(0u)); m = without_lowest_bit(m)) {
            sums = add_shadow(sums, p, n, object, proxies[first + lowest_bit(m)], c);
        }
        for (var m = kept.zw; any(m != vec2<u32>(0u)); m = without_lowest_bit(m)) {
            sums = add_indirect(sums, p, n, object, first + lowest_bit(m), c);
        }
    }
    return sums;
}
