// Bilateral upsampling to display resolution (PG07 section 4.2, eq. 11). Each display pixel
// interpolates the 2x2 block of receiver-buffer samples around it with the weights
// w_i = w_i^b w_i^N w_i^z: bilinear, (N_p . N_i)^32 (clamped at 0) and eps/(eps + |z_p - z_i|)
// (eq. 11's depth weight times eps, so that every factor lies in [0, 1]), normalized. As in
// PG07 it interpolates the occlusion vectors O_p and the indirect shading, then shades the
// direct term at display resolution with the display normal: O_p . Ltilde(N_display).
// Where the sum of the unnormalized weights is nearly zero (silhouettes) it falls back to
// shading from scratch with the whole proxy list (the pixel is appended to a list that the
// `reshade.wgsl` compute pass shades, so the other pixels never carry that code), or to
// interpolating the shaded coarse results. In bilinear mode the weights are w^b alone
// (samples without a receiver excluded).
//
// A compute pass, one thread per display pixel (see `load_transfer` in shade.wgsl for why),
// computing the interpolation and the shading without branches, then choosing with `select`
// what to store, once per output: SIMD software rasterizers such as lavapipe run both sides
// of every branch, so each store or fetch under a condition costs every pixel. The fallback
// is a pipeline constant for the same reason (one pipeline per fallback).

@group(1) @binding(0) var occlusion0: texture_2d<f32>;
@group(1) @binding(1) var occlusion1: texture_2d<f32>;
@group(1) @binding(2) var occlusion2: texture_2d<f32>;
@group(1) @binding(3) var occlusion3: texture_2d<f32>;
@group(1) @binding(4) var coarse_direct: texture_2d<f32>;
@group(1) @binding(5) var coarse_indirect: texture_2d<f32>;
@group(1) @binding(6) var coarse_normal_depth: texture_2d<f32>;
@group(1) @binding(7) var display_normal_depth: texture_2d<f32>;
@group(1) @binding(8) var<storage, read_write> fallback_list: FallbackList;
@group(1) @binding(9) var direct_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(10) var indirect_out: texture_storage_2d<rgba32float, write>;
// The four unnormalized weights of the 2x2 block (offsets (0,0), (1,0), (0,1), (1,1)).
@group(1) @binding(11) var weights_out: texture_storage_2d<rgba32float, write>;
// 1 where the fallback was taken.
@group(1) @binding(12) var fallback_out: texture_storage_2d<r32float, write>;

// Display pixels left to `reshade.wgsl`: the first three words are the indirect dispatch's
// workgroup counts (x grows with the list; y = z = 1), then the count and the pixels
// (x | y << 16). Keep in sync with `FallbackPixels` of `reshade.wgsl`.
struct FallbackList {
    groups_x: atomic<u32>,
    groups_y: u32,
    groups_z: u32,
    count: atomic<u32>,
    pixels: array<u32>,
}

const UPSAMPLE_BILINEAR: u32 = 1u;

// The fallback of unmatched display pixels (`Fallback`): 0 reshade from scratch, 1
// interpolate the shaded coarse results.
override FALLBACK: u32 = 0u;
const FALLBACK_INTERPOLATE_SHADED: u32 = 1u;

// x^32 by five squarings (pow(0, 32) is undefined in WGSL).
fn pow32(x: f32) -> f32 {
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let x16 = x8 * x8;
    return x16 * x16;
}

// One coarse sample of the 2x2 block: its texel, bilinear weight (0 without a receiver)
// and full weight.
struct Tap {
    texel: vec2<i32>,
    wb: f32,
    w: f32,
}

// The tap at `texel` with bilinear weight `bilinear` for a target of normal n and depth z.
fn tap(texel: vec2<i32>, bilinear: f32, n: vec3<f32>, z: f32, eps: f32) -> Tap {
    let sample = textureLoad(coarse_normal_depth, texel, 0);
    let wb = select(0.0, bilinear, is_receiver(sample));
    let wn = pow32(max(dot(n, sample.xyz), 0.0));
    let wz = eps / (eps + abs(z - sample.w));
    return Tap(texel, wb, select(wb * wn * wz, wb, params.upsample == UPSAMPLE_BILINEAR));
}

// O_p and the indirect shading (rgb), interpolated.
struct Interpolated {
    occlusion: array<f32, 16>,
    indirect: vec3<f32>,
}

// `acc` plus tap `t` with weight `wi`.
fn accumulate_tap(acc: Interpolated, t: Tap, wi: f32) -> Interpolated {
    let o = sh16_from_vec4(
        textureLoad(occlusion0, t.texel, 0),
        textureLoad(occlusion1, t.texel, 0),
        textureLoad(occlusion2, t.texel, 0),
        textureLoad(occlusion3, t.texel, 0),
    );
    return Interpolated(
        add16(acc.occlusion, scale16(wi, o)),
        acc.indirect + wi * textureLoad(coarse_indirect, t.texel, 0).xyz,
    );
}

