// The display-resolution resolve's inputs (group 1, `Resolve::inputs_layout` in mod.rs) and
// the bilateral weights of PG07 eq. 11, shared by `resolve.wgsl`, `reshade.wgsl` and
// `resolve_weights.wgsl`.

@group(1) @binding(0) var<storage, read> coarse_samples: array<CoarseSample>;
@group(1) @binding(1) var display_normal_depth: texture_2d<f32>;
@group(1) @binding(2) var display_albedo: texture_2d<f32>;
@group(1) @binding(3) var display_position: texture_2d<f32>;
@group(1) @binding(4) var<uniform> composite: Composite;
@group(1) @binding(5) var env_image: texture_2d<f32>;
@group(1) @binding(6) var env_sampler: sampler;
// The receivers the coarse samples were accumulated at: N_i, z_i of eq. 11.
@group(1) @binding(8) var coarse_normal_depth: texture_2d<f32>;
// Binding 7 is the fallback list: written by `resolve.wgsl` (read_write, atomic), read by
// `reshade.wgsl` (read only, as the reshade's indirect dispatch also reads it).

const UPSAMPLE_BILINEAR: u32 = 1u;

// The fallback of unmatched display pixels (`Fallback`): 0 reshade from scratch, 1
// interpolate the shaded coarse results.
override FALLBACK: u32 = 0u;
const FALLBACK_RESHADE: u32 = 0u;
const FALLBACK_INTERPOLATE_SHADED: u32 = 1u;

// One receiver-buffer sample, unpacked from its `CoarseSample`.
struct CoarseTap {
    e: Exitance,
    indirect: vec3<f32>,
    n: vec3<f32>,
    // Eye-space depth z_i; 0 where the texel holds no receiver.
    z: f32,
}

// The receiver-buffer size in texels.
fn coarse_size() -> vec2<i32> {
    return vec2<i32>(textureDimensions(coarse_normal_depth));
}

// The sample at receiver texel `texel` (inside the buffer).
fn load_tap(texel: vec2<i32>) -> CoarseTap {
    let s = coarse_samples[u32(texel.y * coarse_size().x + texel.x)];
    let normal_depth = textureLoad(coarse_normal_depth, texel, 0);
    return CoarseTap(sample_exitance(s), sample_indirect(s), normal_depth.xyz, normal_depth.w);
}

// The normals and depths (xyz = N_i, w = z_i) of block b's four taps.
fn block_normal_depths(b: vec2<i32>) -> array<vec4<f32>, 4> {
    let t = block_texels(b);
    return array<vec4<f32>, 4>(
        textureLoad(coarse_normal_depth, t[0], 0),
        textureLoad(coarse_normal_depth, t[1], 0),
        textureLoad(coarse_normal_depth, t[2], 0),
        textureLoad(coarse_normal_depth, t[3], 0),
    );
}

// x^32 by five squarings (pow(0, 32) is undefined in WGSL).
fn pow32(x: f32) -> f32 {
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let x16 = x8 * x8;
    return x16 * x16;
}

// The weights of the 2x2 block (taps (0,0), (1,0), (0,1), (1,1)) at a display pixel.
struct BlockWeights {
    // Unnormalized w_i = w_i^b w_i^N w_i^z (PG07 eq. 11; w_i^b alone in bilinear mode).
    w: vec4<f32>,
    // The bilinear weights w_i^b, 0 for a tap without a receiver.
    wb: vec4<f32>,
}

// The upsampling's constants, read from `params` once per invocation (outside the resolve's
// loop over its pixels: see `frame_composite` in composite.wgsl).
struct Upsampling {
    // eps of eq. 11's depth weight as a fraction of z_p.
    depth_epsilon: f32,
    // Weight sum below which a pixel takes the fallback.
    fallback_threshold: f32,
    // Plain bilinear weights (the comparison mode).
    bilinear: bool,
    // Display pixels by which texel centres sit from (i + 1/2) k (`block_position`).
    sample_offset: f32,
}

