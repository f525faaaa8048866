// Coarse receivers from the display G-buffer (`CoarseReceivers::Reduce`): receiver texel
// (i, j) takes the display pixel nearest its cell's centre, pixel (k i + (k - 1) / 2,
// k j + (k - 1) / 2) (integer division; the last cells, which may reach past the display's
// edge, clamp to it). For odd k that pixel's centre is the cell's centre, where rasterizing at
// receiver-buffer resolution samples the surfaces (PG07 section 4); for even k the centre is a
// pixel corner and the rule takes the pixel above and left of it, half a display pixel away.
// One copy per texel instead of rasterizing every mesh a second time.

struct Reduce {
    // Display pixels per receiver texel per axis, k.
    scale: u32,
}

@group(0) @binding(0) var<uniform> reduce: Reduce;
@group(0) @binding(1) var display_position: texture_2d<f32>;
@group(0) @binding(2) var display_normal_depth: texture_2d<f32>;
@group(0) @binding(3) var coarse_position: texture_storage_2d<rgba32float, write>;
@group(0) @binding(4) var coarse_normal_depth: texture_storage_2d<rgba32float, write>;

@compute @workgroup_size(8, 8)
fn reduce_receivers(@builtin(global_invocation_id) id: vec3<u32>) {
    let coarse = textureDimensions(coarse_position);
    let display = textureDimensions(display_position);
    let k = reduce.scale;
    let pixel = vec2<i32>(min(id.xy * k + vec2<u32>((k - 1u) / 2u), display - 1u));
    let position = textureLoad(display_position, pixel, 0);
    let normal_depth = textureLoad(display_normal_depth, pixel, 0);
    if any(id.xy >= coarse) {
        return;
    }
    textureStore(coarse_position, id.xy, position);
    textureStore(coarse_normal_depth, id.xy, normal_depth);
}