// The shaded coarse results (direct, indirect) of tap `t` with weight `wi`, added to `acc`.
fn shaded_tap(acc: array<vec3<f32>, 2>, t: Tap, wi: f32) -> array<vec3<f32>, 2> {
    return array<vec3<f32>, 2>(
        acc[0] + wi * textureLoad(coarse_direct, t.texel, 0).xyz,
        acc[1] + wi * textureLoad(coarse_indirect, t.texel, 0).xyz,
    );
}

// 1 / total, or 0 when total is 0.
fn safe_inverse(total: f32) -> f32 {
    return select(0.0, 1.0 / total, total > 0.0);
}

@compute @workgroup_size(8, 8)
fn upsample(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    load_transfer(local);
    let size = textureDimensions(display_normal_depth);
    let texel = vec2<i32>(min(id.xy, size - 1u));
    let normal_depth = textureLoad(display_normal_depth, texel, 0);
    let n = normal_depth.xyz;
    let z = normal_depth.w;
    let eps = max(params.depth_epsilon * abs(z), 1e-6);
    // Receiver texel (i, j) is centred on display pixel coordinates (i + 1/2) * scale.
    let u = (vec2<f32>(texel) + 0.5) / f32(params.scale) - 0.5;
    let base = vec2<i32>(floor(u));
    let f = u - floor(u);
    let last = vec2<i32>(textureDimensions(coarse_normal_depth)) - 1;
    let t00 = tap(clamp(base, vec2<i32>(0), last), (1.0 - f.x) * (1.0 - f.y), n, z, eps);
    let t10 = tap(clamp(base + vec2<i32>(1, 0), vec2<i32>(0), last), f.x * (1.0 - f.y), n, z, eps);
    let t01 = tap(clamp(base + vec2<i32>(0, 1), vec2<i32>(0), last), (1.0 - f.x) * f.y, n, z, eps);
    let t11 = tap(clamp(base + vec2<i32>(1, 1), vec2<i32>(0), last), f.x * f.y, n, z, eps);
    let w = vec4<f32>(t00.w, t10.w, t01.w, t11.w);
    let total = w.x + w.y + w.z + w.w;
    let inv = safe_inverse(total);
    var acc = Interpolated(array<f32, 16>(), vec3<f32>(0.0));
    acc = accumulate_tap(acc, t00, t00.w * inv);
    acc = accumulate_tap(acc, t10, t10.w * inv);
    acc = accumulate_tap(acc, t01, t01.w * inv);
    acc = accumulate_tap(acc, t11, t11.w * inv);
    let direct = direct_irradiance(acc.occlusion, n);

    let receiver = is_receiver(normal_depth);
    let fallback = receiver
        && select(total < params.fallback_threshold, total <= 0.0, params.upsample == UPSAMPLE_BILINEAR);
    var shaded = array<vec3<f32>, 2>(vec3<f32>(0.0), vec3<f32>(0.0));
    if FALLBACK == FALLBACK_INTERPOLATE_SHADED {
        let wb_inv = safe_inverse(t00.wb + t10.wb + t01.wb + t11.wb);
        shaded = shaded_tap(shaded, t00, t00.wb * wb_inv);
        shaded = shaded_tap(shaded, t10, t10.wb * wb_inv);
        shaded = shaded_tap(shaded, t01, t01.wb * wb_inv);
        shaded = shaded_tap(shaded, t11, t11.wb * wb_inv);
    }
    // Reshade leaves fallback pixels at 0 until `reshade.wgsl` overwrites them.
    let direct_value = select(direct, shaded[0], fallback);
    let indirect_value = select(acc.indirect, shaded[1], fallback);
    let inside = all(id.xy < size);
    if !inside {
        return;
    }
    let zero = vec4<f32>(0.0);
    textureStore(direct_out, texel, select(zero, vec4<f32>(direct_value, 1.0), receiver));
    textureStore(indirect_out, texel, select(zero, vec4<f32>(indirect_value, 1.0), receiver));
    textureStore(weights_out, texel, select(zero, w, receiver));
    textureStore(fallback_out, texel, vec4<f32>(select(0.0, 1.0, fallback), 0.0, 0.0, 0.0));
    if FALLBACK != FALLBACK_INTERPOLATE_SHADED && fallback {
        let index = atomicAdd(&fallback_list.count, 1u);
        fallback_list.pixels[index] = u32(texel.x) | (u32(texel.y) << 16u);
        atomicMax(&fallback_list.groups_x, index / SHADE_GROUP + 1u);
    }
}
