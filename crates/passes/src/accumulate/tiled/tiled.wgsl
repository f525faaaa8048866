// Tiled compute accumulation: PG07 section 4's passes 3-6 (shadow splat, indirect splat,
// exponentiation, coarse shading) fused into one compute pass over the receiver buffer, without
// bounding meshes or blending. One workgroup per 8 x 8 tile of receiver texels (SHADE_GROUP
// invocations): it culls the proxies against the box of its receiver points (`culled_sums` of
// cull.wgsl), once per sphere of influence, and every invocation sums its texel's terms in
// registers over the survivors, in index order: the rotated log visibility of PG07 eq. 4 and 8
// over the shadow survivors (`add_shadow`), the indirect term of eq. 13-17 with omega_i over
// the indirect ones (`add_indirect`), each behind the coverage oracle |p - c| < eta r and
// SHEXP's replacement rules.
// Then, per texel: O_p = exp*(sum) (HYB, eq. 4), xi_p (eq. 12), the normalized indirect
// xi_p sum_i (...), the exitance e = O_p T of the direct term O_p . Ltilde(N) (eq. 10), written
// once as the texel's `CoarseSample` (coarse_sample.wgsl) at `y * width + x`.
//
// Intermediate buffers on demand: entry point `tiled` writes the coarse samples only; the
// others also write one group of at most four storage textures (the core WebGPU limit per
// stage), for the inspector and the tests:
//   tiled_log_sh     sum_i O_i^log, 16 coefficients (accumulate.log_sh.{0..3})
//   tiled_occlusion  O_p, 16 coefficients (accumulate.occlusion.{0..3})
//   tiled_shading    sum_i rho_i/pi I_i . H(N) and omega_p (accumulate.indirect_sum), the
//                    direct and indirect irradiance (accumulate.shade.direct / .indirect, a = 1
//                    at receivers) and xi_p (accumulate.xi)
//   tiled_extras     sum_i ln(1 - F_i), the ground shadow's log, and the solid angles outside
//                    the shadow spheres (accumulate.indirect_extras)
// Texels without a receiver get zeros everywhere. Each entry point references only its own
// bindings, so each pipeline's layout holds only those.

@group(1) @binding(0) var receiver_position: texture_2d<f32>;
@group(1) @binding(1) var receiver_normal_depth: texture_2d<f32>;
@group(1) @binding(2) var<storage, read_write> coarse_samples: array<CoarseSample>;
@group(1) @binding(3) var log_sh0_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(4) var log_sh1_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(5) var log_sh2_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(6) var log_sh3_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(7) var occlusion0_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(8) var occlusion1_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(9) var occlusion2_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(10) var occlusion3_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(11) var indirect_sum_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(12) var direct_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(13) var indirect_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(14) var xi_out: texture_storage_2d<r32float, write>;
@group(1) @binding(15) var extras_out: texture_storage_2d<rg32float, write>;

// One texel's results, for the entry points that store intermediates.
struct TexelShade {
    texel: vec2<i32>,
    // The invocation lies inside the buffer (edge tiles have surplus invocations).
    inside: bool,
    // The texel holds a receiver (the others store zeros).
    receiver: bool,
    log_sum: array<f32, 16>,
    occlusion: array<f32, 16>,
    // rgb: sum_i rho_i/pi I_i . H(N); a: omega_p.
    indirect_sum: vec4<f32>,
    direct: vec3<f32>,
    indirect: vec3<f32>,
    xi: f32,
    // x: the ground shadow's log; y: the solid angles outside the shadow spheres.
    extras: vec2<f32>,
}

// A receiver's accumulated and shaded terms.
struct ReceiverTerms {
    sums: ShadeSums,
    occlusion: array<f32, 16>,
    xi: f32,
    // The exitance of the direct term, with the far field's shadow.
    e: Exitance,
    // The normalized indirect irradiance, with the far field's light.
    indirect: vec3<f32>,
}

