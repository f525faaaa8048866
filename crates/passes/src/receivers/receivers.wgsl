// Receiver setup (PG07 section 4): rasterize the skinned meshes, depth-tested, into
// world position p and (N_p, z_p), z_p = (p - e) . E, plus linear albedo at display
// resolution. Interpolating the world position perspective-correctly gives the point of
// the triangle seen through the pixel centre.
//
// `GpuCamera` and `GpuMaterial` in Rust; the layout test (`crates/passes/src/layout_check.rs`) compares them.

struct Camera {
    clip_from_world: mat4x4<f32>,
    // xyz = eye e.
    eye: vec4<f32>,
    // xyz = unit view direction E.
    view_dir: vec4<f32>,
}

struct Material {
    // rgb = linear albedo factor; a = 1 when the texture is to be used, else 0.
    albedo: vec4<f32>,
    // x = the mesh's object id (`proxygi_core::ObjectId` as f32, never 0), stored in the
    // receiver's position.w: w > 0 marks a receiver, and the receiver-aware rules compare it
    // with each proxy's.
    object: vec4<f32>,
}

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var albedo_texture: texture_2d<f32>;
@group(1) @binding(2) var albedo_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
}

@vertex
fn vs(
    @location(0) position: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) uv: vec2<f32>,
) -> VertexOut {
    var out: VertexOut;
    out.clip = camera.clip_from_world * vec4<f32>(position.xyz, 1.0);
    out.world = position.xyz;
    out.normal = normal.xyz;
    out.uv = uv;
    return out;
}

struct Receiver {
    position: vec4<f32>,
    normal_depth: vec4<f32>,
}

// The shading normal faces the side of the surface the eye sees: where the interpolated
// normal points away from the eye side of the triangle (back faces of open or two-sided
// geometry) it is flipped. The triangle's side is told by its geometric normal, from the
// screen derivatives of the world position, so it does not depend on the winding (which
// mirrored meshes reverse).
fn receiver(in: VertexOut) -> Receiver {
    let to_eye = camera.eye.xyz - in.world;
    var facing = cross(dpdx(in.world), dpdy(in.world));
    if (dot(facing, to_eye) < 0.0) {
        facing = -facing;
    }
    var n = in.normal;
    let len = length(n);
    if (len > 0.0) {
        n = n / len;
    }
    if (dot(n, facing) < 0.0) {
        n = -n;
    }
    let z = dot(in.world - camera.eye.xyz, camera.view_dir.xyz);
    return Receiver(vec4<f32>(in.world, material.object.x), vec4<f32>(n, z));
}

struct DisplayOut {
    @location(0) position: vec4<f32>,
    @location(1) normal_depth: vec4<f32>,
    @location(2) albedo: vec4<f32>,
}

struct CoarseOut {
    @location(0) position: vec4<f32>,
    @location(1) normal_depth: vec4<f32>,
}

@fragment
fn fs_display(in: VertexOut) -> DisplayOut {
    let r = receiver(in);
    // Sampled unconditionally (uniform control flow for the derivatives); meshes without
    // a texture bind a white one and set albedo.a = 0.
    let texel = textureSample(albedo_texture, albedo_sampler, in.uv).rgb;
    let albedo = material.albedo.rgb * mix(vec3<f32>(1.0), texel, material.albedo.a);
    return DisplayOut(r.position, r.normal_depth, vec4<f32>(albedo, 1.0));
}

@fragment
fn fs_coarse(in: VertexOut) -> CoarseOut {
    let r = receiver(in);
    return CoarseOut(r.position, r.normal_depth);
}
