// Indirect splat (PG07 section 4, pass 4): every receiver inside a proxy's indirect sphere of
// influence adds `rho_i/pi I_i . H(N_p)` (rgb) and the proxy's solid angle `omega_i` (a) into
// one additively blended Rgba32Float target, with the selected operator (PG07 eq. 13-17), and
// `ground_shadow_log` (docs/method.md 6.7) into a second one. As `add_indirect` (shade.wgsl):
// the ground's shadow counts wherever the receiver lies in the sphere, also where the
// replacement rules drop the proxy's own term.

@vertex
fn vs(in: SplatInstance) -> SplatVertex {
    return splat_vertex(in, params.eta_indirect);
}

struct IndirectSums {
    @location(0) sum: vec4<f32>,
    @location(1) ground_log: f32,
}

@fragment
fn fs(in: SplatVertex) -> IndirectSums {
    let receiver = receiver_at(in.clip);
    if !receiver.exists || !in_sphere_of_influence(receiver.p, in.center_radius, params.eta_indirect) {
        discard;
    }
    let ground_log = ground_shadow_log(receiver.p, receiver.n, in.center_radius);
    let view = proxy_view(receiver.p, receiver.n, receiver.object, in.center_radius, in.albedo.w);
    var sum = vec4<f32>(0.0);
    if view.valid {
        sum = indirect_term(view, receiver.n, in.albedo.xyz, in.index);
    }
    return IndirectSums(sum, ground_log);
}
