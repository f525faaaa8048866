// Final image: outgoing radiance albedo / pi * (direct + indirect) where a receiver exists
// (PG07 eq. 10 times the diffuse BRDF), the environment's radiance behind; then exposure,
// a filmic tone map and sRGB encoding (by the Rgba8UnormSrgb target).
//
// Outputs: location 0 = linear beauty (rgb radiance, a = coverage), location 1 = display.
// Keep in sync with composite/mod.rs (GpuComposite).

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

@group(0) @binding(0) var<uniform> params: Composite;
@group(0) @binding(1) var receiver_position: texture_2d<f32>;
@group(0) @binding(2) var receiver_albedo: texture_2d<f32>;
@group(0) @binding(3) var direct: texture_2d<f32>;
@group(0) @binding(4) var indirect: texture_2d<f32>;
@group(0) @binding(5) var env_image: texture_2d<f32>;
@group(0) @binding(6) var env_sampler: sampler;

const PI: f32 = 3.14159265358979;

// What pixels without a receiver show, a pipeline constant (`Background` in mod.rs) so that
// each pixel pays only for the chosen one (SIMD software rasterizers such as lavapipe run
// both sides of every branch): 0 black, 1 the environment's SH radiance, 2 its equirect image.
override BACKGROUND: u32 = 2u;
const BACKGROUND_BLACK: u32 = 0u;
const BACKGROUND_SH: u32 = 1u;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
}

// One triangle covering the screen.
@vertex
fn vs(@builtin(vertex_index) index: u32) -> VertexOut {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return VertexOut(vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0));
}

// Real SH basis, bands 0-3, Condon-Shortley phase (NOTES.md section 8), summed term by
// term (a private array indexed in a loop spills to memory on some drivers).
fn sh_radiance(d: vec3<f32>) -> vec3<f32> {
    let x = d.x;
    let y = d.y;
    let z = d.z;
    var sum = params.sh[0].rgb * 0.2820947918;
    sum += params.sh[1].rgb * (-0.4886025119 * y);
    sum += params.sh[2].rgb * (0.4886025119 * z);
    sum += params.sh[3].rgb * (-0.4886025119 * x);
    sum += params.sh[4].rgb * (1.0925484306 * x * y);
    sum += params.sh[5].rgb * (-1.0925484306 * y * z);
    sum += params.sh[6].rgb * (0.3153915653 * (3.0 * z * z - 1.0));
    sum += params.sh[7].rgb * (-1.0925484306 * x * z);
    sum += params.sh[8].rgb * (0.5462742153 * (x * x - y * y));
    sum += params.sh[9].rgb * (-0.5900435899 * y * (3.0 * x * x - y * y));
    sum += params.sh[10].rgb * (2.8906114426 * x * y * z);
    sum += params.sh[11].rgb * (-0.4570457995 * y * (5.0 * z * z - 1.0));
    sum += params.sh[12].rgb * (0.3731763326 * z * (5.0 * z * z - 3.0));
    sum += params.sh[13].rgb * (-0.4570457995 * x * (5.0 * z * z - 1.0));
    sum += params.sh[14].rgb * (1.4453057213 * z * (x * x - y * y));
    sum += params.sh[15].rgb * (-0.5900435899 * x * (x * x - 3.0 * y * y));
    return max(sum, vec3<f32>(0.0));
}

// The environment seen along world direction d: the source image looked up at
// R_y(-rotation) d (the project's equirect mapping), or the SH radiance (which already
// has rotation and intensity applied).
fn environment(d: vec3<f32>) -> vec3<f32> {
    if (BACKGROUND == BACKGROUND_SH) {
        return sh_radiance(d);
    }
    let c = params.exposure_env.z;
    let s = params.exposure_env.w;
    // R_y(-a) = [[c, 0, -s], [0, 1, 0], [s, 0, c]] applied to d.
    let src = vec3<f32>(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
    let u = 0.5 + atan2(src.x, -src.z) / (2.0 * PI);
    let v = acos(clamp(src.y, -1.0, 1.0)) / PI;
    // Explicit LOD: the u seam would make implicit derivatives pick the smallest mip.
    return textureSampleLevel(env_image, env_sampler, vec2<f32>(u, v), 0.0).rgb
        * params.exposure_env.y;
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

struct FragmentOut {
    @location(0) beauty: vec4<f32>,
    @location(1) display: vec4<f32>,
}

@fragment
fn fs(in: VertexOut) -> FragmentOut {
    let pixel = vec2<i32>(in.clip.xy);
    let position = textureLoad(receiver_position, pixel, 0);
    var radiance: vec3<f32>;
    var coverage = 0.0;
    if (position.w > 0.5) {
        let albedo = textureLoad(receiver_albedo, pixel, 0).rgb;
        let irradiance = textureLoad(direct, pixel, 0).rgb + textureLoad(indirect, pixel, 0).rgb;
        radiance = albedo * irradiance / PI;
        coverage = 1.0;
    } else if (BACKGROUND != BACKGROUND_BLACK) {
        // The view ray through the pixel centre.
        let ndc = vec2<f32>(
            in.clip.x / params.size.x * 2.0 - 1.0,
            1.0 - in.clip.y / params.size.y * 2.0,
        );
        // A point on the ray at finite depth (the projection's far plane is at infinity).
        let p = params.world_from_clip * vec4<f32>(ndc, 0.5, 1.0);
        let d = normalize(p.xyz / p.w - params.eye.xyz);
        radiance = environment(d);
    } else {
        radiance = vec3<f32>(0.0);
    }
    let mapped = aces_fitted(radiance * params.exposure_env.x);
    return FragmentOut(vec4<f32>(radiance, coverage), vec4<f32>(mapped, 1.0));
}
