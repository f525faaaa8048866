//! SHEXP's self-shadowing replacement rules for a proxy near the receiver's tangent plane
//! (docs/method.md section 4; PG07 section 3 and its conclusion), and the receiver-aware
//! rule set that applies them only where self-shadowing needs them ([`RuleSet`]).
//!
//! With receiver `p`, unit normal `n`, proxy centre `c`, radius `r` and signed height
//! `h = (c - p) . n`, the checks run in this order:
//!
//! 1. `h <= -r (1 - BELOW_PLANE_TOLERANCE)`: the proxy lies below the tangent plane (or
//!    touches it from below within rounding): **ignored**.
//! 2. `p` strictly inside the proxy (`|c - p| < r`) and `h <= 0`: **ignored** (the proxy's
//!    upper part would block the whole sky above `p`, which SHEXP judges worse than nothing).
//! 3. `h < r` (so `-r < h < r`, the proxy straddles the plane; this includes `p` inside with
//!    `h > 0`, since inside implies `h <= |c - p| < r`): **replaced** by the sphere whose
//!    diameter runs from the plane up to the proxy's top point, `c' = c + n (r - h)/2`,
//!    `r' = (r + h)/2`. It rests on the plane (`h' = r'`), so `p` is never inside it.
//! 4. Otherwise (`h >= r`): **kept**.
//!
//! Check 2 precedes 3 because a receiver inside the proxy with `h <= 0` also satisfies
//! `-r < h < r`.
//!
//! Continuity: the effective sphere is continuous across `h = r` (the replacement is the
//! proxy itself there). At the bottom it jumps from radius `BELOW_PLANE_TOLERANCE r / 2` to
//! nothing: without the tolerance the replacement would shrink to a point, but a receiver
//! lying on the proxy's own surface (a sphere shading itself, `h = -r` up to rounding) then
//! got a sphere of radius at the rounding level resting on the plane at `p` itself, whose
//! `alpha = r'/d` is a ratio of two rounding errors: anything up to full occlusion, which
//! showed as dark and colour-bled speckles at the vertices of the vertex baseline's sphere.
//! A replacement that small subtends at most about `tolerance r / (2 l)` at a receiver `l`
//! to the side, so the jump is invisible everywhere else. It also jumps where
//! `p` crosses the proxy's surface with `h <= 0` (replaced sphere of radius `(r + h)/2` on one
//! side, nothing on the other) and at `h = 0` inside (radius `r/2` against nothing): the known
//! artifacts PG07's conclusion names.

use glam::{DVec3, Vec3};
use serde::{Deserialize, Serialize};

/// Which rules decide what a proxy near a receiver's tangent plane contributes.
///
/// The paper's rules exist for self-shadowing: a receiver on a character's surface lies on
/// or inside the character's own proxies, whose caps would otherwise black out its sky. But
/// they also fire for every proxy that merely crosses a receiver's tangent plane from
/// elsewhere, e.g. a sphere sunk into the ground seen from the ground beside it, and there
/// they replace what the receiver sees with a smaller sphere. From such a receiver the
/// directions to the proxy's part below the plane lie below the horizon, where the clamped
/// cosine is zero, so the unchanged sphere already shows exactly its visible part.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RuleSet {
    /// No rules: every proxy the oracle admits is used unchanged.
    Off,
    /// SHEXP's rules (module doc) at every receiver, as PG07.
    #[default]
    Paper,
    /// Only a proxy entirely below the tangent plane is dropped everywhere (it blocks
    /// nothing above the horizon); the paper's rules apply where the receiver lies on the
    /// proxy's own object or on or inside the proxy (within [`BELOW_PLANE_TOLERANCE`] of
    /// its radius); every other proxy is kept unchanged.
    ReceiverAware,
}

