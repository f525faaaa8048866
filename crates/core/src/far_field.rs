//! The far field of the proxies (beyond the paper; docs/method.md 6.8): their light and
//! shadow beyond the spheres of influence.
//!
//! PG07 section 4.1 gives each proxy's shadow and indirect light only inside its spheres of
//! influence, `|p - c_i| < eta r_i`. One proxy beyond them is small, a crowd's many are not:
//! against the all-bounce truth the mannequins' ground lacked a third of its indirect light
//! at `eta = 20`, and its direct term was 1.3% too bright. Far from an object, its proxies are
//! small diffuse spheres seen from nearly one direction, and one term per object holds them.
//!
//! **One proxy, far.** Proxy `i` seen from `p` at distance `D` along the unit `d` (towards the
//! proxy) covers the solid angle `Omega_i = pi r_i^2 / D^2`. Its visible disc's radiance,
//! averaged, is `rho_i/pi` times its irradiance `Lhat_i` convolved with the clamped cosine over
//! `pi` and read at `-d`: band factors `(1, 2/3, 1/4)` (the averaged operator's `D(theta)` at
//! `theta = 0`, PG07 eq. 14-15), with `(-1)^l` for the antipode. So it adds the light
//! `rho_i r_i^2 k_i(d) H3(N . d) / D^2`, with `k_i(d) = sum_l a_l b_l(d)`, `a = (1, -2/3, 1/4)`,
//! `b_l` the band sums of `Lhat_i` at `d`, and `H3` the order-3 clamped cosine the near
//! operators use (`zh3_dot` of a point's visibility: `1/4 + c/2 + 5/16 P_2(c)`); and it hides
//! the sky behind it, `-pi r_i^2 L_sky(d) H3(N . d) / D^2`. Since `H3(N . d) = sum_j y_j(d)
//! H_j(N)` for the clamped cosine `H(N)` of PG07 eq. 10, the shadow is the exitance
//! `e_j = -pi r_i^2 L_sky(d) y_j(d) / D^2` ([`FarField::shadow`]).
//!
//! **One object, far** ([`FarCluster`]). With `d` and `D` taken from the object's centre `C`
//! (the proxies' centres weighted by `r_i^2`), the object's proxies sum to the light
//! `S(d) H3(N . d) / D^2`, `S = sum_i rho_i r_i^2 a_l Lhat_i` (RGB, order 2: band 2, weighed
//! by `a_2 = 1/4`, moved no accuracy number by 0.05 points, and each coefficient is a load
//! inside the GPU's loop over the objects), and the shadow
//! of `A = sum_i pi r_i^2`: one SH evaluation per object. Proxy `i` is surely beyond its
//! shadow's sphere where `|p - C| >= |c_i - C| + eta_shadow r_i`, and beyond its light's
//! where `|p - C| >= |c_i - C| + eta_indirect r_i`, so no term is counted twice. The
//! [`FAR_LEVELS`] levels' reaches are quantiles of these `2n` distances, and level `k` sums
//! the shadows and the lights whose distance is within its reach (cumulative): a receiver
//! takes the last level whose reach it lies beyond. With unequal etas each term joins at its
//! own distance, so raising one eta does not leave the other term a gap. Proxies without an object
//! ([`crate::NO_OBJECT`]) are each their own cluster, exact there. The light is added after
//! eq. 12's overlap normalization: far proxies are small and apart, so their solid angles do
//! not overlap.

// The loops index several SH vectors by the same coefficient number, as the formulas do.
#![allow(clippy::needless_range_loop)]

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use crate::basis::{band_of, sh16, sh16_f64};
use crate::{IndirectOperator, ObjectId, Proxy, ShadeParams, NO_OBJECT};

/// The far disc's band factors `a_l` at `d` (module doc): `(1, 2/3, 1/4)` with `(-1)^l`, to
/// the emission's order 2.
pub const FAR_BAND_FACTORS: [f32; 2] = [1.0, -2.0 / 3.0];

/// Coefficients of a far emission: order 2.
pub const FAR_COEFFICIENTS: usize = 4;

/// `H3(c) = sum_l g_l sqrt((2l+1)/(4 pi)) P_l(c)` of the order-3 clamped cosine: the
/// coefficients `(1/4, 1/2, 5/16)` of `P_0, P_1, P_2`.
pub const FAR_COSINE: [f32; 3] = [0.25, 0.5, 0.3125];

/// Levels per cluster: its proxies in groups by the distance beyond which each is far.
pub const FAR_LEVELS: usize = 4;

