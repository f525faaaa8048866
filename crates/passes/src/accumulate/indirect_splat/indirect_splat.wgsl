// Indirect splat (PG07 section 4, pass 4): every receiver inside a proxy's indirect sphere of
// influence adds `rho_i/pi I_i . H(N_p)` (rgb) and the proxy's solid angle `omega_i` (a) into
// one additively blended Rgba32Float target, with the selected operator (PG07 eq. 13-17).

@vertex
fn vs(
    @location(0) mesh: vec3<f32>,
    @location(1) center_radius: vec4<f32>,
    @location(2) albedo: vec4<f32>,
    @builtin(instance_index) instance: u32,
) -> SplatVertex {
    return splat_vertex(mesh, center_radius, albedo, params.eta_indirect, instance);
}

@fragment
fn fs(in: SplatVertex) -> @location(0) vec4<f32> {
    let receiver = receiver_at(in.clip);
    if !receiver.exists || !in_sphere_of_influence(receiver.p, in.center_radius, params.eta_indirect) {
        discard;
    }
    let view = proxy_view(receiver.p, receiver.n, receiver.object, in.center_radius, in.albedo.w);
    if !view.valid {
        discard;
    }
    return indirect_term(view, receiver.n, in.albedo.xyz, in.index);
}
