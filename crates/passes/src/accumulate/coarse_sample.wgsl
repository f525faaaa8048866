// One receiver-buffer sample as the display-resolution resolve reads it (PG07 section 4.2),
// written once per receiver texel by the coarse stage (the raster path's `coarse_shade`, or
// the tiled accumulation), in a storage buffer indexed `y * width + x`. Keep in sync with
// `GpuCoarseSample` in `gpu_data.rs`.
//
// The direct term is stored as the occlusion-weighted transfer e_j = sum_i O_i T_ij (j < 9,
// bands 0-2, rgb): the clamped cosine H(N) has no band 3, so O_p . Ltilde(N) = e . H(N)
// exactly, and e is linear in O_p, so interpolating e between samples is interpolating O_p
// (what PG07 eq. 11 interpolates) exactly, with 27 multiply-adds per display pixel instead of
// 144 x 3. `words[j].xyz` = e_j; the nine `w` lanes hold the rest:
//   w0..w2  the normalized indirect irradiance xi_p sum_i (...) (rgb, PG07 eq. 12)
//   w3..w5  the receiver's unit normal N_p
//   w6      its eye-space depth z_p (0 where the texel holds no receiver)
//   w7      xi_p (PG07 eq. 12)
//   w8      0
struct CoarseSample {
    words: array<vec4<f32>, 9>,
}

// The sample of a receiver with exitance `e`, normalized indirect irradiance `indirect`,
// normal `n`, depth `z` and overlap normalization `xi`; the zero sample where `receiver` is
// false (so every texel is written without a branch).
fn coarse_sample(e: array<vec3<f32>, 9>, indirect: vec3<f32>, n: vec3<f32>, z: f32, xi: f32, receiver: bool) -> CoarseSample {
    let m = select(0.0, 1.0, receiver);
    return CoarseSample(array<vec4<f32>, 9>(
        m * vec4<f32>(e[0], indirect.x),
        m * vec4<f32>(e[1], indirect.y),
        m * vec4<f32>(e[2], indirect.z),
        m * vec4<f32>(e[3], n.x),
        m * vec4<f32>(e[4], n.y),
        m * vec4<f32>(e[5], n.z),
        m * vec4<f32>(e[6], z),
        m * vec4<f32>(e[7], xi),
        m * vec4<f32>(e[8], 0.0),
    ));
}