/// One object's proxies as one far emitter and occluder, in [`FAR_LEVELS`] levels (module
/// doc): beyond `reach[k]` every proxy of levels `0..=k` lies beyond its spheres of
/// influence, and `area[k]`, `emission[k]` are those proxies' sums.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FarCluster {
    /// `C`: the proxies' centres weighted by `r_i^2`.
    pub center: Vec3,
    /// How far its proxies reach from `C`: the largest `|c_i - C| + r_i`.
    pub radius: f32,
    /// `t_k`, ascending.
    pub reach: [f32; FAR_LEVELS],
    /// `A_k = sum pi r_i^2`: the solid angle times `D^2` the proxies hide of the sky.
    pub area: [f32; FAR_LEVELS],
    /// `S_k = sum_i rho_i r_i^2 a_l Lhat_i` (order 2, RGB).
    pub emission: [[Vec3; FAR_COEFFICIENTS]; FAR_LEVELS],
    /// The index of the cluster after this one and every cluster it stands for ([`far_tree`]):
    /// where [`far_field`] goes on once it has used this one. Its own index plus one for an
    /// object's.
    pub skip: u32,
}

/// How proxies are grouped into far clusters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grouping {
    /// One cluster per object (what the renderer uses); proxies without one alone.
    Objects,
    /// One cluster per proxy: the far field without the centre's approximation or the gap
    /// (the exact-visibility reference).
    Proxies,
}

/// The spheres of influence the far field lies beyond, in radii: the shadows' and the
/// indirect light's (`ShadeParams::eta_shadow`, `eta_indirect`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FarEta {
    pub shadow: f32,
    pub indirect: f32,
}

impl FarEta {
    /// Both terms at `eta` radii.
    #[must_use]
    pub const fn both(eta: f32) -> Self {
        Self { shadow: eta, indirect: eta }
    }
}

