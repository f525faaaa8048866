// Shadow splat (PG07 section 4, pass 3): every receiver inside a proxy's shadow sphere of
// influence adds the proxy's rotated log-visibility vector (16 floats, PG07 eq. 4 and 8) into
// four additively blended Rgba32Float targets (coefficients 0-3, 4-7, 8-11, 12-15).

@vertex
fn vs(in: SplatInstance) -> SplatVertex {
    return splat_vertex(in, params.eta_shadow);
}

@fragment
fn fs(in: SplatVertex) -> Sh16Targets {
    return sh16_targets(shadow_log(splat_hit(in, params.eta_shadow).view));
}