crate::impl_choice!(RuleSet {
    Off => ("off", "off", "No rules: every proxy the coverage oracle admits is used unchanged."),
    Paper => ("paper", "SHEXP's (PG07)", "SHEXP's self-shadowing replacement rules at every receiver, as PG07."),
    ReceiverAware => ("receiver_aware", "receiver-aware", "The paper's rules only on a proxy's own object and inside it; proxies below the tangent plane dropped everywhere (docs/method.md 4)."),
});
#[cfg(feature = "clap")]
crate::impl_value_enum!(RuleSet);

impl RuleSet {
    /// The index the GPU's `params.rules` carries (`proxy_terms.wgsl`).
    #[must_use]
    pub fn gpu_index(self) -> u32 {
        match self {
            Self::Off => 0,
            Self::Paper => 1,
            Self::ReceiverAware => 2,
        }
    }
}

/// Relative tolerance of check 1: proxies with `h <= -r (1 - tolerance)` count as below the
/// tangent plane (module doc). Far above f32 rounding (about 1e-7), far below anything
/// visible. The passes' `proxy_terms.wgsl` declares the same constant (their naga test
/// `wgsl_constants_match_core` compares the two).
pub const BELOW_PLANE_TOLERANCE: f32 = 1e-4;

/// What the rules make of one proxy for one receiver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RuleOutcome<V, S> {
    /// Use the proxy unchanged.
    Keep,
    /// Use this sphere (centre, radius) instead.
    Replaced(V, S),
    /// The proxy contributes nothing.
    Ignored,
}

impl<V: Copy, S: Copy> RuleOutcome<V, S> {
    /// The sphere to shade with, given the original `(center, radius)`, or `None` if ignored.
    #[must_use]
    pub fn resolve(self, center: V, radius: S) -> Option<(V, S)> {
        match self {
            Self::Keep => Some((center, radius)),
            Self::Replaced(c, r) => Some((c, r)),
            Self::Ignored => None,
        }
    }
}

macro_rules! apply_rules_impl {
    ($p:expr, $n:expr, $center:expr, $radius:expr, $tolerance:expr) => {{
        let (p, n, c, r) = ($p, $n, $center, $radius);
        let offset = c - p;
        let h = offset.dot(n);
        if h <= -r * (1.0 - $tolerance) {
            RuleOutcome::Ignored
        } else if h <= 0.0 && offset.length_squared() < r * r {
            RuleOutcome::Ignored
        } else if h < r {
            RuleOutcome::Replaced(c + n * (0.5 * (r - h)), 0.5 * (r + h))
        } else {
            RuleOutcome::Keep
        }
    }};
}

macro_rules! rule_set_impl {
    ($set:expr, $p:expr, $n:expr, $center:expr, $radius:expr, $own:expr, $tolerance:expr, $paper:ident) => {{
        let (p, n, c, r) = ($p, $n, $center, $radius);
        match $set {
            RuleSet::Off => RuleOutcome::Keep,
            RuleSet::Paper => $paper(p, n, c, r),
            RuleSet::ReceiverAware => {
                let offset = c - p;
                let reach = r * (1.0 + $tolerance);
                if offset.dot(n) <= -r * (1.0 - $tolerance) {
                    RuleOutcome::Ignored
                } else if $own || offset.length_squared() < reach * reach {
                    $paper(p, n, c, r)
                } else {
                    RuleOutcome::Keep
                }
            }
        }
    }};
}

/// What rule set `set` makes of the proxy `(center, radius)` at receiver `p` with unit
/// normal `n`, in f32 as the GPU; `own`: the receiver lies on the proxy's own object.
#[must_use]
pub fn apply_rule_set(
    set: RuleSet,
    p: Vec3,
    n: Vec3,
    center: Vec3,
    radius: f32,
    own: bool,
) -> RuleOutcome<Vec3, f32> {
    rule_set_impl!(set, p, n, center, radius, own, BELOW_PLANE_TOLERANCE, apply_rules)
}