fn upsampling() -> Upsampling {
    return Upsampling(
        params.depth_epsilon,
        params.fallback_threshold,
        params.upsample == UPSAMPLE_BILINEAR,
        params.sample_offset,
    );
}

// Eq. 11 at a display pixel of normal n and depth z whose block position is f in [0, 1]^2,
// against the taps' normals and depths `nz` (xyz = N_i, w = z_i). The depth weight is
// eps / (eps + |z_p - z_i|), eq. 11's times eps = depth_epsilon z_p, so that every factor
// lies in [0, 1] (the normalized interpolation is unchanged).
fn block_weights(f: vec2<f32>, n: vec3<f32>, z: f32, nz: array<vec4<f32>, 4>, u: Upsampling) -> BlockWeights {
    let eps = max(u.depth_epsilon * abs(z), 1e-6);
    let bilinear = vec4<f32>((1.0 - f.x) * (1.0 - f.y), f.x * (1.0 - f.y), (1.0 - f.x) * f.y, f.x * f.y);
    let has = vec4<f32>(
        select(0.0, 1.0, nz[0].w > 0.0),
        select(0.0, 1.0, nz[1].w > 0.0),
        select(0.0, 1.0, nz[2].w > 0.0),
        select(0.0, 1.0, nz[3].w > 0.0),
    );
    let wb = bilinear * has;
    let wn = vec4<f32>(
        pow32(max(dot(n, nz[0].xyz), 0.0)),
        pow32(max(dot(n, nz[1].xyz), 0.0)),
        pow32(max(dot(n, nz[2].xyz), 0.0)),
        pow32(max(dot(n, nz[3].xyz), 0.0)),
    );
    let wz = eps / (eps + abs(vec4<f32>(z) - vec4<f32>(nz[0].w, nz[1].w, nz[2].w, nz[3].w)));
    let w = select(wb * wn * wz, wb, u.bilinear);
    return BlockWeights(w, wb);
}

// Whether a display receiver with unnormalized weight sum `total` takes the fallback.
fn takes_fallback(receiver: bool, total: f32, u: Upsampling) -> bool {
    return receiver && select(total < u.fallback_threshold, total <= 0.0, u.bilinear);
}

// 1 / total, or 0 when total is 0.
fn safe_inverse(total: f32) -> f32 {
    return select(0.0, 1.0 / total, total > 0.0);
}

// The receiver-buffer block whose 2x2 taps a display pixel interpolates: receiver texel
// (i, j) is centred on display coordinates c_i = (i + 1/2) k + o (o = params.sample_offset),
// so display pixel x (centre x + 1/2) lies between taps floor(u) and floor(u) + 1 with
// u = (x + 1/2 - o)/k - 1/2, at fraction f = u - floor(u).
fn block_position(pixel: vec2<i32>, k: i32, o: f32) -> vec2<f32> {
    return (vec2<f32>(pixel) + 0.5 - o) / f32(k) - 0.5;
}

// Block b (taps b and b + 1, clamped to the buffer) serves the display pixels x with
// floor(u) = b: from ceil(k (b + 1/2) - 1/2 + o) on, k of them (k b + floor(k/2) for o = 0).
fn block_origin(b: vec2<i32>, k: i32, o: f32) -> vec2<i32> {
    return vec2<i32>(ceil(f32(k) * (vec2<f32>(b) + 0.5) - 0.5 + o));
}

// The four taps' texels of block b, clamped to the buffer.
fn block_texels(b: vec2<i32>) -> array<vec2<i32>, 4> {
    let last = coarse_size() - 1;
    return array<vec2<i32>, 4>(
        clamp(b, vec2<i32>(0), last),
        clamp(b + vec2<i32>(1, 0), vec2<i32>(0), last),
        clamp(b + vec2<i32>(0, 1), vec2<i32>(0), last),
        clamp(b + vec2<i32>(1, 1), vec2<i32>(0), last),
    );
}
