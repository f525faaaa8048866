// A finer level of the adaptive pyramid (docs/method.md 8.1), shaded in the tiles its
// refinement listed: one workgroup per listed 8 x 8 tile (an indirect dispatch by the list),
// the tiled accumulation's culling and shading (`receiver_terms` of tiled.wgsl) at the display
// pixels the level's texels sample (`level_pixel`). Writes the texels' coarse samples and
// their normals and depths, which the level's resolve and refinement read as the receiver
// buffer's. Group 1's bindings 0 and 1 are the display's position and normal-depth here.

@group(1) @binding(16) var level_normal_depth_out: texture_storage_2d<rgba32float, write>;
@group(1) @binding(17) var<uniform> level: Level;
@group(1) @binding(18) var<storage, read> level_tiles: TileList;

@compute @workgroup_size(8, 8)
fn tiled_level(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(local_invocation_id) local_id: vec3<u32>,
    @builtin(local_invocation_index) local: u32,
) {
    load_transfer(local);
    let id = unpack_tile(level_tiles.words[group.x]) * LEVEL_TILE + local_id.xy;
    let inside = all(id < level.size);
    // Surplus invocations of edge tiles shade the nearest texel again and store nothing.
    let texel = min(id, level.size - 1u);
    let pixel = level_pixel(texel, level, textureDimensions(receiver_normal_depth));
    let position = textureLoad(receiver_position, pixel, 0);
    let normal_depth = textureLoad(receiver_normal_depth, pixel, 0);
    let receiver = is_receiver(normal_depth);
    let terms = receiver_terms(local, position, normal_depth.xyz, receiver);
    if inside {
        coarse_samples[texel.y * level.size.x + texel.x] = coarse_sample(terms.e, terms.indirect, receiver);
        textureStore(level_normal_depth_out, vec2<i32>(texel), normal_depth);
    }
}
