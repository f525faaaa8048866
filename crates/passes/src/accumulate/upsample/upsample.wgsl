// Bilateral upsampling to display resolution (PG07 section 4.2, eq. 11). Each display pixel
// interpolates the 2x2 block of receiver-buffer samples around it with the weights
// w_i = w_i^b w_i^N w_i^z: bilinear, (N_p . N_i)^32 (clamped at 0) and eps/(eps + |z_p - z_i|)
// (eq. 11's depth weight times eps, so that every factor lies in [0, 1]), normalized. As in
// PG07 it interpolates the occlusion vectors O_p and the indirect shading, then shades the
// direct term at display resolution with the display normal: O_p . Ltilde(N_display).
// Where the sum of the unnormalized weights is nearly zero (silhouettes) it falls back to
// shading from scratch with the whole proxy list (the pixel is appended to a list that the
// `reshade.wgsl` compute pass shades, so the other pixels never carry that code), or to
// interpolating the shaded coarse results. In bilinear mode the weights are w^b alone (samples without a receiver excluded).

@group(1) @binding(0) var occlusion0: texture_2d<f32>;
@group(1) @binding(1) var occlusion1: texture_2d<f32>;
@group(1) @binding(2) var occlusion2: texture_2d<f32>;
@group(1) @binding(3) var occlusion3: texture_2d<f32>;
@group(1) @binding(4) var coarse_direct: texture_2d<f32>;
@group(1) @binding(5) var coarse_indirect: texture_2d<f32>;
@group(1) @binding(6) var coarse_position: texture_2d<f32>;
@group(1) @binding(7) var coarse_normal_depth: texture_2d<f32>;
@group(1) @binding(8) var display_position: texture_2d<f32>;
@group(1) @binding(9) var display_normal_depth: texture_2d<f32>;
@group(1) @binding(10) var<storage, read_write> fallback_list: FallbackList;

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

// Threads per workgroup of `reshade.wgsl`.
const RESHADE_GROUP: u32 = 64u;

const UPSAMPLE_BILINEAR: u32 = 1u;
const FALLBACK_INTERPOLATE_SHADED: u32 = 1u;

struct Upsampled {
    // Direct irradiance (rgb), a = 1 where a receiver exists.
    @location(0) direct: vec4<f32>,
    // Indirect irradiance (rgb), a = 1 where a receiver exists.
    @location(1) indirect: vec4<f32>,
    // The four unnormalized weights of the 2x2 block (offsets (0,0), (1,0), (0,1), (1,1)).
    @location(2) weights: vec4<f32>,
    // 1 where the fallback was taken.
    @location(3) fallback: f32,
}

// x^32 by five squarings (pow(0, 32) is undefined in WGSL).
fn pow32(x: f32) -> f32 {
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let x16 = x8 * x8;
    return x16 * x16;
}

fn load_occlusion(t: vec2<i32>) -> array<f32, 16> {
    return sh16_from_vec4(
        textureLoad(occlusion0, t, 0),
        textureLoad(occlusion1, t, 0),
        textureLoad(occlusion2, t, 0),
        textureLoad(occlusion3, t, 0),
    );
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
    if textureLoad(coarse_position, texel, 0).w <= 0.0 {
        return Tap(texel, 0.0, 0.0);
    }
    if params.upsample == UPSAMPLE_BILINEAR {
        return Tap(texel, bilinear, bilinear);
    }
    let sample = textureLoad(coarse_normal_depth, texel, 0);
    let wn = pow32(max(dot(n, sample.xyz), 0.0));
    let wz = eps / (eps + abs(z - sample.w));
    return Tap(texel, bilinear, bilinear * wn * wz);
}

// O_p and the indirect shading (rgb) interpolated with the
// normalized weights of the taps.
struct Interpolated {
    occlusion: array<f32, 16>,
    indirect: vec3<f32>,
}

