// The shading tables on the GPU: the storage-buffer layout of `proxygi_tables::gpu` and the
// lookups, which repeat `proxygi_core::Lut::sample` step by step (same operations, same
// order), so CPU reference and GPU agree to f32 rounding.
//
// Generated tables, never typed in: `proxygi_tables::generate` fills them from
// `proxygi-core`, `proxygi_tables::gpu::pack` lays them out as below.
//
// The shader that includes this file declares the buffer at a binding of its choice:
//     @group(G) @binding(B) var<storage, read> shading_tables: ShadingTables;

// `GpuLut` (crates/tables/src/gpu.rs): 16 bytes; the tests compare the two.
struct LutDesc {
    // First f32 of the table, counted from the start of `data`.
    offset: u32,
    // Number of entries (at least two).
    len: u32,
    // Abscissae of the first and last entry.
    x_min: f32,
    x_max: f32,
}

// `GpuTableLayout` (64 bytes) followed by the entries; the tests compare the two.
struct ShadingTables {
    // Order-4 ZH log visibility against sin(theta): 4 floats per entry.
    log_visibility: LutDesc,
    // Order-3 ZH blocker visibility (cap) against sin(theta): 3 floats per entry.
    visibility: LutDesc,
    // OL coefficients (a, b) against |fhat|: 2 floats per entry.
    ol: LutDesc,
    // Packed exact indirect operator M(theta) against sin(theta): 16 floats per entry.
    exact_m: LutDesc,
    data: array<f32>,
}

// Entry k's first float and the interpolation weight of entry k + 1.
struct LutCoord {
    base: u32,
    f: f32,
}

// `Lut::sample`'s index computation for a table of `n` floats per entry.
fn lut_coord(desc: LutDesc, n: u32, x: f32) -> LutCoord {
    let last = f32(desc.len - 1u);
    let t = clamp((x - desc.x_min) / (desc.x_max - desc.x_min) * last, 0.0, last);
    let k = min(u32(floor(t)), desc.len - 2u);
    let f = t - f32(k);
    return LutCoord(desc.offset + k * n, f);
}

// Component `i` of the interpolated entry: `a + (b - a) * f`, as `Lut::sample`.
fn lut_lerp(c: LutCoord, n: u32, i: u32) -> f32 {
    let a = shading_tables.data[c.base + i];
    let b = shading_tables.data[c.base + n + i];
    return a + (b - a) * c.f;
}

// ZH (z0, z1, z2, z3) of the log visibility of a blocker with sin(theta) = `sin_theta`.
fn lut_sample_log_visibility(sin_theta: f32) -> vec4<f32> {
    let c = lut_coord(shading_tables.log_visibility, 4u, sin_theta);
    return vec4<f32>(lut_lerp(c, 4u, 0u), lut_lerp(c, 4u, 1u), lut_lerp(c, 4u, 2u), lut_lerp(c, 4u, 3u));
}

// ZH (z0, z1, z2) of the blocker's own visibility (cap) for sin(theta) = `sin_theta`.
fn lut_sample_visibility(sin_theta: f32) -> vec3<f32> {
    let c = lut_coord(shading_tables.visibility, 3u, sin_theta);
    return vec3<f32>(lut_lerp(c, 3u, 0u), lut_lerp(c, 3u, 1u), lut_lerp(c, 3u, 2u));
}

// OL coefficients (a, b) for the norm |fhat| of a (scaled) DC-free log vector.
fn lut_sample_ol(norm: f32) -> vec2<f32> {
    let c = lut_coord(shading_tables.ol, 2u, norm);
    return vec2<f32>(lut_lerp(c, 2u, 0u), lut_lerp(c, 2u, 1u));
}

// The 16 packed floats of the exact indirect operator, as four vec4 (floats 0-3, 4-7, ...).
fn lut_sample_exact_m(sin_theta: f32) -> array<vec4<f32>, 4> {
    let c = lut_coord(shading_tables.exact_m, 16u, sin_theta);
    var m: array<vec4<f32>, 4>;
    for (var j = 0u; j < 4u; j++) {
        m[j] = vec4<f32>(
            lut_lerp(c, 16u, 4u * j),
            lut_lerp(c, 16u, 4u * j + 1u),
            lut_lerp(c, 16u, 4u * j + 2u),
            lut_lerp(c, 16u, 4u * j + 3u),
        );
    }
    return m;
}
