// Rasterizing a proxy's sphere of influence (PG07 section 4.1): the bounding mesh of
// `bounding_mesh.rs`, one instance per proxy, scaled by eta r. Back faces only, no depth
// test, and clip-space z = w/2 so that nothing in front of the eye is depth-clipped: every
// receiver inside the mesh is covered exactly once, wherever the eye is.

// The receiver buffer being accumulated into (`ReceiverTargets`).
@group(1) @binding(0) var receiver_position: texture_2d<f32>;
@group(1) @binding(1) var receiver_normal_depth: texture_2d<f32>;

struct SplatVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) center_radius: vec4<f32>,
    @location(1) @interpolate(flat) albedo: vec4<f32>,
    // The proxy's index in `proxies` (its instance).
    @location(2) @interpolate(flat) index: u32,
}

fn splat_vertex(mesh: vec3<f32>, center_radius: vec4<f32>, albedo: vec4<f32>, eta: f32, index: u32) -> SplatVertex {
    let world = center_radius.xyz + mesh * (eta * center_radius.w);
    var clip = params.clip_from_world * vec4<f32>(world, 1.0);
    clip.z = 0.5 * clip.w;
    return SplatVertex(clip, center_radius, albedo, index);
}

// The receiver under a fragment: world position, normal, and its object id (position.w,
// > 0 where a receiver exists).
struct Receiver {
    p: vec3<f32>,
    n: vec3<f32>,
    object: f32,
    exists: bool,
}

fn receiver_at(frag: vec4<f32>) -> Receiver {
    let texel = vec2<i32>(frag.xy);
    let position = textureLoad(receiver_position, texel, 0);
    let normal = textureLoad(receiver_normal_depth, texel, 0).xyz;
    return Receiver(position.xyz, normal, position.w, position.w > 0.0);
}
