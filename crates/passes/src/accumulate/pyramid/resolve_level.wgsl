// The resolve of a finer level of the adaptive pyramid (docs/method.md 8.1): after the
// receiver buffer's resolve wrote every display pixel, each listed tile's blocks (one thread
// per block, one workgroup per tile, dispatched indirectly by the level's list) overwrite the
// pixels they serve with this level's interpolation (`resolve_pixel` of resolve.wgsl), where
// the block's four taps were shaded and eq. 11's weights match (elsewhere the coarser level's
// result stays). Levels run coarse to fine, so each pixel ends with the finest level that
// could be trusted there. `levels` records per display pixel the level read (low byte: the
// reshade leaves such pixels alone) and, complete on captured frames, the finest level
// shaded (next byte).

@group(1) @binding(9) var<uniform> level: Level;
@group(1) @binding(10) var<storage, read> level_tiles: TileList;
@group(1) @binding(11) var<storage, read_write> levels: array<u32>;

// Whether the level's `texel` was shaded (its tile is marked).
fn level_shaded(texel: vec2<i32>) -> bool {
    return level_tiles.words[mask_word(vec2<u32>(texel), level)] != 0u;
}

@compute @workgroup_size(8, 8)
fn resolve_level(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_id) local: vec3<u32>) {
    let t = unpack_tile(level_tiles.words[group.x]) * LEVEL_TILE + local.xy;
    if any(t >= level.size) {
        return;
    }
    frame_composite = composite;
    var upsampling = upsampling();
    upsampling.sample_offset = level.sample_offset;
    let sun = sun_light();
    let k = i32(level.scale);
    let display = vec2<i32>(textureDimensions(display_normal_depth));
    let b = vec2<i32>(t);
    let origin = block_origin(b, k, upsampling.sample_offset);
    let texels = block_texels(b);
    let shaded = level_shaded(texels[0]) && level_shaded(texels[1]) && level_shaded(texels[2])
        && level_shaded(texels[3]);
    if !shaded && CAPTURE == 0u {
        return;
    }
    let taps = array<CoarseTap, 4>(load_tap(texels[0]), load_tap(texels[1]), load_tap(texels[2]), load_tap(texels[3]));
    for (var dy = 0; dy < k; dy++) {
        for (var dx = 0; dx < k; dx++) {
            let p = resolve_pixel(origin + vec2<i32>(dx, dy), display, b, k, upsampling, sun, taps);
            let stored = shaded && p.inside && !p.fallback;
            if stored {
                store_pixel(p.pixel, p.receiver, p.radiance, p.direct, p.indirect);
            }
            if p.inside {
                let i = u32(p.pixel.y * display.x + p.pixel.x);
                levels[i] = (level.index << 8u) | select(levels[i] & 0xffu, level.index, stored);
            }
        }
    }
}
