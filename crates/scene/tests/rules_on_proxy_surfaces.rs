//! The receiver-aware rules on the characters' own surfaces (docs/method.md section 4.1):
//! points sampled on every proxy of the default scene's mannequins, shaded as receivers of
//! that mannequin, get exactly the paper's rules from the mannequin's own proxies (so no new
//! artefact where self-shadowing needs them: only other objects' proxies are treated
//! differently), and with every proxy of the scene a finite irradiance that leaves
//! `[0, unshadowed]` at most [`OVERSHOOT`] farther than with the paper's rules, as receivers
//! of their own or of another object.

use glam::Vec3;
use proxygi_core::shader::{shade_point, Lighting};
use proxygi_core::{RuleSet, ShadeParams};
use proxygi_scene::Scene;

/// How much farther than the paper's rules the receiver-aware ones may take the direct term
/// outside `[0, unshadowed]` (as a fraction of the unshadowed irradiance). Both leave it: the
/// order-4 exponential of many overlapping log-visibility lobes rings, most at points buried
/// inside a character's other proxies (11% with the paper's rules here). A proxy kept whole
/// while mostly below the receiver's tangent plane (another object's, which the
/// receiver-aware rules no longer replace) adds a lobe below the horizon: measured 11.4%
/// (own object) and 13.6% (another's) against the paper's 11.1%. On the ground around sunk
/// spheres, where the rule set matters, `proxygi accuracy` shows no added bias.
const OVERSHOOT: f32 = 0.05;

/// Unit directions spread over the sphere (a spherical Fibonacci set).
fn directions(count: usize) -> impl Iterator<Item = Vec3> {
    (0..count).map(move |i| {
        let z = 1.0 - 2.0 * (i as f32 + 0.5) / count as f32;
        let phi = i as f32 * 2.399_963;
        let r = (1.0 - z * z).sqrt();
        Vec3::new(r * phi.cos(), z, r * phi.sin())
    })
}

#[test]
fn receivers_on_a_characters_own_proxies_keep_the_papers_rules() {
    let scene = Scene::default_scene();
    let proxies = scene.pose_at(scene.time).proxies;
    let lighting = Lighting::new(scene.environment.sh);
    let paper = ShadeParams { rules: RuleSet::Paper, ..ShadeParams::default() };
    let aware = ShadeParams { rules: RuleSet::ReceiverAware, ..paper };
    let tables = proxygi_tables::smooth_clamp(
        &proxygi_tables::generate(&proxygi_tables::TableSpec::default()),
        paper.eta_shadow,
        paper.eta_indirect,
    );
    let sphere = proxies[0].object;
    let mut own_points = 0;
    let (mut overshoot_own, mut overshoot_other) = ((0.0f32, 0.0f32), (0.0f32, 0.0f32));
    let mut changed_as_other = 0;
    for proxy in proxies.iter().filter(|p| p.object != sphere) {
        let character: Vec<_> = proxies.iter().copied().filter(|q| q.object == proxy.object).collect();
        for n in directions(64) {
            let p = proxy.center + n * proxy.radius;
            let own = |params| shade_point(p, n, proxy.object, &character, &lighting, params, &tables);
            let (a, b) = (own(&paper), own(&aware));
            assert_eq!(a.direct, b.direct, "own surface of {proxy:?} at {n}");
            assert_eq!(a.indirect, b.indirect, "own surface of {proxy:?} at {n}");
            own_points += 1;
            // With every proxy of the scene, as the point's own object's or the sphere's
            // receiver: finite, not negative, and at most OVERSHOOT above the unshadowed
            // irradiance (module doc).
            for (object, worst) in [(proxy.object, &mut overshoot_own), (sphere, &mut overshoot_other)] {
                let with = |params| shade_point(p, n, object, &proxies, &lighting, params, &tables);
                let (by_paper, by_aware) = (with(&paper), with(&aware));
                assert!(by_aware.direct.is_finite(), "{p} on object {object}: {:?}", by_aware.direct);
                // Relative to the unshadowed irradiance, how far each rule set leaves [0, 1].
                let unshadowed = by_aware.unshadowed.max(Vec3::splat(1e-6));
                let outside = |d: Vec3| {
                    let r = d / unshadowed;
                    (r.max_element() - 1.0).max(-r.min_element()).max(0.0)
                };
                worst.0 = worst.0.max(outside(by_paper.direct));
                worst.1 = worst.1.max(outside(by_aware.direct));
            }
            let other = shade_point(p, n, sphere, &character, &lighting, &aware, &tables);
            changed_as_other += usize::from((other.direct - a.direct).length() > 1e-3 * a.direct.length());
        }
    }
    assert!(own_points > 1000, "{own_points} points");
    eprintln!(
        "direct outside [0, unshadowed], worst (paper, receiver-aware): {overshoot_own:?} as their own object's \
         receivers, {overshoot_other:?} as another's"
    );
    assert!(
        overshoot_own.1 <= overshoot_own.0 + OVERSHOOT && overshoot_other.1 <= overshoot_other.0 + OVERSHOOT
    );
    // Seen as another object's receivers, many of these points lie inside or on other proxies
    // of their character, which the rules still treat; the rest change.
    assert!(changed_as_other > 0, "no point changed when it left its own object");
}
