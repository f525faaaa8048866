//! Receiver setup against CPU ray casts through pixel centres: on the built-in "spheres"
//! scene (a ground plane and a tessellated sphere), at display resolution and in the
//! receiver buffer for several scales. The plane is also checked against the analytic
//! ray-plane intersection.

mod common;

use glam::{DVec3, UVec2, Vec2, Vec3, Vec4};
use proxygi_passes::readback;
use proxygi_passes::view::FrameView;
use proxygi_scene::{posed_triangles, PosedMesh, Scene};

/// A CPU hit: position, interpolated unit normal, and the smallest barycentric weight
/// (how far inside its triangle the hit lies).
struct Hit {
    position: DVec3,
    normal: DVec3,
    inside: f64,
    /// The render mesh hit ([`PosedMesh::mesh`]).
    mesh: usize,
}

/// Closest ray-triangle hit over all meshes (Moller-Trumbore in f64).
fn ray_cast(meshes: &[PosedMesh], origin: DVec3, dir: DVec3) -> Option<Hit> {
    let mut best: Option<(f64, Hit)> = None;
    for mesh in meshes {
        for tri in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize].as_dvec3());
            let (e1, e2) = (b - a, c - a);
            let p = dir.cross(e2);
            let det = e1.dot(p);
            if det.abs() < 1e-14 {
                continue;
            }
            let s = origin - a;
            let u = s.dot(p) / det;
            let q = s.cross(e1);
            let v = dir.dot(q) / det;
            let t = e2.dot(q) / det;
            if u < 0.0 || v < 0.0 || u + v > 1.0 || t <= 0.0 {
                continue;
            }
            if best.as_ref().is_some_and(|(bt, _)| *bt <= t) {
                continue;
            }
            let w = 1.0 - u - v;
            let [na, nb, nc] = [0, 1, 2].map(|k| mesh.normals[tri[k] as usize].as_dvec3());
            let mut normal = (na * w + nb * u + nc * v).normalize();
            if normal.dot(e1.cross(e2)) * dir.dot(e1.cross(e2)) > 0.0 {
                // The normal points away from the eye's side of the triangle: the receiver
                // pass flips such normals to the visible side.
                normal = -normal;
            }
            let hit = Hit { position: origin + dir * t, normal, inside: w.min(u).min(v), mesh: mesh.mesh };
            best = Some((t, hit));
        }
    }
    best.map(|(_, hit)| hit)
}

/// The ray through display pixel coordinates `pixel` (not necessarily a pixel centre).
fn pixel_ray(view: &FrameView, pixel: Vec2) -> (DVec3, DVec3) {
    let ndc = Vec2::new(2.0 * pixel.x / view.size.x as f32 - 1.0, 1.0 - 2.0 * pixel.y / view.size.y as f32);
    let far = view.world_from_clip * Vec4::new(ndc.x, ndc.y, 0.5, 1.0);
    let target = (far.truncate() / far.w).as_dvec3();
    let eye = view.eye.as_dvec3();
    (eye, (target - eye).normalize())
}

struct Frame {
    display: Vec<Vec4>,
    display_nd: Vec<Vec4>,
    coarse: Vec<Vec4>,
    coarse_nd: Vec<Vec4>,
    coarse_size: UVec2,
    view: FrameView,
}

fn rasterize(gpu: &proxygi_passes::Gpu, scene: &Scene, size: UVec2, scale: u32) -> Frame {
    let r = common::rasterize(gpu, scene, size, scale);
    let read = |t: &wgpu::Texture| readback::read_rgba32f(&gpu.device, &gpu.queue, t, "receivers").unwrap();
    Frame {
        display: read(&r.display.position),
        display_nd: read(&r.display.normal_depth),
        coarse: read(&r.coarse.position),
        coarse_nd: read(&r.coarse.normal_depth),
        coarse_size: r.coarse.size,
        view: r.view,
    }
}