/// The far clusters of `proxies`, each re-radiating `irradiance[i]` (or `lhat` for all when
/// `None`), beyond spheres of influence of `eta` radii; in the order of each cluster's first
/// proxy.
///
/// # Panics
/// If `irradiance` is given with another length than `proxies`.
#[must_use]
pub fn far_clusters(
    proxies: &[Proxy],
    irradiance: Option<&[[Vec3; 9]]>,
    lhat: &[Vec3; 9],
    eta: FarEta,
    grouping: Grouping,
) -> Vec<FarCluster> {
    if let Some(irradiance) = irradiance {
        assert_eq!(irradiance.len(), proxies.len(), "one irradiance per proxy");
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut by_object: HashMap<ObjectId, usize> = HashMap::new();
    for (i, proxy) in proxies.iter().enumerate() {
        if grouping == Grouping::Objects && proxy.object != NO_OBJECT {
            let g = *by_object.entry(proxy.object).or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
            groups[g].push(i);
        } else {
            groups.push(vec![i]);
        }
    }
    let (eta_shadow, eta_indirect) = (f64::from(eta.shadow), f64::from(eta.indirect));
    groups
        .iter()
        .map(|members| {
            let weight = |i: usize| f64::from(proxies[i].radius).powi(2);
            let total: f64 = members.iter().map(|&i| weight(i)).sum();
            let center =
                members.iter().map(|&i| proxies[i].center.as_dvec3() * weight(i)).sum::<DVec3>() / total;
            // Proxy i's shadow is far beyond |c_i - C| + eta_shadow r_i, its light beyond
            // |c_i - C| + eta_indirect r_i (module doc).
            let beyond = |i: usize, eta: f64| {
                (proxies[i].center.as_dvec3() - center).length() + eta * f64::from(proxies[i].radius)
            };
            let shadows: Vec<f64> = members.iter().map(|&i| beyond(i, eta_shadow)).collect();
            let lights: Vec<f64> = members.iter().map(|&i| beyond(i, eta_indirect)).collect();
            // The levels' reaches: quantiles of both distances, so that the first level holds
            // at least one term and every reach is some term's distance.
            let mut reaches: Vec<f64> = shadows.iter().chain(&lights).copied().collect();
            reaches.sort_by(f64::total_cmp);
            let radius = members
                .iter()
                .map(|&i| (proxies[i].center.as_dvec3() - center).length() + f64::from(proxies[i].radius))
                .fold(0.0, f64::max);
            let mut cluster = FarCluster {
                center: center.as_vec3(),
                radius: radius as f32,
                reach: [0.0; FAR_LEVELS],
                area: [0.0; FAR_LEVELS],
                emission: [[Vec3::ZERO; FAR_COEFFICIENTS]; FAR_LEVELS],
                skip: 0,
            };
            for k in 0..FAR_LEVELS {
                let reach = reaches[(reaches.len() * (k + 1)).div_ceil(FAR_LEVELS) - 1];
                let (mut area, mut emission) = (0.0f64, [DVec3::ZERO; FAR_COEFFICIENTS]);
                for (m, &i) in members.iter().enumerate() {
                    if shadows[m] <= reach {
                        area += std::f64::consts::PI * weight(i);
                    }
                    if lights[m] <= reach {
                        let l = irradiance.map_or(lhat, |l| &l[i]);
                        let scale = proxies[i].albedo.as_dvec3() * weight(i);
                        for (j, e) in emission.iter_mut().enumerate() {
                            *e += scale * f64::from(FAR_BAND_FACTORS[band_of(j)]) * l[j].as_dvec3();
                        }
                    }
                }
                cluster.reach[k] = reach as f32;
                cluster.area[k] = area as f32;
                cluster.emission[k] = emission.map(DVec3::as_vec3);
            }
            cluster
        })
        .enumerate()
        .map(|(index, cluster)| FarCluster { skip: u32::try_from(index + 1).unwrap_or(u32::MAX), ..cluster })
        .collect()
}

/// The opening angle of [`far_tree`]'s nodes: a node stands for its objects at distances of
/// at least its radius over `FAR_THETA`. On crowds of 20 and 125 objects
/// (`a_tree_of_objects_is_their_sum`) the far light on the ground then errs by at most 8.7%
/// of itself (shadow 7.0%), with half and a twentieth of the evaluations around the crowd,
/// and the same and 41% inside it. Wider angles save little inside a crowd, where every
/// object is near: on the 20, 0.5 saves 2.5% of the evaluations inside for 17% and 0.7 saves
/// 27% for 37% (binary nodes: 19% at 0.5, 2.7% at 0.25).
pub const FAR_THETA: f32 = 0.35;

/// The fewest objects a node of [`far_tree`] stands for: a node that a receiver goes into
/// costs it two loads, and one of two or three objects saves too little. The raster path's
/// `coarse_shade` at 256^2 receivers on lavapipe (medians of 3-6 frames): on 15 mannequins
/// 101-117 ms without a tree, 134 ms with nodes down to two objects, 110 ms down to four,
/// 105 ms down to eight; on 125 mannequins 740-790, 360-420, 380-450 and 500-530 ms.
pub const FAR_NODE_LEAVES: usize = 4;

/// `leaves` (an object's cluster each) in a tree, depth first, each node before the two
/// halves it splits into (at the median along the widest axis of the centres): a node holds
/// its objects' sums (every proxy far, one level), with the centre weighted by their hidden
/// areas, and reaches from where every proxy in it is far and its radius is at most
/// [`FAR_THETA`] of the distance. [`far_field`] reads a node where a receiver lies beyond it
/// and skips the objects it stands for, else goes on into them: with `n` objects a receiver
/// evaluates about `log n` nodes far from the crowd and its near objects one by one inside it
/// (a Barnes-Hut tree; docs/method.md 6.8).
#[must_use]
pub fn far_tree(leaves: &[FarCluster]) -> Vec<FarCluster> {
    let mut leaves = leaves.to_vec();
    let mut out = Vec::with_capacity(2 * leaves.len());
    build_tree(&mut leaves, &mut out);
    out
}

fn build_tree(leaves: &mut [FarCluster], out: &mut Vec<FarCluster>) {
    let at = out.len();
    let after = |out: &Vec<FarCluster>| u32::try_from(out.len()).unwrap_or(u32::MAX);
    if leaves.len() < FAR_NODE_LEAVES {
        for leaf in leaves.iter() {
            let skip = after(out) + 1;
            out.push(FarCluster { skip, ..*leaf });
        }
        return;
    }
    let node = far_node(leaves);
    out.push(node);
    let (lo, hi) = leaves
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), l| (lo.min(l.center), hi.max(l.center)));
    let axis = (hi - lo).max_position();
    leaves.sort_by(|a, b| a.center[axis].total_cmp(&b.center[axis]));
    let (left, right) = leaves.split_at_mut(leaves.len() / 2);
    build_tree(left, out);
    build_tree(right, out);
    out[at].skip = after(out);
}

