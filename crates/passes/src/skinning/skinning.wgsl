// GPU linear-blend skinning of every vertex of the scene in one dispatch.
//
// p_world = M p_bind, n_world ~ cof(M3) n_bind, with M = sum_k w_k palette[j_k]
// (`world_from_bind` matrices). All palettes of the frame are concatenated into one array;
// `palette_offsets[v.palette]` is where the vertex's palette starts. cof(M3) =
// det(M3) M3^-T transforms normals correctly under non-uniform scale without a division;
// its sign is corrected by sign(det) so that mirrored meshes keep outward normals (as
// `proxygi_scene::skinning::transform_normal`, the CPU reference, does).
//
// `skinning/gpu_data.rs` in Rust; the layout test (`crates/passes/src/layout_check.rs`) compares them.

struct SkinVertex {
    position: vec3<f32>,
    palette: u32,
    normal: vec3<f32>,
    _pad: u32,
    joints: vec4<u32>,
    weights: vec4<f32>,
}

struct Params {
    vertex_count: u32,
    matrix_count: u32,
    palette_count: u32,
    _pad: u32,
}

const WORKGROUP_SIZE: u32 = 64u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> vertices: array<SkinVertex>;
@group(0) @binding(2) var<storage, read> palette: array<mat4x4<f32>>;
@group(0) @binding(3) var<storage, read> palette_offsets: array<u32>;
@group(0) @binding(4) var<storage, read_write> out_positions: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> out_normals: array<vec4<f32>>;

fn joint_matrix(base: u32, j: u32) -> mat4x4<f32> {
    // Joints were validated against the pose on the CPU; the clamp only guards the read.
    return palette[min(base + j, params.matrix_count - 1u)];
}

@compute @workgroup_size(64)
fn skin(
    @builtin(global_invocation_id) id: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = id.x + id.y * groups.x * WORKGROUP_SIZE;
    if (i >= params.vertex_count) {
        return;
    }
    let v = vertices[i];
    let base = palette_offsets[min(v.palette, params.palette_count - 1u)];
    let m = v.weights.x * joint_matrix(base, v.joints.x)
        + v.weights.y * joint_matrix(base, v.joints.y)
        + v.weights.z * joint_matrix(base, v.joints.z)
        + v.weights.w * joint_matrix(base, v.joints.w);
    let p = m * vec4<f32>(v.position, 1.0);
    let a = m[0].xyz;
    let b = m[1].xyz;
    let c = m[2].xyz;
    let cofactor = mat3x3<f32>(cross(b, c), cross(c, a), cross(a, b));
    let det_sign = select(1.0, -1.0, dot(a, cross(b, c)) < 0.0);
    let n = cofactor * v.normal * det_sign;
    let len = length(n);
    var n_world = vec3<f32>(0.0);
    if (len > 0.0) {
        n_world = n / len;
    }
    out_positions[i] = vec4<f32>(p.xyz, 1.0);
    out_normals[i] = vec4<f32>(n_world, 0.0);
}
