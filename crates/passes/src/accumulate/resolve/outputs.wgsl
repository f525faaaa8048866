// What the resolve and the reshade write (group 2, `Resolve::outputs_layout` in mod.rs): the
// displayed image always; with CAPTURE, also the linear layers the inspector and the EXR read
// (a normal frame writes none of them: issue "intermediate buffers on demand").

@group(2) @binding(0) var final_out: texture_storage_2d<rgba8unorm, write>;
@group(2) @binding(1) var beauty_out: texture_storage_2d<rgba32float, write>;
@group(2) @binding(2) var direct_out: texture_storage_2d<rgba32float, write>;
@group(2) @binding(3) var indirect_out: texture_storage_2d<rgba32float, write>;

// 1: also write `beauty_out`, `direct_out` and `indirect_out`.
override CAPTURE: u32 = 0u;

// Stores display pixel `pixel`'s results: its colour, and with CAPTURE its radiance
// (a = coverage) and irradiances (a = 1 where a receiver exists; 0 elsewhere).
fn store_pixel(pixel: vec2<i32>, receiver: bool, radiance: vec3<f32>, direct: vec3<f32>, indirect: vec3<f32>) {
    textureStore(final_out, pixel, display_color(radiance));
    if CAPTURE != 0u {
        let zero = vec4<f32>(0.0);
        let coverage = select(0.0, 1.0, receiver);
        textureStore(beauty_out, pixel, vec4<f32>(radiance, coverage));
        textureStore(direct_out, pixel, select(zero, vec4<f32>(direct, 1.0), receiver));
        textureStore(indirect_out, pixel, select(zero, vec4<f32>(indirect, 1.0), receiver));
    }
}
