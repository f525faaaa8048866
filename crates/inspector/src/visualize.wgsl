// The inspector's "visualize" pass: maps one texel of a pipeline buffer to a display
// colour, texel for texel (the target has the source's size).
//
// Keep `Params` in sync with `GpuParams` in visualize.rs, and the colour maps in sync with
// colormap.rs (a GPU test compares them).

struct Params {
    // 0..3: that channel through `colormap`; 4: RGB, each channel range-mapped.
    channel: u32,
    // 0 grey, 1 viridis, 2 turbo, 3 diverging.
    colormap: u32,
    // RGB mode only: 1 when the source holds linear values (sRGB-encode them), 0 when it
    // already holds display values.
    encode_srgb: u32,
    _pad: u32,
    range_min: f32,
    range_max: f32,
    _pad2: vec2<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var src_float: texture_2d<f32>;
@group(0) @binding(2) var src_depth: texture_depth_2d;
@group(0) @binding(3) var src_uint: texture_2d<u32>;
@group(0) @binding(4) var src_sint: texture_2d<i32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the target: (-1,-1), (3,-1), (-1,3).
    let x = f32(i32(index & 1u) * 4 - 1);
    let y = f32(i32(index >> 1u) * 4 - 1);
    return vec4<f32>(x, y, 0.0, 1.0);
}

fn viridis(t: f32) -> vec3<f32> {
    let c0 = vec3<f32>(0.2777273272234177, 0.005407344544966578, 0.3340998053353061);
    let c1 = vec3<f32>(0.1050930431085774, 1.404613529898575, 1.384590162594685);
    let c2 = vec3<f32>(-0.3308618287255563, 0.214847559468213, 0.09509516302823659);
    let c3 = vec3<f32>(-4.634230498983486, -5.799100973351585, -19.33244095627987);
    let c4 = vec3<f32>(6.228269936347081, 14.17993336680509, 56.69055260068105);
    let c5 = vec3<f32>(4.776384997670288, -13.74514537774601, -65.35303263337234);
    let c6 = vec3<f32>(-5.435455855934631, 4.645852612178535, 26.3124352495832);
    return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
}

fn turbo(t: f32) -> vec3<f32> {
    let r4 = vec4<f32>(0.13572138, 4.61539260, -42.66032258, 132.13108234);
    let g4 = vec4<f32>(0.09140261, 2.19418839, 4.84296658, -14.18503333);
    let b4 = vec4<f32>(0.10667330, 12.64194608, -60.58204836, 110.36276771);
    let r2 = vec2<f32>(-152.94239396, 59.28637943);
    let g2 = vec2<f32>(4.27729857, 2.82956604);
    let b2 = vec2<f32>(-89.90310912, 27.34824973);
    let v4 = vec4<f32>(1.0, t, t * t, t * t * t);
    let v2 = v4.zw * v4.z;
    return vec3<f32>(dot(v4, r4) + dot(v2, r2), dot(v4, g4) + dot(v2, g2), dot(v4, b4) + dot(v2, b2));
}

fn diverging(t: f32) -> vec3<f32> {
    let cool = vec3<f32>(0.230, 0.299, 0.754);
    let warm = vec3<f32>(0.706, 0.016, 0.150);
    if t < 0.5 {
        return vec3<f32>(1.0) + (cool - vec3<f32>(1.0)) * (1.0 - 2.0 * t);
    }
    return vec3<f32>(1.0) + (warm - vec3<f32>(1.0)) * (2.0 * t - 1.0);
}

// NaN and infinity tests on the bits: shader compilers may assume floats are finite
// and fold `x != x` away.
fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

fn any_non_finite(v: vec3<f32>) -> bool {
    let exponent = vec3<u32>(0x7f800000u);
    return any((bitcast<vec3<u32>>(v) & exponent) == exponent);
}

fn colormap(t_in: f32) -> vec3<f32> {
    // NaN maps to 0, like colormap.rs.
    var t = 0.0;
    if !is_nan(t_in) {
        t = clamp(t_in, 0.0, 1.0);
    }
    var rgb: vec3<f32>;
    switch params.colormap {
        case 1u: { rgb = viridis(t); }
        case 2u: { rgb = turbo(t); }
        case 3u: { rgb = diverging(t); }
        default: { rgb = vec3<f32>(t); }
    }
    return clamp(rgb, vec3<f32>(0.0), vec3<f32>(1.0));
}

fn gamma_from_linear(rgb: vec3<f32>) -> vec3<f32> {
    let lower = rgb * 12.92;
    let higher = 1.055 * pow(rgb, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(higher, lower, rgb < vec3<f32>(0.0031308));
}

fn to_unit(v: vec4<f32>) -> vec4<f32> {
    let span = params.range_max - params.range_min;
    let inv = select(0.0, 1.0 / span, span != 0.0);
    return (v - vec4<f32>(params.range_min)) * inv;
}

fn shade(v: vec4<f32>) -> vec4<f32> {
    if params.channel < 4u {
        return vec4<f32>(colormap(to_unit(v)[params.channel]), 1.0);
    }
    // NaN and infinities show as magenta, so they stand out in an RGB view.
    if any_non_finite(v.rgb) {
        return vec4<f32>(1.0, 0.0, 1.0, 1.0);
    }
    var rgb = to_unit(v).rgb;
    rgb = clamp(rgb, vec3<f32>(0.0), vec3<f32>(1.0));
    if params.encode_srgb == 1u {
        rgb = gamma_from_linear(rgb);
    }
    return vec4<f32>(rgb, 1.0);
}

@fragment
fn fs_float(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shade(textureLoad(src_float, vec2<i32>(frag.xy), 0));
}

@fragment
fn fs_depth(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shade(vec4<f32>(textureLoad(src_depth, vec2<i32>(frag.xy), 0)));
}

@fragment
fn fs_uint(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shade(vec4<f32>(textureLoad(src_uint, vec2<i32>(frag.xy), 0)));
}

@fragment
fn fs_sint(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shade(vec4<f32>(textureLoad(src_sint, vec2<i32>(frag.xy), 0)));
}
