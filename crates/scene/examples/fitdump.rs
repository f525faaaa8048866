use std::path::Path;
use proxygi_scene::proxies::fit::{fit_proxies, FitOptions};
use proxygi_scene::proxies::coverage::fit_report;
use proxygi_scene::asset::Binding;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = if args[1] == "mannequin" { proxygi_scene::mannequin::mannequin() } else { proxygi_scene::load_gltf(Path::new(&args[1])).unwrap() };
    let rest = model.model_from_nodes(&model.local_pose(None, 0.0));
    let mut tris = Vec::new();
    for p in &model.primitives {
        let m = match p.binding { Binding::Skin(_) => glam::Mat4::IDENTITY, Binding::Node(n) => rest[n] };
        for t in p.indices.chunks_exact(3) { tris.push([0,1,2].map(|k| m.transform_point3(p.vertices[t[k] as usize].position))); }
    }
    // bind model_from_node per node
    let mut bind = rest.clone();
    for s in &model.skins { for (j, &n) in s.joints.iter().enumerate() { bind[n] = s.inverse_bind[j].inverse(); } }
    for pct in [0.6f32, 0.7, 0.8, 0.9] {
        for k in [1usize, 2, 3] {
            let opts = FitOptions { percentile: pct, max_spheres_per_joint: k, ..FitOptions::default() };
            let t0 = std::time::Instant::now();
            let px = fit_proxies(&model, &opts);
            let el = t0.elapsed();
            let proxies: Vec<proxygi_core::Proxy> = px.iter().map(|b| { let (c, r) = b.world(&bind[b.node]); proxygi_core::Proxy { center: c, radius: r, albedo: b.albedo } }).collect();
            let r = fit_report(model.name.clone(), &tris, &proxies);
            println!("pct {pct} k {k}: n {} cov {:.3} over {:.3} ratio {:.2} ({:?})", r.proxies, r.volume_covered_fraction, r.volume_overshoot_fraction, r.volume_covered_fraction / (1.0 - r.volume_overshoot_fraction), el);
        }
    }
}