/// The node of `leaves` ([`FAR_NODE_LEAVES`] or more): their sums at every proxy far.
fn far_node(leaves: &[FarCluster]) -> FarCluster {
    const ALL: usize = FAR_LEVELS - 1;
    let weight = |l: &FarCluster| f64::from(l.area[ALL]);
    let total: f64 = leaves.iter().map(weight).sum();
    let center = if total > 0.0 {
        leaves.iter().map(|l| l.center.as_dvec3() * weight(l)).sum::<DVec3>() / total
    } else {
        leaves.iter().map(|l| l.center.as_dvec3()).sum::<DVec3>() / leaves.len() as f64
    };
    let offset = |l: &FarCluster| (l.center.as_dvec3() - center).length();
    let radius = leaves.iter().map(|l| offset(l) + f64::from(l.radius)).fold(0.0, f64::max);
    let every_proxy_far = leaves.iter().map(|l| offset(l) + f64::from(l.reach[ALL])).fold(0.0, f64::max);
    let reach = every_proxy_far.max(radius / f64::from(FAR_THETA)) as f32;
    let mut emission = [DVec3::ZERO; FAR_COEFFICIENTS];
    for l in leaves {
        for (e, s) in emission.iter_mut().zip(&l.emission[ALL]) {
            *e += s.as_dvec3();
        }
    }
    let area: f64 = leaves.iter().map(|l| f64::from(l.area[ALL])).sum();
    FarCluster {
        center: center.as_vec3(),
        radius: radius as f32,
        reach: [reach; FAR_LEVELS],
        area: [area as f32; FAR_LEVELS],
        emission: [emission.map(DVec3::as_vec3); FAR_LEVELS],
        skip: 0,
    }
}

/// The far clusters the shading under `params` uses (the CPU shader and the GPU passes
/// alike): none without `params.far_field` or with neither shadows nor indirect light;
/// beyond its spheres of influence; with no light where the indirect light is off
/// and no shadow where shadows are, so that the shading adds both unconditionally.
#[must_use]
pub fn clusters_for(
    params: &ShadeParams,
    proxies: &[Proxy],
    irradiance: Option<&[[Vec3; 9]]>,
    lhat: &[Vec3; 9],
    grouping: Grouping,
) -> Vec<FarCluster> {
    let indirect = params.indirect != IndirectOperator::Off;
    if !params.far_field || !(params.shadows || indirect) {
        return Vec::new();
    }
    let eta = FarEta { shadow: params.eta_shadow, indirect: params.eta_indirect };
    let mut clusters = far_clusters(proxies, irradiance, lhat, eta, grouping);
    if grouping == Grouping::Objects {
        clusters = far_tree(&clusters);
    }
    for cluster in &mut clusters {
        if !indirect {
            cluster.emission = [[Vec3::ZERO; FAR_COEFFICIENTS]; FAR_LEVELS];
        }
        if !params.shadows {
            cluster.area = [0.0; FAR_LEVELS];
        }
    }
    clusters
}

/// What the far field adds at a receiver: indirect light, and the exitance increments of
/// the sky the far proxies hide (`shadow . H(N)` is the direct term's change, at most 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FarField<V> {
    /// `sum S_k(d) H3(N . d) / D^2` (RGB irradiance).
    pub light: V,
    /// `-sum A_k L_sky(d) y_j(d) / D^2`, `j < 9`: an exitance (`e . H(N)`, PG07 eq. 10).
    pub shadow: [V; 9],
}

/// The last level of `cluster` whose reach `D` (`d2 = D^2`) lies beyond, if any.
fn level(cluster: &FarCluster, d2: f32) -> Option<usize> {
    cluster.reach.iter().rposition(|&t| d2 >= t * t)
}

/// [`level`] in f64.
fn level_f64(cluster: &FarCluster, d2: f64) -> Option<usize> {
    cluster.reach.iter().rposition(|&t| d2 >= f64::from(t) * f64::from(t))
}

/// Walks `clusters` as the shading reads them: `used` gives what it needs of a cluster the
/// receiver lies beyond (its level, with what decided it), `add` takes each such cluster,
/// and the walk then skips what that cluster stands for; a cluster not used leads into the
/// next one, a node's first half.
fn walk<T>(
    clusters: &[FarCluster],
    mut used: impl FnMut(&FarCluster) -> Option<T>,
    mut add: impl FnMut(&FarCluster, T),
) {
    let mut next = 0;
    while let Some(cluster) = clusters.get(next) {
        match used(cluster) {
            Some(t) => {
                add(cluster, t);
                next = cluster.skip as usize;
            }
            None => next += 1,
        }
    }
}

