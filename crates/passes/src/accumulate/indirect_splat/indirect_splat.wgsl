// Indirect splat (PG07 section 4, pass 4): every receiver inside a proxy's indirect sphere of
// influence adds `rho_i/pi I_i . H(N_p)` (rgb) and the proxy's solid angle `omega_i` (a) into
// one additively blended Rgba32Float target, with the selected operator (PG07 eq. 13-17), and
// into a second one (Rg32Float) `ground_shadow_log` (docs/method.md 6.7) and omega_i where the
// receiver lies outside the proxy's shadow sphere (6.5). As `add_indirect` (shade.wgsl): the
// ground's shadow counts wherever the receiver lies in the sphere, also where the replacement
// rules drop the proxy's own term.

@vertex
fn vs(in: SplatInstance) -> SplatVertex {
    return splat_vertex(in, params.eta_indirect);
}

struct IndirectSums {
    @location(0) sum: vec4<f32>,
    // x: ground_shadow_log; y: omega_i outside the shadow sphere.
    @location(1) extras: vec2<f32>,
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
    let in_shadow = in_sphere_of_influence(receiver.p, in.center_radius, params.eta_shadow);
    return IndirectSums(sum, vec2<f32>(ground_log, select(sum.w, 0.0, in_shadow)));
}
