// The project's real SH basis (Condon-Shortley phase, index l*l + l + m, evaluated on
// world-space unit vectors; docs/method.md section 2) and the zonal rotation of PG07 eq. 8.
// The polynomials and constants of `proxygi_core::basis::{sh9, sh16}`; the GPU tests compare
// the passes with the CPU shader that uses those.

const SH_C0: f32 = 0.28209479177387814;
const SH_C1: f32 = 0.4886025119029199;
const SH_C2A: f32 = 1.0925484305920792;
const SH_C20: f32 = 0.31539156525252005;
const SH_C22: f32 = 0.5462742152960396;
const SH_C33: f32 = 0.5900435899266435;
const SH_C32A: f32 = 2.890611442640554;
const SH_C31: f32 = 0.4570457994644658;
const SH_C30: f32 = 0.3731763325901154;
const SH_C32B: f32 = 1.445305721320277;

// sqrt(4 pi): the DC coefficient of the constant 1; its inverse is y_00.
const SQRT_4PI: f32 = 3.5449077018110318;
const INV_SQRT_4PI: f32 = 0.28209479177387814;

// Bands 0-2 at the unit vector d.
fn sh9(d: vec3<f32>) -> array<f32, 9> {
    let x = d.x;
    let y = d.y;
    let z = d.z;
    return array<f32, 9>(
        SH_C0,
        -SH_C1 * y,
        SH_C1 * z,
        -SH_C1 * x,
        SH_C2A * x * y,
        -SH_C2A * y * z,
        SH_C20 * (3.0 * z * z - 1.0),
        -SH_C2A * x * z,
        SH_C22 * (x * x - y * y),
    );
}

// Bands 0-3 at the unit vector d.
fn sh16(d: vec3<f32>) -> array<f32, 16> {
    let b = sh9(d);
    let x = d.x;
    let y = d.y;
    let z = d.z;
    let x2 = x * x;
    let y2 = y * y;
    let z2 = z * z;
    return array<f32, 16>(
        b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8],
        -SH_C33 * y * (3.0 * x2 - y2),
        SH_C32A * x * y * z,
        -SH_C31 * y * (5.0 * z2 - 1.0),
        SH_C30 * z * (5.0 * z2 - 3.0),
        -SH_C31 * x * (5.0 * z2 - 1.0),
        SH_C32B * z * (x2 - y2),
        -SH_C33 * x * (x2 - 3.0 * y2),
    );
}

// sqrt(4 pi / (2l + 1)) for l = 0..3: the factor of PG07 eq. 7-8.
const ZH_SCALE: vec4<f32> = vec4<f32>(3.5449077018110318, 2.0466534158929770, 1.5853309190424045, 1.3398491713813576);

// Straight-line helpers on order-4 vectors. Loops with dynamically indexed local arrays are
// spilled to memory by some drivers (on lavapipe a rotation loop cost 10x the whole splat),
// so the hot paths index arrays with constants only. Sums run left to right, as the CPU's.

fn dot16(a: array<f32, 16>, b: array<f32, 16>) -> f32 {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
        + a[6] * b[6] + a[7] * b[7] + a[8] * b[8] + a[9] * b[9] + a[10] * b[10] + a[11] * b[11]
        + a[12] * b[12] + a[13] * b[13] + a[14] * b[14] + a[15] * b[15];
}

// a + b.
fn add16(a: array<f32, 16>, b: array<f32, 16>) -> array<f32, 16> {
    return array<f32, 16>(
        a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3],
        a[4] + b[4], a[5] + b[5], a[6] + b[6], a[7] + b[7],
        a[8] + b[8], a[9] + b[9], a[10] + b[10], a[11] + b[11],
        a[12] + b[12], a[13] + b[13], a[14] + b[14], a[15] + b[15],
    );
}

// s * a.
fn scale16(s: f32, a: array<f32, 16>) -> array<f32, 16> {
    return array<f32, 16>(
        s * a[0], s * a[1], s * a[2], s * a[3], s * a[4], s * a[5], s * a[6], s * a[7],
        s * a[8], s * a[9], s * a[10], s * a[11], s * a[12], s * a[13], s * a[14], s * a[15],
    );
}

// The four vec4 of a 16-vector as stored in four Rgba32Float targets, and back.
fn sh16_from_vec4(a: vec4<f32>, b: vec4<f32>, c: vec4<f32>, d: vec4<f32>) -> array<f32, 16> {
    return array<f32, 16>(a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w, c.x, c.y, c.z, c.w, d.x, d.y, d.z, d.w);
}

fn sh16_to_vec4(f: array<f32, 16>) -> array<vec4<f32>, 4> {
    return array<vec4<f32>, 4>(
        vec4<f32>(f[0], f[1], f[2], f[3]),
        vec4<f32>(f[4], f[5], f[6], f[7]),
        vec4<f32>(f[8], f[9], f[10], f[11]),
        vec4<f32>(f[12], f[13], f[14], f[15]),
    );
}

// A 16-vector as a fragment stage's four Rgba32Float colour targets (coefficients 0-3, 4-7,
// 8-11, 12-15).
struct Sh16Targets {
    @location(0) c0: vec4<f32>,
    @location(1) c1: vec4<f32>,
    @location(2) c2: vec4<f32>,
    @location(3) c3: vec4<f32>,
}

fn sh16_targets(f: array<f32, 16>) -> Sh16Targets {
    let v = sh16_to_vec4(f);
    return Sh16Targets(v[0], v[1], v[2], v[3]);
}