/// The far field at receiver `p` with unit normal `n` under the sky `sky` (order 4, the
/// direct term's; module doc), over `clusters` in [`far_tree`]'s order (or any list whose
/// `skip`s are each index plus one): beyond a cluster's first reach it reads the last level
/// whose reach `p` lies beyond and skips what the cluster stands for; inside, it goes on to
/// the next, a node's first half. f32, in the GPU's order of operations (`far_field` of
/// shade.wgsl).
#[must_use]
pub fn far_field(p: Vec3, n: Vec3, clusters: &[FarCluster], sky: &[Vec3; 16]) -> FarField<Vec3> {
    let mut out = FarField { light: Vec3::ZERO, shadow: [Vec3::ZERO; 9] };
    let used = |cluster: &FarCluster| {
        let offset = cluster.center - p;
        let d2 = offset.dot(offset);
        level(cluster, d2).map(|k| (k, offset, d2))
    };
    walk(clusters, used, |cluster, (k, offset, d2)| {
        let dir = offset / d2.sqrt();
        let y = sh16(dir);
        let mut s = Vec3::ZERO;
        for j in 0..FAR_COEFFICIENTS {
            s += cluster.emission[k][j] * y[j];
        }
        let mut behind = Vec3::ZERO;
        for j in 0..16 {
            behind += sky[j] * y[j];
        }
        let c = n.dot(dir);
        let h = FAR_COSINE[0] + FAR_COSINE[1] * c + FAR_COSINE[2] * (1.5 * c * c - 0.5);
        out.light += s * (h / d2);
        let hidden = behind * (-cluster.area[k] / d2);
        for j in 0..9 {
            out.shadow[j] += hidden * y[j];
        }
    });
    out
}