fn accumulate_tap(acc: Interpolated, t: Tap, total: f32) -> Interpolated {
    if t.w <= 0.0 {
        return acc;
    }
    let wi = t.w / total;
    return Interpolated(
        add16(acc.occlusion, scale16(wi, load_occlusion(t.texel))),
        acc.indirect + wi * textureLoad(coarse_indirect, t.texel, 0).xyz,
    );
}

// The shaded coarse results interpolated with the bilinear weights of the taps.
fn shaded_tap(acc: array<vec3<f32>, 2>, t: Tap, total: f32) -> array<vec3<f32>, 2> {
    if t.wb <= 0.0 {
        return acc;
    }
    let wi = t.wb / total;
    return array<vec3<f32>, 2>(
        acc[0] + wi * textureLoad(coarse_direct, t.texel, 0).xyz,
        acc[1] + wi * textureLoad(coarse_indirect, t.texel, 0).xyz,
    );
}

@fragment
fn fs(@builtin(position) frag: vec4<f32>) -> Upsampled {
    let texel = vec2<i32>(frag.xy);
    let position = textureLoad(display_position, texel, 0);
    if position.w <= 0.0 {
        return Upsampled(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0), 0.0);
    }
    let normal_depth = textureLoad(display_normal_depth, texel, 0);
    let n = normal_depth.xyz;
    let z = normal_depth.w;
    let eps = max(params.depth_epsilon * abs(z), 1e-6);
    // Receiver texel (i, j) is centred on display pixel coordinates (i + 1/2) * scale.
    let u = frag.xy / f32(params.scale) - 0.5;
    let base = vec2<i32>(floor(u));
    let f = u - floor(u);
    let last = vec2<i32>(textureDimensions(coarse_position)) - 1;
    let t00 = tap(clamp(base, vec2<i32>(0), last), (1.0 - f.x) * (1.0 - f.y), n, z, eps);
    let t10 = tap(clamp(base + vec2<i32>(1, 0), vec2<i32>(0), last), f.x * (1.0 - f.y), n, z, eps);
    let t01 = tap(clamp(base + vec2<i32>(0, 1), vec2<i32>(0), last), (1.0 - f.x) * f.y, n, z, eps);
    let t11 = tap(clamp(base + vec2<i32>(1, 1), vec2<i32>(0), last), f.x * f.y, n, z, eps);
    let w = vec4<f32>(t00.w, t10.w, t01.w, t11.w);
    let total = w.x + w.y + w.z + w.w;
    let fallback = select(total < params.fallback_threshold, total <= 0.0, params.upsample == UPSAMPLE_BILINEAR);
    if !fallback {
        var acc = Interpolated(array<f32, 16>(), vec3<f32>(0.0));
        acc = accumulate_tap(acc, t00, total);
        acc = accumulate_tap(acc, t10, total);
        acc = accumulate_tap(acc, t01, total);
        acc = accumulate_tap(acc, t11, total);
        return Upsampled(vec4<f32>(direct_irradiance(acc.occlusion, n), 1.0), vec4<f32>(acc.indirect, 1.0), w, 0.0);
    }
    if params.fallback == FALLBACK_INTERPOLATE_SHADED {
        let wb_total = t00.wb + t10.wb + t01.wb + t11.wb;
        var acc = array<vec3<f32>, 2>(vec3<f32>(0.0), vec3<f32>(0.0));
        acc = shaded_tap(acc, t00, wb_total);
        acc = shaded_tap(acc, t10, wb_total);
        acc = shaded_tap(acc, t01, wb_total);
        acc = shaded_tap(acc, t11, wb_total);
        return Upsampled(vec4<f32>(acc[0], 1.0), vec4<f32>(acc[1], 1.0), w, 1.0);
    }
    let index = atomicAdd(&fallback_list.count, 1u);
    fallback_list.pixels[index] = u32(texel.x) | (u32(texel.y) << 16u);
    atomicMax(&fallback_list.groups_x, index / RESHADE_GROUP + 1u);
    return Upsampled(vec4<f32>(0.0), vec4<f32>(0.0), w, 1.0);
}
