fn main() {
    for a in std::env::args().skip(1) {
        let s = proxygi_scene::Scene::load(std::path::Path::new(&a)).unwrap();
        let t0 = std::time::Instant::now();
        let d = s.animation_duration();
        let mut lo = glam::Vec3::splat(1e9); let mut hi = -lo;
        for k in 0..10 { let pose = s.pose_at(k as f32 * d / 10.0);
          for m in proxygi_scene::posed_triangles(&s, &pose).iter().filter(|m| s.meshes[m.mesh].name != "ground") { for p in &m.positions { lo = lo.min(*p); hi = hi.max(*p); } } }
        println!("{a}: dur {d} bounds over time (no plane) {lo} {hi} ({:?}) fit {:?}", t0.elapsed(), s.fit_report());
    }
}
