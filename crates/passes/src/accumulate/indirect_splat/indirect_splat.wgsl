// Indirect splat (PG07 section 4, pass 4): every receiver inside a proxy's indirect sphere of
// influence adds `rho_i/pi I_i . H(N_p)` (rgb) and the proxy's solid angle `omega_i` (a) into
// one additively blended Rgba32Float target, with the selected operator (PG07 eq. 13-17).

@vertex
fn vs(in: SplatInstance) -> SplatVertex {
    return splat_vertex(in, params.eta_indirect);
}

@fragment
fn fs(in: SplatVertex) -> @location(0) vec4<f32> {
    let hit = splat_hit(in, params.eta_indirect);
    return indirect_term(hit.view, hit.receiver.n, in.albedo.xyz, in.index);
}
