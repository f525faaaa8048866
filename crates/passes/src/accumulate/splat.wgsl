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

// The vertex stage's inputs: a bounding-mesh vertex and the proxy it is instanced for.
struct SplatInstance {
    @location(0) mesh: vec3<f32>,
    @location(1) center_radius: vec4<f32>,
    @location(2) albedo: vec4<f32>,
    @builtin(instance_index) index: u32,
}

// The bounding mesh of `in`'s proxy, scaled by `eta` (each splat's vertex stage passes its own).
fn splat_vertex(in: SplatInstance, eta: f32) -> SplatVertex {
    let world = in.center_radius.xyz + in.mesh * (eta * in.center_radius.w);
    var clip = params.clip_from_world * vec4<f32>(world, 1.0);
    clip.z = 0.5 * clip.w;
    return SplatVertex(clip, in.center_radius, in.albedo, in.index);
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

// A receiver the splat covers and the proxy as seen from it.
struct SplatHit {
    receiver: Receiver,
    view: ProxyView,
}

// The receiver under the fragment of `in` and the proxy as seen from it; discards the fragment
// where there is no receiver, where it lies outside the sphere of influence (scaled by `eta`),
// and where the rules drop the proxy.
fn splat_hit(in: SplatVertex, eta: f32) -> SplatHit {
    let receiver = receiver_at(in.clip);
    if !receiver.exists || !in_sphere_of_influence(receiver.p, in.center_radius, eta) {
        discard;
    }
    let view = proxy_view(receiver.p, receiver.n, receiver.object, in.center_radius, in.albedo.w);
    if !view.valid {
        discard;
    }
    return SplatHit(receiver, view);
}
