// The final image's arithmetic (PG07 eq. 10 times the diffuse BRDF): outgoing radiance
// albedo / pi * (direct + indirect) where a receiver exists, the environment's radiance
// behind; then exposure, a filmic tone map and sRGB encoding. Functions only: the resolve
// (`accumulate/resolve/`) declares `composite` (a `Composite` uniform), `env_image` and
// `env_sampler`, copies `composite` into `frame_composite`, and calls `final_radiance` and
// `display_color` per display pixel.
// Keep `Composite` in sync with composite/mod.rs (GpuComposite).

struct Composite {
    world_from_clip: mat4x4<f32>,
    // xyz = eye.
    eye: vec4<f32>,
    // x = exposure scale 2^EV, y = background radiance scale, z = cos(rotation),
    // w = sin(rotation) of the environment about +Y.
    exposure_env: vec4<f32>,
    // x = display width, y = height (pixels); zw unused.
    size: vec4<f32>,
    // Order-4 SH radiance of the environment, rgb per coefficient (index l*l + l + m).
    sh: array<vec4<f32>, 16>,
}

// A private copy of the `composite` uniform, made once per invocation before any loop
// (`frame_composite = composite;`) by the entry points that composite: llvmpipe turns a
// uniform load inside control flow into a per-lane gather, and the resolve composites in a
// loop over its block of pixels. On GPUs the copy is a few registers.
var<private> frame_composite: Composite;

const PI: f32 = 3.14159265358979;

// What pixels without a receiver show, a pipeline constant (`Background` in mod.rs) so that
// each pixel pays only for the chosen one (SIMD software rasterizers such as lavapipe run
// both sides of every branch): 0 black, 1 the environment's SH radiance, 2 its equirect image.
override BACKGROUND: u32 = 2u;
const BACKGROUND_BLACK: u32 = 0u;
const BACKGROUND_SH: u32 = 1u;

// Real SH basis, bands 0-3, Condon-Shortley phase (docs/method.md section 2), summed term by
// term (a private array indexed in a loop spills to memory on some drivers).
fn sh_radiance(d: vec3<f32>) -> vec3<f32> {
    let x = d.x;
    let y = d.y;
    let z = d.z;
    var sum = frame_composite.sh[0].rgb * 0.2820947918;
    sum += frame_composite.sh[1].rgb * (-0.4886025119 * y);
    sum += frame_composite.sh[2].rgb * (0.4886025119 * z);
    sum += frame_composite.sh[3].rgb * (-0.4886025119 * x);
    sum += frame_composite.sh[4].rgb * (1.0925484306 * x * y);
    sum += frame_composite.sh[5].rgb * (-1.0925484306 * y * z);
    sum += frame_composite.sh[6].rgb * (0.3153915653 * (3.0 * z * z - 1.0));
    sum += frame_composite.sh[7].rgb * (-1.0925484306 * x * z);
    sum += frame_composite.sh[8].rgb * (0.5462742153 * (x * x - y * y));
    sum += frame_composite.sh[9].rgb * (-0.5900435899 * y * (3.0 * x * x - y * y));
    sum += frame_composite.sh[10].rgb * (2.8906114426 * x * y * z);
    sum += frame_composite.sh[11].rgb * (-0.4570457995 * y * (5.0 * z * z - 1.0));
    sum += frame_composite.sh[12].rgb * (0.3731763326 * z * (5.0 * z * z - 3.0));
    sum += frame_composite.sh[13].rgb * (-0.4570457995 * x * (5.0 * z * z - 1.0));
    sum += frame_composite.sh[14].rgb * (1.4453057213 * z * (x * x - y * y));
    sum += frame_composite.sh[15].rgb * (-0.5900435899 * x * (x * x - 3.0 * y * y));
    return max(sum, vec3<f32>(0.0));
}