// Accumulates the proxies culled for the workgroup at the receiver `position` (w: its object
// id) of normal n and shades it. Call in uniform control flow from every invocation
// (`culled_sums` holds the workgroup's barriers), after `load_transfer`.
fn receiver_terms(local: u32, position: vec4<f32>, n: vec3<f32>, receiver: bool) -> ReceiverTerms {
    let p = position.xyz;
    let sums = culled_sums(local, p, n, position.w, receiver);
    let occlusion = sums_occlusion(sums);
    let xi = overlap_xi(occlusion, n, sums.omega_sum, sums.outside);
    let far = far_field(p, n);
    let e = with_far_shadow(exitance_at(occlusion, n), far);
    return ReceiverTerms(sums, occlusion, xi, e, indirect_light(sums, xi, n, far));
}

// Accumulates and shades the invocation's texel and writes its coarse sample. Call first in
// every entry point (uniform control flow: it holds the workgroup's barriers).
fn shade_tile_texel(id: vec2<u32>, local: u32) -> TexelShade {
    load_transfer(local);
    let size = textureDimensions(receiver_normal_depth);
    let inside = all(id < size);
    // Surplus invocations of edge tiles shade the nearest texel again (a point of the tile's
    // box either way) and store nothing.
    let texel = vec2<i32>(min(id, size - 1u));
    let position = textureLoad(receiver_position, texel, 0);
    let normal_depth = textureLoad(receiver_normal_depth, texel, 0);
    let n = normal_depth.xyz;
    let receiver = is_receiver(normal_depth);

    let terms = receiver_terms(local, position, n, receiver);
    let sums = terms.sums;
    if inside {
        coarse_samples[u32(texel.y) * size.x + u32(texel.x)] = coarse_sample(terms.e, terms.indirect, receiver);
    }
    return TexelShade(
        texel,
        inside,
        receiver,
        sums.log_sum,
        terms.occlusion,
        vec4<f32>(sums.indirect_sum, sums.omega_sum),
        direct_from_exitance(terms.e, n, sun_light()),
        terms.indirect,
        terms.xi,
        vec2<f32>(sums.ground_log, sums.outside),
    );
}

@compute @workgroup_size(8, 8)
fn tiled(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    _ = shade_tile_texel(id.xy, local);
}

@compute @workgroup_size(8, 8)
fn tiled_log_sh(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    let s = shade_tile_texel(id.xy, local);
    let f = sh16_to_vec4(s.log_sum);
    let zero = vec4<f32>(0.0);
    if s.inside {
        textureStore(log_sh0_out, s.texel, select(zero, f[0], s.receiver));
        textureStore(log_sh1_out, s.texel, select(zero, f[1], s.receiver));
        textureStore(log_sh2_out, s.texel, select(zero, f[2], s.receiver));
        textureStore(log_sh3_out, s.texel, select(zero, f[3], s.receiver));
    }
}

@compute @workgroup_size(8, 8)
fn tiled_occlusion(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    let s = shade_tile_texel(id.xy, local);
    let o = sh16_to_vec4(s.occlusion);
    let zero = vec4<f32>(0.0);
    if s.inside {
        textureStore(occlusion0_out, s.texel, select(zero, o[0], s.receiver));
        textureStore(occlusion1_out, s.texel, select(zero, o[1], s.receiver));
        textureStore(occlusion2_out, s.texel, select(zero, o[2], s.receiver));
        textureStore(occlusion3_out, s.texel, select(zero, o[3], s.receiver));
    }
}

@compute @workgroup_size(8, 8)
fn tiled_shading(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    let s = shade_tile_texel(id.xy, local);
    let zero = vec4<f32>(0.0);
    if s.inside {
        textureStore(indirect_sum_out, s.texel, select(zero, s.indirect_sum, s.receiver));
        textureStore(direct_out, s.texel, select(zero, vec4<f32>(s.direct, 1.0), s.receiver));
        textureStore(indirect_out, s.texel, select(zero, vec4<f32>(s.indirect, 1.0), s.receiver));
        textureStore(xi_out, s.texel, vec4<f32>(select(0.0, s.xi, s.receiver), 0.0, 0.0, 0.0));
    }
}

@compute @workgroup_size(8, 8)
fn tiled_extras(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    let s = shade_tile_texel(id.xy, local);
    if s.inside {
        textureStore(extras_out, s.texel, vec4<f32>(select(vec2<f32>(0.0), s.extras, s.receiver), 0.0, 0.0));
    }
}
