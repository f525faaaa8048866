// The adaptive pyramid's refinement (docs/method.md 8.1): which 8 x 8 tiles of the next finer
// level to shade. One thread per block of the parent level: texel t and its neighbours at
// t + 1, the 2 x 2 taps the resolve interpolates between. `refine_all` runs over every block
// of the receiver buffer, `refine_listed` over the blocks of the tiles shaded at a finer level
// (dispatched indirectly by the parent's list). A block whose four taps are shaded is refined
// where two of its taps on one surface (both receivers, depths within EDGE_DEPTH of each
// other, normals within EDGE_NORMAL: the taps eq. 11 blends for a pixel between them) have
// irradiance luminances (the direct term at the pair's mean normal plus the indirect term)
// differing by at least `tolerance` times 2^j of their mean at parent level j (the tolerance
// doubles per level): shadows, contact, light gradients.
// Silhouettes and creases are not refined for themselves: eq. 11's weights keep them apart
// and the fallback shades what no tap matches (docs/method.md 8.1 measures both criteria).
// A refined block marks the child level's texels that the display pixels it serves
// interpolate between, 2t .. 2t + 3 per axis, and each tile holding them joins the child's
// list once (the mask's atomic exchange).

@group(1) @binding(0) var<storage, read> parent_samples: array<CoarseSample>;
@group(1) @binding(1) var parent_normal_depth: texture_2d<f32>;
@group(1) @binding(2) var<uniform> parent: Level;
@group(1) @binding(3) var<storage, read> parent_tiles: TileList;
@group(1) @binding(4) var<uniform> child: Level;
@group(1) @binding(5) var<storage, read_write> child_tiles: TileListOut;

// `TileList` as the refinement marks and appends to it.
struct TileListOut {
    groups_x: atomic<u32>,
    groups_y: u32,
    groups_z: u32,
    count: atomic<u32>,
    words: array<atomic<u32>>,
}

// Two taps lie on one surface when their depths differ by at most this fraction of their mean
// (eq. 11's depth weight is 1/6 there) and their normals' cosine is at least EDGE_NORMAL (37
// degrees; eq. 11's normal weight is 0.0008 there).
const EDGE_DEPTH: f32 = 0.05;
const EDGE_NORMAL: f32 = 0.8;
// Rec. 709 luminance of linear rgb.
const LUMINANCE: vec3<f32> = vec3<f32>(0.2126, 0.7152, 0.0722);

// Whether the parent's `texel` was shaded: every texel of the receiver buffer, a finer level's
// in its marked tiles.
fn parent_shaded(texel: vec2<u32>) -> bool {
    return parent.index == 0u || parent_tiles.words[mask_word(texel, parent)] != 0u;
}

// Lists the child's tile `tile` unless it is listed already.
fn mark_tile(tile: vec2<u32>) {
    if atomicExchange(&child_tiles.words[child.tile_count + tile.y * child.tiles_x + tile.x], 1u) == 0u {
        let slot = atomicAdd(&child_tiles.count, 1u);
        atomicStore(&child_tiles.words[slot], tile.x | (tile.y << 16u));
        atomicMax(&child_tiles.groups_x, slot + 1u);
    }
}

// Whether the block of parent texel t cannot be trusted (the criterion above).
fn untrusted(t: vec2<u32>) -> bool {
    let last = parent.size - 1u;
    let texels = array<vec2<u32>, 4>(
        t,
        min(t + vec2<u32>(1u, 0u), last),
        min(t + vec2<u32>(0u, 1u), last),
        min(t + vec2<u32>(1u, 1u), last),
    );
    let sun = sun_light();
    var nz = array<vec4<f32>, 4>();
    var e = array<Exitance, 4>();
    var indirect = array<vec3<f32>, 4>();
    for (var i = 0u; i < 4u; i++) {
        if !parent_shaded(texels[i]) {
            return false;
        }
        nz[i] = textureLoad(parent_normal_depth, vec2<i32>(texels[i]), 0);
        let s = parent_samples[texels[i].y * parent.size.x + texels[i].x];
        e[i] = sample_exitance(s);
        indirect[i] = sample_indirect(s);
    }
    // The tolerance doubles per level: a block of level j covers a quarter of the display
    // pixels of one of level j - 1, so an error there adds a quarter as much to the frame's
    // squared error, and refining it is worth as much at twice the difference.
    let level_tolerance = parent.tolerance * f32(1u << parent.index);
    // Pairs of taps on one surface (both receivers, depths within EDGE_DEPTH, normals within
    // EDGE_NORMAL): the taps eq. 11 blends for a pixel between them. Their direct terms are
    // compared at one normal, the pair's mean: the resolve shades the interpolated exitance
    // with each pixel's own normal, so what the normals alone change is not interpolated.
    var refine = false;
    for (var i = 0u; i < 4u; i++) {
        for (var j = i + 1u; j < 4u; j++) {
            let same = is_receiver(nz[i]) && is_receiver(nz[j])
                && abs(nz[i].w - nz[j].w) <= EDGE_DEPTH * 0.5 * (nz[i].w + nz[j].w)
                && dot(nz[i].xyz, nz[j].xyz) >= EDGE_NORMAL;
            let n = normalize(nz[i].xyz + nz[j].xyz);
            let li = dot(direct_from_exitance(e[i], n, sun) + indirect[i], LUMINANCE);
            let lj = dot(direct_from_exitance(e[j], n, sun) + indirect[j], LUMINANCE);
            refine = refine || (same && abs(li - lj) >= level_tolerance * 0.5 * (li + lj));
        }
    }
    return refine;
}

// Refines the block of parent texel t where it cannot be trusted.
fn refine_block(t: vec2<u32>) {
    if any(t >= parent.size) || !untrusted(t) {
        return;
    }
    let last = child.size - 1u;
    let lo = min(2u * t, last) / LEVEL_TILE;
    let hi = min(2u * t + 3u, last) / LEVEL_TILE;
    for (var y = lo.y; y <= hi.y; y++) {
        for (var x = lo.x; x <= hi.x; x++) {
            mark_tile(vec2<u32>(x, y));
        }
    }
}

@compute @workgroup_size(8, 8)
fn refine_all(@builtin(global_invocation_id) id: vec3<u32>) {
    refine_block(id.xy);
}

@compute @workgroup_size(8, 8)
fn refine_listed(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_id) local: vec3<u32>) {
    refine_block(unpack_tile(parent_tiles.words[group.x]) * LEVEL_TILE + local.xy);
}
