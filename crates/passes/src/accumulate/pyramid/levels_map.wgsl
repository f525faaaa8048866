// The adaptive pyramid's levels as images for the inspector (captured frames), per display
// pixel from the words `resolve_level.wgsl` wrote: `level_out` the level its colour was
// interpolated from (0 = the receiver buffer), `refined_out` the finest level shaded there
// (the refinement mask).

@group(0) @binding(0) var<storage, read> levels: array<u32>;
@group(0) @binding(1) var level_out: texture_storage_2d<r32float, write>;
@group(0) @binding(2) var refined_out: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8)
fn levels_map(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(level_out);
    if any(id.xy >= size) {
        return;
    }
    let word = levels[id.y * size.x + id.x];
    textureStore(level_out, id.xy, vec4<f32>(f32(word & 0xffu), 0.0, 0.0, 0.0));
    textureStore(refined_out, id.xy, vec4<f32>(f32(word >> 8u), 0.0, 0.0, 0.0));
}
