// The adaptive pyramid's levels (docs/method.md 8.1, `pyramid/mod.rs`), shared by the
// refinement (`refine.wgsl`), the shading of a level's tiles (`tiled_level.wgsl`) and its
// resolve (`resolve_level.wgsl`). Level 0 is the receiver buffer at 1/k; level j + 1 halves
// the scale of level j, down to one display pixel per texel. A finer level is shaded only in
// the 8 x 8 tiles its mask marks, listed for an indirect dispatch of one workgroup each.

struct Level {
    // Display pixels per texel per axis, k_j.
    scale: u32,
    // 0 for the receiver buffer, then one per halving of the scale.
    index: u32,
    // Display pixels by which texel centres sit from (i + 1/2) k_j: -1/2 at even scales, as
    // the receivers' reduction places them (`reduce.wgsl`).
    sample_offset: f32,
    // Tiles per row of the level's mask.
    tiles_x: u32,
    // The level's size in texels, ceil(display / k_j).
    size: vec2<u32>,
    // A block is refined where its irradiance spreads by this fraction of its mean.
    tolerance: f32,
    // The level's tiles, tiles_x times its rows.
    tile_count: u32,
}

// A level's tiles, as the refinement above it marked and listed them: the indirect
// dispatch's workgroup counts (x = the count; y = z = 1) and the count, then `tile_count`
// words for the list (x | y << 16, the first `count` used), then the mask, one word per tile
// (`tile_index`), non-zero where the tile is shaded. The header is reset from `LIST_HEADER`
// and the mask cleared every frame.
struct TileList {
    groups_x: u32,
    groups_y: u32,
    groups_z: u32,
    count: u32,
    words: array<u32>,
}

// Texels per tile side (a tile is one workgroup of `tiled_level` and `resolve_level`).
const LEVEL_TILE: u32 = 8u;

// The tile of a `TileList` entry.
fn unpack_tile(packed: u32) -> vec2<u32> {
    return vec2<u32>(packed & 0xffffu, packed >> 16u);
}

// The word of `TileList.words` that marks the tile holding `texel` of `level`.
fn mask_word(texel: vec2<u32>, level: Level) -> u32 {
    let tile = texel / LEVEL_TILE;
    return level.tile_count + tile.y * level.tiles_x + tile.x;
}

// The display pixel a texel of `level` samples: the one nearest its cell's centre, as the
// receivers' reduction takes it (`reduce.wgsl`).
fn level_pixel(texel: vec2<u32>, level: Level, display: vec2<u32>) -> vec2<i32> {
    let k = level.scale;
    return vec2<i32>(min(texel * k + vec2<u32>((k - 1u) / 2u), display - 1u));
}
