// Shadow splat (PG07 section 4, pass 3): every receiver inside a proxy's shadow sphere of
// influence adds the proxy's rotated log-visibility vector (16 floats, PG07 eq. 4 and 8) into
// four additively blended Rgba32Float targets (coefficients 0-3, 4-7, 8-11, 12-15).

@vertex
fn vs(
    @location(0) mesh: vec3<f32>,
    @location(1) center_radius: vec4<f32>,
    @location(2) albedo: vec4<f32>,
    @builtin(instance_index) instance: u32,
) -> SplatVertex {
    return splat_vertex(mesh, center_radius, albedo, params.eta_shadow, instance);
}

struct LogSh {
    @location(0) c0: vec4<f32>,
    @location(1) c1: vec4<f32>,
    @location(2) c2: vec4<f32>,
    @location(3) c3: vec4<f32>,
}

@fragment
fn fs(in: SplatVertex) -> LogSh {
    let receiver = receiver_at(in.clip);
    if !receiver.exists || !in_sphere_of_influence(receiver.p, in.center_radius, params.eta_shadow) {
        discard;
    }
    let view = proxy_view(receiver.p, receiver.n, receiver.object, in.center_radius, in.albedo.w);
    if !view.valid {
        discard;
    }
    let f = sh16_to_vec4(shadow_log(view));
    return LogSh(f[0], f[1], f[2], f[3]);
}