// The environment seen along world direction d: the source image looked up at
// R_y(-rotation) d (the project's equirect mapping), or the SH radiance (which already
// has rotation and intensity applied).
fn environment(d: vec3<f32>) -> vec3<f32> {
    if (BACKGROUND == BACKGROUND_SH) {
        return sh_radiance(d);
    }
    let c = frame_composite.exposure_env.z;
    let s = frame_composite.exposure_env.w;
    // R_y(-a) = [[c, 0, -s], [0, 1, 0], [s, 0, c]] applied to d.
    let src = vec3<f32>(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
    let u = 0.5 + atan2(src.x, -src.z) / (2.0 * PI);
    let v = acos(clamp(src.y, -1.0, 1.0)) / PI;
    // Explicit LOD: the u seam would make implicit derivatives pick the smallest mip.
    return textureSampleLevel(env_image, env_sampler, vec2<f32>(u, v), 0.0).rgb
        * frame_composite.exposure_env.y;
}

// ACES filmic tone map, Stephen Hill's fit of the RRT + ODT ("ACESFitted", BakingLab,
// MIT licence): sRGB/Rec.709 linear in, display-referred linear out in [0, 1].
fn rrt_and_odt_fit(v: vec3<f32>) -> vec3<f32> {
    let a = v * (v + 0.0245786) - 0.000090537;
    let b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return a / b;
}

fn aces_fitted(color: vec3<f32>) -> vec3<f32> {
    // Row-major matrices of the reference, written as WGSL columns (transposed).
    let input = mat3x3<f32>(
        vec3<f32>(0.59719, 0.07600, 0.02840),
        vec3<f32>(0.35458, 0.90834, 0.13383),
        vec3<f32>(0.04823, 0.01566, 0.83777),
    );
    let output = mat3x3<f32>(
        vec3<f32>(1.60475, -0.10208, -0.00327),
        vec3<f32>(-0.53108, 1.10813, -0.07276),
        vec3<f32>(-0.07367, -0.00605, 1.07602),
    );
    // The fit is constant to f32 precision past 1e15; the bound keeps v * v finite, so a huge
    // exposure saturates to white instead of giving inf / inf = NaN (black).
    let bounded = min(color, vec3<f32>(1e15));
    return clamp(output * rrt_and_odt_fit(input * bounded), vec3<f32>(0.0), vec3<f32>(1.0));
}

// The standard sRGB transfer function (IEC 61966-2-1), per channel, for a linear value in
// [0, 1]: the resolve writes an `Rgba8Unorm` storage texture that is shown through an
// `Rgba8UnormSrgb` view (storage textures cannot be sRGB).
fn srgb_encode(c: vec3<f32>) -> vec3<f32> {
    let low = c * 12.92;
    let high = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, c <= vec3<f32>(0.0031308));
}

// The radiance of display pixel `pixel`: albedo / pi * irradiance where it holds a receiver,
// else the environment seen through the pixel centre (BACKGROUND).
fn final_radiance(pixel: vec2<i32>, receiver: bool, albedo: vec3<f32>, irradiance: vec3<f32>) -> vec3<f32> {
    var background = vec3<f32>(0.0);
    if (BACKGROUND != BACKGROUND_BLACK) {
        // The view ray through the pixel centre.
        let ndc = vec2<f32>(
            (f32(pixel.x) + 0.5) / frame_composite.size.x * 2.0 - 1.0,
            1.0 - (f32(pixel.y) + 0.5) / frame_composite.size.y * 2.0,
        );
        // A point on the ray at finite depth (the projection's far plane is at infinity).
        let p = frame_composite.world_from_clip * vec4<f32>(ndc, 0.5, 1.0);
        background = environment(normalize(p.xyz / p.w - frame_composite.eye.xyz));
    }
    return select(background, albedo * irradiance / PI, receiver);
}

// The displayed colour of a radiance: exposure, ACES fit, sRGB encoding; alpha 1.
fn display_color(radiance: vec3<f32>) -> vec4<f32> {
    return vec4<f32>(srgb_encode(aces_fitted(radiance * frame_composite.exposure_env.x)), 1.0);
}
