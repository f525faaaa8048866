// Bilateral upsampling to display resolution (PG07 section 4.2, eq. 11). Each display pixel
// interpolates the 2x2 block of receiver-buffer samples around it with the weights
// w_i = w_i^b w_i^N w_i^z: bilinear, (N_p . N_i)^32 (clamped at 0) and eps/(eps + |z_p - z_i|)
// (eq. 11's depth weight times eps, so that every factor lies in [0, 1]), normalized. As in
// PG07 it interpolates the occlusion vectors O_p and the indirect shading, then shades the
// direct term at display resolution with the display normal: O_p . Ltilde(N_display).
// Where the sum of the unnormalized weights is nearly zero (silhouettes) it falls back to
// shading from scratch with the whole proxy list, or to interpolating the shaded coarse
// results. In bilinear mode the weights are w^b alone (samples without a receiver excluded).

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
    let a = textureLoad(occlusion0, t, 0);
    let b = textureLoad(occlusion1, t, 0);
    let c = textureLoad(occlusion2, t, 0);
    let d = textureLoad(occlusion3, t, 0);
    return array<f32, 16>(a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w, c.x, c.y, c.z, c.w, d.x, d.y, d.z, d.w);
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
    var texels: array<vec2<i32>, 4>;
    var w = vec4<f32>(0.0);
    var wb = vec4<f32>(0.0);
    for (var i = 0u; i < 4u; i++) {
        let offset = vec2<u32>(i & 1u, i >> 1u);
        let t = clamp(base + vec2<i32>(offset), vec2<i32>(0), last);
        texels[i] = t;
        if textureLoad(coarse_position, t, 0).w <= 0.0 {
            continue;
        }
        let fx = select(1.0 - f.x, f.x, offset.x == 1u);
        let fy = select(1.0 - f.y, f.y, offset.y == 1u);
        wb[i] = fx * fy;
        if params.upsample == UPSAMPLE_BILINEAR {
            w[i] = wb[i];
        } else {
            let sample = textureLoad(coarse_normal_depth, t, 0);
            let wn = pow32(max(dot(n, sample.xyz), 0.0));
            let wz = eps / (eps + abs(z - sample.w));
            w[i] = wb[i] * wn * wz;
        }
    }
    let total = w.x + w.y + w.z + w.w;
    let fallback = select(total < params.fallback_threshold, total <= 0.0, params.upsample == UPSAMPLE_BILINEAR);
    if !fallback {
        var occlusion: array<f32, 16>;
        var indirect = vec3<f32>(0.0);
        for (var i = 0u; i < 4u; i++) {
            let wi = w[i] / total;
            if wi == 0.0 {
                continue;
            }
            let o = load_occlusion(texels[i]);
            for (var k = 0u; k < 16u; k++) {
                occlusion[k] += wi * o[k];
            }
            indirect += wi * textureLoad(coarse_indirect, texels[i], 0).xyz;
        }
        return Upsampled(vec4<f32>(direct_irradiance(occlusion, n), 1.0), vec4<f32>(indirect, 1.0), w, 0.0);
    }
    if params.fallback == FALLBACK_INTERPOLATE_SHADED {
        let wb_total = wb.x + wb.y + wb.z + wb.w;
        var direct = vec3<f32>(0.0);
        var indirect = vec3<f32>(0.0);
        for (var i = 0u; i < 4u; i++) {
            if wb[i] > 0.0 {
                let wi = wb[i] / wb_total;
                direct += wi * textureLoad(coarse_direct, texels[i], 0).xyz;
                indirect += wi * textureLoad(coarse_indirect, texels[i], 0).xyz;
            }
        }
        return Upsampled(vec4<f32>(direct, 1.0), vec4<f32>(indirect, 1.0), w, 1.0);
    }
    let shade = shade_from_scratch(position.xyz, n);
    return Upsampled(vec4<f32>(shade.direct, 1.0), vec4<f32>(shade.indirect, 1.0), w, 1.0);
}