/// Compares one receiver texel with the CPU ray through display coordinates `pixel`.
///
/// Tolerances: positions within 2e-4 of the eye distance (f32 perspective-correct
/// interpolation of world positions over a triangle versus the exact f64 intersection:
/// a few ulps of the vertex coordinates, scaled by the triangle's size over its depth;
/// the margin covers grazing triangles). Normals within 2e-3 (interpolated f32 unit
/// vectors, normalized per pixel). Depth consistent with the position to the same
/// tolerance. Hits within 1e-3 (barycentric) of a triangle edge are skipped: there the
/// rasterizer's tie-breaking may pick the neighbour. The position's w must be the hit
/// mesh's object id (`RenderMesh::object`).
fn check_texel(
    scene: &Scene,
    meshes: &[PosedMesh],
    view: &FrameView,
    pixel: Vec2,
    position: Vec4,
    nd: Vec4,
) -> bool {
    let (eye, dir) = pixel_ray(view, pixel);
    match ray_cast(meshes, eye, dir) {
        None => {
            assert_eq!(position.w, 0.0, "pixel {pixel}: GPU sees a receiver, the CPU ray misses");
            assert_eq!(nd, Vec4::ZERO, "background normal/depth is zero");
            false
        }
        Some(hit) if hit.inside < 1e-3 => false,
        Some(hit) => {
            let distance = (hit.position - eye).length();
            assert!(position.w > 0.0, "pixel {pixel}: CPU hit {:?}, GPU background", hit.position);
            let object = scene.meshes[hit.mesh].object;
            assert_eq!(position.w, object as f32, "pixel {pixel}: object id, mesh {}", hit.mesh);
            let dp = (position.truncate().as_dvec3() - hit.position).length();
            assert!(dp <= 2e-4 * distance, "pixel {pixel}: GPU {position} CPU {:?}", hit.position);
            let dn = (nd.truncate().as_dvec3() - hit.normal).length();
            assert!(dn <= 2e-3, "pixel {pixel}: normal GPU {nd} CPU {:?}", hit.normal);
            let z = (hit.position - eye).dot(view.view_dir.as_dvec3());
            assert!(
                (f64::from(nd.w) - z).abs() <= 2e-4 * distance,
                "pixel {pixel}: depth GPU {} CPU {z}",
                nd.w
            );
            true
        }
    }
}

#[test]
fn receivers_match_cpu_ray_casts_at_both_resolutions() {
    let gpu = common::gpu();
    let scene = Scene::builtin("spheres").expect("the built-in spheres scene");
    let size = UVec2::new(61, 47);
    for scale in [1, 2, 3, 4] {
        let frame = rasterize(&gpu, &scene, size, scale);
        let meshes = posed_triangles(&scene, &scene.pose_at(scene.time));
        let mut checked = 0;
        for y in 0..size.y {
            for x in 0..size.x {
                let i = (y * size.x + x) as usize;
                let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                if scale == 1 {
                    checked += usize::from(check_texel(
                        &scene,
                        &meshes,
                        &frame.view,
                        centre,
                        frame.display[i],
                        frame.display_nd[i],
                    ));
                }
            }
        }
        // Receiver texel (i, j) samples display coordinates ((i + 0.5) k, (j + 0.5) k).
        for j in 0..frame.coarse_size.y {
            for i in 0..frame.coarse_size.x {
                let t = (j * frame.coarse_size.x + i) as usize;
                let pixel = (Vec2::new(i as f32, j as f32) + 0.5) * scale as f32;
                checked += usize::from(check_texel(
                    &scene,
                    &meshes,
                    &frame.view,
                    pixel,
                    frame.coarse[t],
                    frame.coarse_nd[t],
                ));
            }
        }
        assert!(checked > 100, "scale {scale}: only {checked} texels compared");
    }
}

#[test]
fn ground_plane_receivers_are_exact_ray_plane_intersections() {
    let gpu = common::gpu();
    let scene = Scene::builtin("spheres").expect("the built-in spheres scene");
    let size = UVec2::new(64, 48);
    let frame = rasterize(&gpu, &scene, size, 1);
    let eye = frame.view.eye.as_dvec3();
    let mut checked = 0;
    for y in (0..size.y).step_by(3) {
        for x in (0..size.x).step_by(3) {
            let i = (y * size.x + x) as usize;
            let p = frame.display[i];
            // Plane texels: y = 0 within f32 rounding, normal +Y.
            if p.w != 1.0 || p.y.abs() > 1e-3 || frame.display_nd[i].y < 0.99 {
                continue;
            }
            let (origin, dir) = pixel_ray(&frame.view, Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            let t = -origin.y / dir.y;
            let hit = origin + dir * t;
            // Same tolerance reasoning as `check_texel`.
            let distance = (hit - eye).length();
            assert!(
                (p.truncate().as_dvec3() - hit).length() <= 2e-4 * distance,
                "pixel ({x}, {y}): GPU {p} analytic {hit:?}"
            );
            assert!((frame.display_nd[i].truncate() - Vec3::Y).length() < 1e-5);
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} plane texels");
}
