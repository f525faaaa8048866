// The vertex-based baseline (SHEXP; PG07 Fig. 6, left): every receiver vertex shaded from
// the whole proxy list, then the mesh rasterized with the per-vertex irradiance interpolated
// across each triangle (Gouraud).
//
// Assembled after the accumulation's shared snippets (`accumulate/common.wgsl`, `sh.wgsl`,
// `proxy_terms.wgsl`, `shade.wgsl`, `proxygi-tables`' `tables.wgsl`, `proxygi-core`'s
// `product_gen.wgsl`): `shade_from_scratch` is the accumulation's own per-point shader, so both
// methods shade a point identically and differ only in where they sample.
//
// `GpuVertexShade` and the layouts of vertex_baseline/mod.rs in Rust; the layout test (`crates/passes/src/layout_check.rs`) compares
// them.

// One vertex's irradiance: rgb, w = 1.
struct VertexShade {
    direct: vec4<f32>,
    indirect: vec4<f32>,
}

@group(1) @binding(0) var<storage, read> vertex_positions: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read> vertex_normals: array<vec4<f32>>;
@group(1) @binding(2) var<storage, read_write> vertex_shades: array<VertexShade>;

// `load_transfer` first and no early return: see shade.wgsl. The dispatch covers the
// vertices, so there is at least one; the surplus threads shade the last again and store
// nothing.
@compute @workgroup_size(SHADE_GROUP)
fn shade_vertices(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32) {
    load_transfer(local);
    let count = arrayLength(&vertex_positions);
    let i = min(id.x, count - 1u);
    // position.w: the vertex's object id (`ReceiverMesh::objects`).
    let position = vertex_positions[i];
    let shade = shade_from_scratch(position.xyz, vertex_normals[i].xyz, position.w);
    if id.x < count {
        vertex_shades[i] = VertexShade(vec4<f32>(shade.direct, 1.0), vec4<f32>(shade.indirect, 1.0));
    }
}

struct RasterIn {
    @location(0) position: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) albedo: vec4<f32>,
    @location(3) direct: vec4<f32>,
    @location(4) indirect: vec4<f32>,
}

struct RasterOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo: vec3<f32>,
    @location(3) direct: vec3<f32>,
    @location(4) indirect: vec3<f32>,
}

// `params.clip_from_world` is the display's transform (the same `FrameView` as the
// image-space method's receivers).
@vertex
fn raster_vs(in: RasterIn) -> RasterOut {
    var out: RasterOut;
    out.clip = params.clip_from_world * vec4<f32>(in.position.xyz, 1.0);
    out.world = in.position.xyz;
    out.normal = in.normal.xyz;
    out.albedo = in.albedo.rgb;
    out.direct = in.direct.rgb;
    out.indirect = in.indirect.rgb;
    return out;
}

// Four Rgba32Float targets (64 bytes per sample, the limit the passes request); the albedo
// rides in the spare w components.
struct RasterLayers {
    // Direct irradiance rgb, albedo.r.
    @location(0) direct: vec4<f32>,
    // Indirect irradiance rgb, albedo.g.
    @location(1) indirect: vec4<f32>,
    // World position xyz, albedo.b.
    @location(2) position: vec4<f32>,
    // Unit normal xyz, w = 1 where a receiver exists.
    @location(3) normal: vec4<f32>,
}

@fragment
fn raster_fs(in: RasterOut) -> RasterLayers {
    var n = in.normal;
    let len = length(n);
    if len > 0.0 {
        n = n / len;
    }
    return RasterLayers(
        vec4<f32>(in.direct, in.albedo.r),
        vec4<f32>(in.indirect, in.albedo.g),
        vec4<f32>(in.world, in.albedo.b),
        vec4<f32>(n, 1.0),
    );
}
