use std::path::Path;
use proxygi_scene::proxies::fit::{fit_proxies, FitOptions};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = proxygi_scene::load_gltf(Path::new(&args[1])).unwrap();
    let opts = FitOptions { max_spheres_per_joint: 2, ..FitOptions::default() };
    let px = fit_proxies(&model, &opts);
    let mut by: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for p in px {
        let o = p.offset;
        by.entry(model.nodes[p.node].name.clone()).or_default().push(format!("{{\"offset\": [{:.3}, {:.3}, {:.3}], \"radius\": {:.3}}}", o.x, o.y, o.z, p.radius));
    }
    let lines: Vec<String> = by.iter().map(|(k, v)| format!("  \"{k}\": [{}]", v.join(", "))).collect();
    println!("{{\n{}\n}}", lines.join(",\n"));
}