/// [`far_field`] in f64.
#[must_use]
pub fn far_field_f64(p: DVec3, n: DVec3, clusters: &[FarCluster], sky: &[Vec3; 16]) -> FarField<DVec3> {
    let mut out = FarField { light: DVec3::ZERO, shadow: [DVec3::ZERO; 9] };
    let used = |cluster: &FarCluster| {
        let offset = cluster.center.as_dvec3() - p;
        let d2 = offset.dot(offset);
        level_f64(cluster, d2).map(|k| (k, offset, d2))
    };
    walk(clusters, used, |cluster, (k, offset, d2)| {
        let dir = offset / d2.sqrt();
        let y = sh16_f64(dir);
        let s = (0..FAR_COEFFICIENTS).fold(DVec3::ZERO, |s, j| s + cluster.emission[k][j].as_dvec3() * y[j]);
        let behind = (0..16).fold(DVec3::ZERO, |s, j| s + sky[j].as_dvec3() * y[j]);
        let c = n.dot(dir);
        let [h0, h1, h2] = FAR_COSINE.map(f64::from);
        out.light += s * ((h0 + h1 * c + h2 * (1.5 * c * c - 0.5)) / d2);
        let hidden = behind * (-f64::from(cluster.area[k]) / d2);
        for j in 0..9 {
            out.shadow[j] += hidden * y[j];
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::sh9_f64;
    use crate::indirect::{d_exact, CLAMPED_COSINE_ZH3};
    use crate::zonal::sphere_visibility_zh;

    fn proxy(center: Vec3, radius: f32, object: ObjectId) -> Proxy {
        Proxy { center, radius, albedo: Vec3::new(0.8, 0.5, 0.2), object }
    }

    /// A sky brighter above: an irradiance with bands 0-2.
    fn lhat() -> [Vec3; 9] {
        let mut l = [Vec3::ZERO; 9];
        l[0] = Vec3::splat(3.0);
        l[2] = Vec3::new(1.5, 1.2, 0.9);
        l[6] = Vec3::splat(0.4);
        l[8] = Vec3::splat(-0.2);
        l
    }

    /// A constant sky of radiance 1: `L_00 = sqrt(4 pi)`.
    fn white_sky() -> [Vec3; 16] {
        let mut sky = [Vec3::ZERO; 16];
        sky[0] = Vec3::splat((4.0 * std::f32::consts::PI).sqrt());
        sky
    }

    /// `shadow . H(N)`, the direct term's change, with the order-3 clamped cosine at `n`.
    fn shadow_at(far: &FarField<DVec3>, n: DVec3) -> DVec3 {
        let y = sh9_f64(n);
        let h = [std::f64::consts::PI, 2.0 * std::f64::consts::PI / 3.0, std::f64::consts::PI / 4.0];
        (0..9).fold(DVec3::ZERO, |s, j| s + far.shadow[j] * (h[band_of(j)] * y[j]))
    }

    /// The constants are what the module doc derives: `H3` is the order-3 clamped cosine
    /// (`zh3_dot` of a point's visibility), and `a_l` is the exact averaged operator's
    /// `sqrt(4 pi/(2l+1)) D_l(0)`, i.e. the far disc's average.
    #[test]
    fn constants_are_the_derived_ones() {
        for l in 0..3 {
            let y_l0 = ((2 * l + 1) as f64 / (4.0 * std::f64::consts::PI)).sqrt();
            assert!((CLAMPED_COSINE_ZH3[l] * y_l0 - f64::from(FAR_COSINE[l])).abs() < 1e-12, "H3 band {l}");
            let scale = (4.0 * std::f64::consts::PI / (2 * l + 1) as f64).sqrt();
            let d0 = d_exact(1e-3)[l] * scale;
            let a = FAR_BAND_FACTORS.get(l).map_or(0.25, |&a| f64::from(a));
            assert!((d0 - a).abs() < 1e-3, "a_{l}: {d0}");
        }
    }

    /// One proxy far away: its light is the averaged operator's with the exact `D(alpha)` and
    /// cap, to the small-angle error `O(alpha^2)`; under a white sky it hides its solid angle
    /// times the order-3 cosine.
    #[test]
    fn one_far_proxy_matches_the_averaged_operator() {
        let proxies = [proxy(Vec3::new(0.3, 1.0, -0.2), 0.1, NO_OBJECT)];
        let clusters = far_clusters(&proxies, None, &lhat(), FarEta::both(20.0), Grouping::Objects);
        assert_eq!(clusters.len(), 1);
        let p = Vec3::new(5.0, 0.0, 3.0);
        let n = Vec3::new(-0.3, 1.0, -0.1).normalize();
        let far = far_field_f64(p.as_dvec3(), n.as_dvec3(), &clusters, &white_sky());
        let offset = (proxies[0].center - p).as_dvec3();
        let (dist, dir) = (offset.length(), offset.normalize());
        let alpha = 0.1 / dist;
        let v = sphere_visibility_zh(3, alpha);
        let d = d_exact(alpha);
        let y = sh9_f64(dir);
        let c = n.as_dvec3().dot(dir);
        let cosine = |c: f64| {
            v[0] * CLAMPED_COSINE_ZH3[0]
                + v[1] * CLAMPED_COSINE_ZH3[1] * c
                + v[2] * CLAMPED_COSINE_ZH3[2] * (1.5 * c * c - 0.5)
        };
        // The averaged operator's light from Lhat's first `coefficients`.
        let averaged = |coefficients: usize| {
            let mut k = DVec3::ZERO;
            for j in 0..coefficients {
                let l = band_of(j);
                let scale = (4.0 * std::f64::consts::PI / (2 * l + 1) as f64).sqrt();
                k += lhat()[j].as_dvec3() * y[j] * (scale * d[l]);
            }
            proxies[0].albedo.as_dvec3() * std::f64::consts::FRAC_1_PI * k * cosine(c)
        };
        // 0.2% at the emission's order: the paper's band factors at alpha = 0 against
        // D(alpha) and the cap.
        let near = averaged(FAR_COEFFICIENTS);
        let rel = (far.light - near).length() / near.length();
        assert!(rel < 5e-3, "far {} vs averaged {near}: {rel}", far.light);
        // Against every band: what order 2 leaves out, a_2 = 1/4 of Lhat's band 2 (1.6% here).
        let full = averaged(9);
        let rel = (far.light - full).length() / full.length();
        assert!(rel > 0.01 && rel < 0.03, "far {} vs averaged {full}: {rel}", far.light);
        // The sky it hides: radiance 1 over its projected solid angle (the same order-3 cosine).
        let hidden = shadow_at(&far, n.as_dvec3());
        let rel = (hidden.x + cosine(c)).abs() / cosine(c);
        assert!(rel < 5e-3, "hidden {hidden} vs {}: {rel}", cosine(c));
    }

    /// An object's cluster is the sum of its proxies' own terms, to the centre's
    /// approximation: O((spread / D)^2) with the r^2-weighted centre. Its levels count each
    /// proxy once it is beyond its sphere, from the centre.
    #[test]
    fn an_objects_cluster_is_its_proxies_sum() {
        let proxies = [
            proxy(Vec3::new(0.0, 0.5, 0.0), 0.15, 7),
            proxy(Vec3::new(0.1, 1.0, 0.0), 0.1, 7),
            proxy(Vec3::new(-0.2, 1.4, 0.1), 0.05, 7),
        ];
        let one = far_clusters(&proxies, None, &lhat(), FarEta::both(20.0), Grouping::Objects);
        let each = far_clusters(&proxies, None, &lhat(), FarEta::both(20.0), Grouping::Proxies);
        assert_eq!((one.len(), each.len()), (1, 3));
        let r = one[0].reach;
        assert!(r.windows(2).all(|w| w[0] <= w[1]) && r[3] >= 3.0 && r[3] < 3.6, "{r:?}");
        assert!(r[0] >= 1.0 && r[0] < 1.8, "the smallest proxy is far first: {r:?}");
        let sky = white_sky();
        for p in [Vec3::new(6.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -9.0), Vec3::new(4.0, 3.0, 4.0)] {
            // Facing the object, where its light is well above the cosine's ringing.
            let n = (Vec3::new(0.0, 0.7, 0.0) - p).normalize();
            let (a, b) = (far_field(p, n, &one, &sky), far_field(p, n, &each, &sky));
            let spread = 0.6 / p.length();
            assert!(
                (a.light - b.light).length() <= 2.0 * spread * spread * b.light.length(),
                "{p}: {a:?} vs {b:?}"
            );
            for j in 0..9 {
                assert!(
                    (a.shadow[j] - b.shadow[j]).length()
                        <= 2.0 * spread * spread * b.shadow[0].length() + 1e-7
                );
            }
        }
        // Between the small proxy's reach and the large one's only the small one counts.
        let p = Vec3::new(2.0, 0.0, 0.0);
        let (a, b) = (far_field(p, Vec3::Y, &one, &sky), far_field(p, Vec3::Y, &each, &sky));
        assert!(a.light.x > 0.0 && a.light.x < 0.5 * b.light.x, "{a:?} vs {b:?}");
        // Inside the first reach nothing is added.
        assert_eq!(far_field(Vec3::new(0.5, 0.0, 0.0), Vec3::Y, &one, &sky).light, Vec3::ZERO);
    }

    /// With unequal etas each term joins at its own distance: between the two spheres only
    /// the nearer-ending term is far, beyond both the clusters are the equal etas'.
    #[test]
    fn each_term_joins_beyond_its_own_sphere() {
        let proxies = [proxy(Vec3::ZERO, 0.1, NO_OBJECT)];
        let sky = white_sky();
        let of = |shadow: f32, indirect: f32| {
            far_clusters(&proxies, None, &lhat(), FarEta { shadow, indirect }, Grouping::Objects)
        };
        let at = |clusters: &[FarCluster], distance: f32| {
            far_field(Vec3::new(distance, 0.0, 0.0), -Vec3::X, clusters, &sky)
        };
        // Shadows to 10 radii, light to 20: at 15 radii a shadow and no light, and the other
        // way round.
        let (short_shadow, short_light) = (of(10.0, 20.0), of(20.0, 10.0));
        let (a, b) = (at(&short_shadow, 1.5), at(&short_light, 1.5));
        assert!(a.light == Vec3::ZERO && a.shadow[0].x < 0.0, "{a:?}");
        assert!(b.light.x > 0.0 && b.shadow[0] == Vec3::ZERO, "{b:?}");
        for clusters in [&short_shadow, &short_light] {
            assert_eq!(at(clusters, 2.5), at(&of(20.0, 20.0), 2.5));
        }
        assert_eq!(at(&short_shadow, 0.9), at(&of(20.0, 20.0), 0.9));
    }

    /// A crowd of `columns x rows` objects of 16 proxies each, 1.5 apart.
    fn crowd(columns: u32, rows: u32) -> Vec<Proxy> {
        (0..columns * rows)
            .flat_map(|o| {
                let base = Vec3::new(1.5 * (o % columns) as f32, 0.0, 1.5 * (o / columns) as f32);
                (0..16).map(move |j| {
                    let t = j as f32 / 15.0;
                    let offset = Vec3::new(0.15 * (7.0 * t).sin(), 0.1 + 1.7 * t, 0.1 * (5.0 * t).cos());
                    proxy(base + offset, 0.06 + 0.08 * (3.0 * t).sin().abs(), o + 1)
                })
            })
            .collect()
    }

    /// How many clusters [`far_field`] evaluates at `p`.
    fn evaluations(p: Vec3, clusters: &[FarCluster]) -> usize {
        let mut count = 0;
        walk(clusters, |c| level(c, (c.center - p).length_squared()), |_, _| count += 1);
        count
    }

    /// The tree stands for the objects' clusters: the far light and shadow on the ground in
    /// and around a crowd within a tenth of themselves (the centre's approximation at
    /// FAR_THETA), in fewer evaluations, and far fewer in a large crowd.
    #[test]
    fn a_tree_of_objects_is_their_sum() {
        // (columns, rows, nodes, the largest share of the flat list's evaluations inside
        // the crowd and around it).
        for (columns, rows, nodes, inside_share, outside_share) in
            [(5, 4, 27, 1.0, 0.6), (25, 5, 185, 0.5, 0.1)]
        {
            let proxies = crowd(columns, rows);
            let flat = far_clusters(&proxies, None, &lhat(), FarEta::both(10.0), Grouping::Objects);
            let tree = far_tree(&flat);
            assert_eq!((flat.len(), tree.len()), ((columns * rows) as usize, nodes));
            assert!(tree
                .iter()
                .enumerate()
                .all(|(i, c)| c.skip as usize > i && c.skip as usize <= tree.len()));
            let sky = white_sky();
            let (mut worst_light, mut worst_shadow) = (0.0f32, 0.0f32);
            let (mut inside, mut outside) = ((0, 0), (0, 0));
            let extent = Vec3::new(1.5 * (columns - 1) as f32, 0.0, 1.5 * (rows - 1) as f32);
            for x in -10..=10 {
                for z in -10..=10 {
                    let p = extent * 0.5
                        + Vec3::new(x as f32, 0.0, z as f32) * (extent.max_element() / 10.0 + 0.5);
                    let (a, b) = (far_field(p, Vec3::Y, &tree, &sky), far_field(p, Vec3::Y, &flat, &sky));
                    worst_light = worst_light.max((a.light - b.light).length() / b.light.length());
                    worst_shadow =
                        worst_shadow.max((a.shadow[0] - b.shadow[0]).length() / b.shadow[0].length());
                    let among = p.x > -0.75 && p.x < extent.x + 0.75 && p.z > -0.75 && p.z < extent.z + 0.75;
                    let counts = if among { &mut inside } else { &mut outside };
                    counts.0 += evaluations(p, &tree);
                    counts.1 += evaluations(p, &flat);
                }
            }
            // Measured: 8.7% and 5.8% (5 x 4), 8.2% and 7.0% (25 x 5).
            assert!(worst_light < 0.1 && worst_shadow < 0.08, "{worst_light}, {worst_shadow}");
            let share = |(tree, flat): (usize, usize)| tree as f32 / flat as f32;
            assert!(
                share(inside) <= inside_share && share(outside) <= outside_share,
                "{inside:?}, {outside:?}"
            );
        }
    }

    /// Each proxy re-radiates its own irradiance; a black one adds no light, but hides sky.
    #[test]
    fn clusters_take_each_proxys_irradiance() {
        let proxies = [proxy(Vec3::ZERO, 0.1, 1), proxy(Vec3::new(3.0, 0.0, 0.0), 0.1, 2)];
        let dark = [lhat(), [Vec3::ZERO; 9]];
        let clusters = far_clusters(&proxies, Some(&dark), &lhat(), FarEta::both(20.0), Grouping::Objects);
        assert_eq!(clusters.len(), 2);
        assert_eq!(clusters[0].center, Vec3::ZERO);
        assert!((clusters[0].reach[3] - 2.0).abs() < 1e-6);
        assert!((clusters[0].emission[3][0] - proxies[0].albedo * 0.01 * 3.0).length() < 1e-6);
        assert_eq!(clusters[1].emission[3], [Vec3::ZERO; FAR_COEFFICIENTS]);
        assert!((clusters[1].area[3] - 0.01 * std::f32::consts::PI).abs() < 1e-7);
    }

    /// The settings decide what the clusters carry: nothing without the far field or with
    /// neither term, no light without indirect light, no shadow without shadows.
    #[test]
    fn clusters_follow_the_settings() {
        let proxies = [proxy(Vec3::ZERO, 0.1, 1), proxy(Vec3::new(0.2, 0.0, 0.0), 0.1, 1)];
        let on = ShadeParams::default();
        let of = |params: ShadeParams| clusters_for(&params, &proxies, None, &lhat(), Grouping::Objects);
        let all = of(on);
        assert_eq!(all.len(), 1);
        assert!(all[0].area[3] > 0.0 && all[0].emission[3][0] != Vec3::ZERO);
        assert!(of(ShadeParams { far_field: false, ..on }).is_empty());
        assert!(of(ShadeParams { shadows: false, indirect: IndirectOperator::Off, ..on }).is_empty());
        let dark = of(ShadeParams { indirect: IndirectOperator::Off, ..on });
        assert_eq!(
            (dark[0].emission, dark[0].area),
            ([[Vec3::ZERO; FAR_COEFFICIENTS]; FAR_LEVELS], all[0].area)
        );
        let unshadowed = of(ShadeParams { shadows: false, ..on });
        assert_eq!((unshadowed[0].area, unshadowed[0].emission), ([0.0; FAR_LEVELS], all[0].emission));
    }

    /// f32 and f64 agree.
    #[test]
    fn precisions_agree() {
        let proxies = [proxy(Vec3::new(0.0, 1.0, 0.0), 0.2, 3), proxy(Vec3::new(0.2, 0.7, 0.0), 0.1, 3)];
        let clusters = far_clusters(&proxies, None, &lhat(), FarEta::both(10.0), Grouping::Objects);
        let (p, n) = (Vec3::new(4.0, 0.0, 1.0), Vec3::Y);
        let sky = white_sky();
        let (a, b) =
            (far_field(p, n, &clusters, &sky), far_field_f64(p.as_dvec3(), n.as_dvec3(), &clusters, &sky));
        assert!((a.light.as_dvec3() - b.light).length() < 1e-6 * b.light.length(), "{a:?} vs {b:?}");
        assert!((a.shadow[0].as_dvec3() - b.shadow[0]).length() < 1e-6 * b.shadow[0].length());
    }
}
