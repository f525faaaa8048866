// One receiver-buffer sample as the display-resolution resolve reads it (PG07 section 4.2),
// written once per receiver texel by the coarse stage (the raster path's `coarse_shade`, or
// the tiled accumulation), in a storage buffer indexed `y * width + x`. `GpuCoarseSample` in
// `gpu_data.rs` is its Rust side (checked by the layout test). The receiver's normal and depth, which the bilateral
// weights need, stay in its receiver texture (`normal_depth`).
//
// The direct term is stored as the occlusion-weighted transfer e_j = sum_i O_i T_ij (j < 9,
// bands 0-2, rgb): the clamped cosine H(N) has no band 3, so O_p . Ltilde(N) = e . H(N)
// exactly, and e is linear in O_p, so interpolating e between samples is interpolating O_p
// (what PG07 eq. 11 interpolates) exactly, with 27 multiply-adds per display pixel instead of
// 144 x 3. Then the normalized indirect irradiance xi_p sum_i (...) (rgb, PG07 eq. 12) and
// the sun's visibility O_p . u (docs/method.md 5.1), likewise linear in O_p. The 31 floats are
// packed in order into eight vec4 (the last lane 0): 128 bytes, so a 1024 x 1024 buffer fits
// WebGPU's default 128 MiB storage binding.
struct CoarseSample {
    words: array<vec4<f32>, 8>,
}

// The sample of a receiver with exitance `x` and normalized indirect irradiance `indirect`;
// the zero sample where `receiver` is false (so every texel is written without a branch).
fn coarse_sample(x: Exitance, indirect: vec3<f32>, receiver: bool) -> CoarseSample {
    let m = select(0.0, 1.0, receiver);
    let e = x.sky;
    return CoarseSample(array<vec4<f32>, 8>(
        m * vec4<f32>(e[0], e[1].x),
        m * vec4<f32>(e[1].yz, e[2].xy),
        m * vec4<f32>(e[2].z, e[3]),
        m * vec4<f32>(e[4], e[5].x),
        m * vec4<f32>(e[5].yz, e[6].xy),
        m * vec4<f32>(e[6].z, e[7]),
        m * vec4<f32>(e[8], indirect.x),
        m * vec4<f32>(indirect.yz, x.sun, 0.0),
    ));
}

// The exitance of a sample (`coarse_sample`'s packing undone).
fn sample_exitance(s: CoarseSample) -> Exitance {
    let w = s.words;
    let sky = array<vec3<f32>, 9>(
        w[0].xyz,
        vec3<f32>(w[0].w, w[1].xy),
        vec3<f32>(w[1].zw, w[2].x),
        w[2].yzw,
        w[3].xyz,
        vec3<f32>(w[3].w, w[4].xy),
        vec3<f32>(w[4].zw, w[5].x),
        w[5].yzw,
        w[6].xyz,
    );
    return Exitance(sky, w[7].z);
}

// The normalized indirect irradiance of a sample.
fn sample_indirect(s: CoarseSample) -> vec3<f32> {
    return vec3<f32>(s.words[6].w, s.words[7].xy);
}
