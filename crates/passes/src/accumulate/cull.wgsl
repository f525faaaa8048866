// Per-workgroup proxy culling for the compute passes that loop over the proxy list themselves
// (the tiled accumulation and the reshade fallback): what engines do for capsule shadows.
//
// The SHADE_GROUP invocations of a workgroup bound their receiver points with a box (reduced in
// workgroup memory), then test the proxies against it SHADE_GROUP at a time, one each: does the
// larger sphere of influence (eta r, PG07 section 4.1) reach the box? The survivors of a chunk
// form a bit mask that every invocation walks in index order, so each receiver's sums are those
// of `shade_point`'s loop over every proxy, bit for bit (a proxy that reaches no point of the
// box passes no point's coverage oracle), and the cost is proportional to the (workgroup,
// proxy) pairs that touch instead of points x proxies. Needs `shade.wgsl` (SHADE_GROUP,
// `add_proxy`). SHADE_GROUP must be 64: a chunk's mask is two words.

var<workgroup> box_lo: array<vec3<f32>, SHADE_GROUP>;
var<workgroup> box_hi: array<vec3<f32>, SHADE_GROUP>;
// Survivor masks (bit j of word j / 32: proxy first + j survives), a ring of three so that one
// barrier per chunk suffices (`cull_chunk`).
var<workgroup> reach_masks: array<array<atomic<u32>, 2>, 3>;

// Relative slack of the culling test, far above f32 rounding: a culled proxy must miss every
// receiver point of the box by more than rounding.
const CULL_SLACK: f32 = 1e-4;
// Half-width of the empty box's inverted bounds (points that are not receivers do not count).
const NO_POINT: f32 = 1e30;

// The workgroup's box of receiver points and the culling radius factor.
struct CullBounds {
    lo: vec3<f32>,
    hi: vec3<f32>,
    eta: f32,
}

// The box of the workgroup's points `p` where `counted`. Call in uniform control flow from
// every invocation (`local` = local_invocation_index). A box without points is inverted and
// every proxy's distance to it is huge (or, where `clamp` takes the median, zero: the proxy
// is kept, which is merely slower).
fn workgroup_bounds(local: u32, p: vec3<f32>, counted: bool) -> CullBounds {
    box_lo[local] = select(vec3<f32>(NO_POINT), p, counted);
    box_hi[local] = select(vec3<f32>(-NO_POINT), p, counted);
    for (var half = SHADE_GROUP / 2u; half > 0u; half /= 2u) {
        workgroupBarrier();
        if local < half {
            box_lo[local] = min(box_lo[local], box_lo[local + half]);
            box_hi[local] = max(box_hi[local], box_hi[local + half]);
        }
    }
    workgroupBarrier();
    return CullBounds(box_lo[0], box_hi[0], max(params.eta_shadow, params.eta_indirect) * (1.0 + CULL_SLACK));
}

// The survivor mask of proxies `first .. first + SHADE_GROUP` (`first` = k SHADE_GROUP for
// chunk k = 0, 1, 2, ... in turn). Call in uniform control flow. Chunk k fills ring slot k % 3
// (zero-initialized workgroup memory for k = 0, 1) and invocation 0 clears slot (k + 1) % 3
// for the next chunk: that slot's readers read it in chunk k - 2, before chunk k - 1's barrier,
// and its next writers write after this chunk's barrier.
fn cull_chunk(local: u32, first: u32, bounds: CullBounds) -> vec2<u32> {
    let chunk = first / SHADE_GROUP;
    let slot = chunk % 3u;
    let i = first + local;
    let sphere = proxies[min(i, params.proxy_count - 1u)].center_radius;
    let reaches = i < params.proxy_count
        && length(sphere.xyz - clamp(sphere.xyz, bounds.lo, bounds.hi)) < bounds.eta * sphere.w;
    atomicOr(&reach_masks[slot][local / 32u], select(0u, 1u << (local % 32u), reaches));
    if local == 0u {
        let next = (chunk + 1u) % 3u;
        atomicStore(&reach_masks[next][0], 0u);
        atomicStore(&reach_masks[next][1], 0u);
    }
    workgroupBarrier();
    return vec2<u32>(atomicLoad(&reach_masks[slot][0]), atomicLoad(&reach_masks[slot][1]));
}

// `shade_point`'s sums at the point p (normal n) over the proxies that reach the workgroup's
// box of points, in index order: `no_proxies` and `add_proxy` (shade.wgsl) over the
// survivors only. `counted`: whether p is a receiver point the box must contain. Call in
// uniform control flow from every invocation of the workgroup.
fn culled_sums(local: u32, p: vec3<f32>, n: vec3<f32>, counted: bool) -> ShadeSums {
    let bounds = workgroup_bounds(local, p, counted);
    var sums = no_proxies();
    for (var first = 0u; first < params.proxy_count; first += SHADE_GROUP) {
        let kept = cull_chunk(local, first, bounds);
        for (var m = kept.x; m != 0u; m &= m - 1u) {
            sums = add_proxy(sums, p, n, proxies[first + firstTrailingBit(m)]);
        }
        for (var m = kept.y; m != 0u; m &= m - 1u) {
            sums = add_proxy(sums, p, n, proxies[first + 32u + firstTrailingBit(m)]);
        }
    }
    return sums;
}