/// [`apply_rule_set`] in f64.
#[must_use]
pub fn apply_rule_set_f64(
    set: RuleSet,
    p: DVec3,
    n: DVec3,
    center: DVec3,
    radius: f64,
    own: bool,
) -> RuleOutcome<DVec3, f64> {
    rule_set_impl!(set, p, n, center, radius, own, f64::from(BELOW_PLANE_TOLERANCE), apply_rules_f64)
}

/// The replacement rules (module doc) in f32, as the GPU applies them. `n` must be unit length.
#[must_use]
pub fn apply_rules(p: Vec3, n: Vec3, center: Vec3, radius: f32) -> RuleOutcome<Vec3, f32> {
    apply_rules_impl!(p, n, center, radius, BELOW_PLANE_TOLERANCE)
}

/// [`apply_rules`] in f64 (the same tolerance).
#[must_use]
pub fn apply_rules_f64(p: DVec3, n: DVec3, center: DVec3, radius: f64) -> RuleOutcome<DVec3, f64> {
    apply_rules_impl!(p, n, center, radius, f64::from(BELOW_PLANE_TOLERANCE))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const P: DVec3 = DVec3::new(0.3, -0.2, 0.5);

    #[test]
    fn below_the_plane_is_ignored() {
        let out = apply_rules_f64(P, DVec3::Z, P + DVec3::new(2.0, 0.0, -1.0), 1.0);
        assert_eq!(out, RuleOutcome::Ignored);
        assert_eq!(apply_rules_f64(P, DVec3::Z, P + DVec3::new(0.0, 5.0, -3.0), 1.0), RuleOutcome::Ignored);
    }

    #[test]
    fn above_the_plane_is_kept() {
        assert_eq!(apply_rules_f64(P, DVec3::Z, P + DVec3::new(4.0, 0.0, 1.0), 1.0), RuleOutcome::Keep);
        assert_eq!(apply_rules_f64(P, DVec3::Z, P + DVec3::new(0.0, 0.0, 3.0), 1.0), RuleOutcome::Keep);
    }

    #[test]
    fn straddling_outside_is_replaced_by_the_sphere_on_the_plane() {
        let c = P + DVec3::new(3.0, 0.0, 0.4);
        match apply_rules_f64(P, DVec3::Z, c, 1.0) {
            RuleOutcome::Replaced(c2, r2) => {
                // Diameter from the plane (height 0) to the top (height h + r = 1.4).
                assert!((r2 - 0.7).abs() < 1e-15);
                assert!((c2 - (P + DVec3::new(3.0, 0.0, 0.7))).length() < 1e-15);
                assert!(((c2 - P).z - r2).abs() < 1e-15, "rests on the plane");
            }
            other => panic!("expected a replacement, got {other:?}"),
        }
        // Below the centre but above -r: still replaced, smaller.
        match apply_rules_f64(P, DVec3::Z, P + DVec3::new(3.0, 0.0, -0.6), 1.0) {
            RuleOutcome::Replaced(_, r2) => assert!((r2 - 0.2).abs() < 1e-15),
            other => panic!("expected a replacement, got {other:?}"),
        }
    }

    #[test]
    fn inside_at_or_below_the_centre_is_ignored() {
        assert_eq!(apply_rules_f64(P, DVec3::Z, P + DVec3::new(0.2, 0.0, -0.1), 1.0), RuleOutcome::Ignored);
        assert_eq!(apply_rules_f64(P, DVec3::Z, P + DVec3::new(0.2, 0.0, 0.0), 1.0), RuleOutcome::Ignored);
    }

    #[test]
    fn inside_above_the_centre_is_replaced_and_p_ends_outside() {
        let c = P + DVec3::new(0.2, 0.1, 0.3);
        match apply_rules_f64(P, DVec3::Z, c, 1.0) {
            RuleOutcome::Replaced(c2, r2) => {
                assert!((r2 - 0.65).abs() < 1e-15);
                assert!((c2 - P).length() >= r2);
            }
            other => panic!("expected a replacement, got {other:?}"),
        }
    }

    #[test]
    fn f32_matches_f64_and_resolve() {
        let (p, n) = (Vec3::new(0.3, -0.2, 0.5), Vec3::new(0.0, 0.6, 0.8));
        for c in [Vec3::new(1.0, 2.0, 1.5), Vec3::new(0.3, 0.1, 0.6), Vec3::new(0.0, -3.0, -2.0)] {
            let (a, b) =
                (apply_rules(p, n, c, 0.9), apply_rules_f64(p.as_dvec3(), n.as_dvec3(), c.as_dvec3(), 0.9));
            match (a.resolve(c, 0.9), b.resolve(c.as_dvec3(), 0.9)) {
                (Some((ca, ra)), Some((cb, rb))) => {
                    assert!((ca.as_dvec3() - cb).length() < 1e-6 && (f64::from(ra) - rb).abs() < 1e-6);
                }
                (None, None) => {}
                other => panic!("f32 and f64 disagree: {other:?}"),
            }
        }
        assert_eq!(RuleOutcome::<Vec3, f32>::Keep.resolve(Vec3::X, 2.0), Some((Vec3::X, 2.0)));
        assert_eq!(RuleOutcome::<Vec3, f32>::Ignored.resolve(Vec3::X, 2.0), None);
    }

    /// A receiver on the proxy's own surface with the normal pointing away from the centre
    /// (a sphere shading itself: `sphere_mesh` puts vertex `c + r n` at normal `n`) has the
    /// proxy touching its tangent plane from below: ignored at every f32 rounding of `p`,
    /// `n` and `h`, including those where `h > -r`.
    #[test]
    fn a_receiver_on_the_proxys_own_surface_ignores_it() {
        let mut above = 0;
        for (c, r) in
            [(Vec3::new(2.1, 0.55, -1.3), 0.55f32), (Vec3::new(-0.37, 1.9, 4.2), 1.7), (Vec3::ZERO, 0.01)]
        {
            for i in 0..4000 {
                let t = (i as f32 * 0.618_034).fract() * std::f32::consts::PI;
                let ph = (i as f32 * 0.754_877).fract() * std::f32::consts::TAU;
                let n = Vec3::new(t.sin() * ph.cos(), t.cos(), t.sin() * ph.sin()).normalize();
                let p = c + r * n;
                above += usize::from((c - p).dot(n) > -r);
                assert_eq!(
                    apply_rules(p, n, c, r),
                    RuleOutcome::Ignored,
                    "p = {p}, n = {n}, c = {c}, r = {r}"
                );
            }
        }
        // The tolerance is what ignores these: rounding lifts h above -r for some of them.
        assert!(above > 0, "no receiver had h > -r; the test exercises nothing");
    }

    #[test]
    fn receiver_aware_keeps_a_sunk_sphere_seen_from_beside_it() {
        // The ground beside a sphere sunk to 40% of its radius: the paper replaces it.
        let c = P + DVec3::new(3.0, 0.0, -0.4);
        assert!(matches!(apply_rules_f64(P, DVec3::Z, c, 1.0), RuleOutcome::Replaced(..)));
        let aware = |own| apply_rule_set_f64(RuleSet::ReceiverAware, P, DVec3::Z, c, 1.0, own);
        assert_eq!(aware(false), RuleOutcome::Keep);
        assert_eq!(aware(true), apply_rules_f64(P, DVec3::Z, c, 1.0), "its own object: the paper's rule");
        assert_eq!(apply_rule_set_f64(RuleSet::Off, P, DVec3::Z, c, 1.0, true), RuleOutcome::Keep);
        assert_eq!(
            apply_rule_set_f64(RuleSet::Paper, P, DVec3::Z, c, 1.0, false),
            apply_rules_f64(P, DVec3::Z, c, 1.0)
        );
    }

    #[test]
    fn receiver_aware_drops_below_the_plane_and_applies_the_paper_inside() {
        let below = P + DVec3::new(2.0, 0.0, -1.5);
        let aware = |c, own| apply_rule_set_f64(RuleSet::ReceiverAware, P, DVec3::Z, c, 1.0, own);
        assert_eq!(aware(below, false), RuleOutcome::Ignored);
        // Inside the proxy, or on its surface, of another object: still the paper's rules.
        for c in
            [P + DVec3::new(0.2, 0.0, -0.1), P + DVec3::new(0.2, 0.1, 0.3), P + DVec3::new(1.0, 0.0, 0.0)]
        {
            assert_eq!(aware(c, false), apply_rules_f64(P, DVec3::Z, c, 1.0), "c = {c}");
        }
        // f32 agrees with f64.
        let c = Vec3::new(3.3, -0.2, 0.1);
        let a = apply_rule_set(RuleSet::ReceiverAware, P.as_vec3(), Vec3::Z, c, 1.0, false);
        assert_eq!(a, RuleOutcome::Keep);
    }

    fn effective(p: DVec3, n: DVec3, c: DVec3, r: f64) -> (DVec3, f64) {
        // An ignored proxy is a sphere of radius 0; its centre does not matter.
        apply_rules_f64(p, n, c, r).resolve(c, r).unwrap_or((c, 0.0))
    }

    fn unit(t: f64, ph: f64) -> DVec3 {
        DVec3::new(t.sin() * ph.cos(), t.sin() * ph.sin(), t.cos())
    }

    proptest! {
        // Continuity across h = r, and the bounded jump at h = -r (1 - tolerance), with the
        // proxy laterally outside: moving the centre by 2e-9 along n moves the effective
        // sphere by at most about that much (the replacement is 1/2-Lipschitz in h), plus
        // tolerance r / 2 at the bottom.
        #[test]
        fn continuous_across_top_and_bottom(t in 0.0..3.1f64, ph in 0.0..6.2f64, lateral in 1.5..5.0f64, r in 0.1..1.0f64,
                                             lat_dir in 0.0..6.2f64, top in proptest::bool::ANY) {
            let n = unit(t, ph);
            let tangent = n.any_orthonormal_vector();
            let side = (tangent * lat_dir.cos() + n.cross(tangent) * lat_dir.sin()) * lateral;
            let tolerance = f64::from(BELOW_PLANE_TOLERANCE);
            let (h, jump) = if top { (r, 0.0) } else { (-r * (1.0 - tolerance), 0.5 * tolerance * r) };
            let eps = 1e-9;
            let (c_lo, r_lo) = effective(P, n, P + side + n * (h - eps), r);
            let (c_hi, r_hi) = effective(P, n, P + side + n * (h + eps), r);
            prop_assert!((r_hi - r_lo).abs() <= jump + 2.0 * eps);
            if r_lo > 0.0 && r_hi > 0.0 {
                prop_assert!((c_hi - c_lo).length() <= 4.0 * eps);
            }
        }

        // Invariants: a replaced sphere rests on the plane at the proxy's footprint, lies
        // inside the original, and never contains p.
        #[test]
        fn replacement_invariants(t in 0.0..3.1f64, ph in 0.0..6.2f64, off in proptest::array::uniform3(-2.0..2.0f64), r in 0.05..1.5f64) {
            let n = unit(t, ph);
            let c = P + DVec3::from(off);
            if let RuleOutcome::Replaced(c2, r2) = apply_rules_f64(P, n, c, r) {
                prop_assert!(r2 > 0.0 && r2 < r);
                prop_assert!(((c2 - P).dot(n) - r2).abs() < 1e-12);
                prop_assert!((c2 - c).length() + r2 <= r + 1e-12);
                prop_assert!((c2 - P).length() >= r2 - 1e-12);
            }
        }
    }
}
