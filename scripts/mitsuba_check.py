#!/usr/bin/env python3
"""Mitsuba 3 as an outside check of proxygi's Monte Carlo reference (scripts/mitsuba-check.sh).

At every covered pixel of a proxygi EXR (`proxygi reference` or `proxygi render`: the
`position.XYZ`, `normal.XYZ` and `A` layers) Mitsuba computes the irradiance

    E(p) = integral L(p, s) max(0, n.s) ds

as Mitsuba's `path` integrator finds it in the scene that `proxygi export --format mitsuba`
wrote (same meshes, albedos, environment): a ray from p + eps n (eps = 1e-4 max(1,
|p|_inf), the reference's ORIGIN_OFFSET) straight back at p makes p the path's first
vertex, where Mitsuba samples the environment and the cosine (its own multiple importance
sampling); the radiance it returns is albedo / pi times the irradiance (diffuse surfaces),
so E = pi L / albedo. Path lengths count the segments after p:

    max_depth 1   the environment reaching p unblocked    vs  reference `direct`
    max_depth 2   plus one diffuse bounce                  vs  `reference --bounce shadowed`
                                                               direct + indirect
    max_depth -1  every bounce (Russian roulette)          vs  `reference --bounces all`
                                                               irradiance

and, reported but not gated, `proxygi render` (the GPU technique on lavapipe, default
settings) against max_depth 1 and -1, at the pixels where its rasterised point and normal
are the reference's. An orientation test lights a sphere on a ground plane by a sky with one
bright texel off every axis (sky turned and scaled by the scene file): the sphere's
shadow on the ground must fall in the same place in both renderers and where geometry
puts it, which a mirrored or turned environment would not.

Metrics, over the points' RGB (a = proxygi, b = Mitsuba), ground and object points apart
(ground: |p.y - plane height| < 1e-3 with normal.y > 0.999; the EXR carries no object id):

    relative RMSE  r = sqrt(sum |a - b|^2 / sum |b|^2)
    bias           B = sum (a - b) / sum b
    noise          s_a^2 = sum var(a) / sum |b|^2, s_b^2 likewise: the expected r^2 when
                   the renderers agree, from each renderer's own variance estimate
                   (proxygi: two seeds, var = (a1 - a2)^2 / 4 of their mean; Mitsuba:
                   the per-sample variance of each point's rays / spp).

Tolerance rule (a comparison fails when either holds):

    excess  sqrt(max(0, r^2 - s_a^2 - s_b^2)) > sqrt(3 sigma_r2) + 0.1 %
    bias    |B| > 3 sigma_B + 0.1 %

with sigma_r2 = sqrt(2 sum v_i^2) / sum |b|^2 the standard deviation of r^2 when the
renderers agree (v_i = var(a_i) + var(b_i) per point and channel, Gaussian noise) and
sigma_B = sqrt(sum v_i) / sum b the standard error of B. Why: noise alone makes r^2
exceed s_a^2 + s_b^2 by about sigma_r2 (its own estimate scatters), so three of those
are allowed before a difference counts; the bias averages the noise over all points and
is the sharp test of a systematic error (a wrong convention, a missing bounce, a lost
factor). The 0.1 % covers what neither renderer's noise describes: f32 rounding, the
two renderers' ray origins (Mitsuba leaves p by its own offset, the reference by 1e-4
along the facet's normal).

Besides, the exported camera's rays through the pixel centres must hit the reference's
points (coverage and points within 1 mm at 99 % of the pixels).

Usage: mitsuba_check.py --proxygi BIN --work DIR [--variant llvm_ad_rgb|scalar_rgb]
                        [--size N] [--ref-spp N] [--mitsuba-spp N]
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
SCENE = os.path.join(ROOT, "tests", "data", "scenes", "mitsuba_spheres.json")

# Relative tolerance floor of both rules (0.1 %).
FLOOR = 1e-3
# Orientation test: largest distance between the two shadows' centroids in sphere radii,
# and between either and geometry's prediction (the sphere's centre projected along the
# sun; the part of the shadow under the sphere is hidden from any camera, which moves the
# visible part's centroid by about 0.25 radii). Every convention error moves a shadow much
# further: a mirror in x by 2.8 radii, in z by 1.8, the rotation's sign by 1.4, a half
# turn by 3.3. Last, the smallest correlation of the two ground irradiance patterns (a
# convention error leaves them uncorrelated; noise alone keeps it above 0.95).
SHADOW_RADII = 0.15
SHADOW_GEOMETRY_RADII = 0.5
SHADOW_CORRELATION = 0.9


def log(message):
    print(message, flush=True)


def run(cmd):
    started = time.time()
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        sys.stderr.write(result.stdout + result.stderr)
        raise SystemExit(f"mitsuba-check: failed: {' '.join(cmd)}")
    return time.time() - started


class Frame:
    """The layers of a proxygi EXR that the check reads."""

    def __init__(self, path):
        import mitsuba as mi

        layers = dict(mi.Bitmap(path).split())
        channel = lambda name: np.array(layers[name], dtype=np.float64)
        self.path = path
        self.alpha = channel("<root>")[..., 3]
        self.height, self.width = self.alpha.shape
        self.layer = {}
        for name in ("position", "normal", "direct", "indirect", "irradiance"):
            self.layer[name] = channel(name).reshape(-1, 3)
        self.covered = self.alpha.reshape(-1) > 0.5

    def points(self):
        return self.layer["position"][self.covered], self.layer["normal"][self.covered]

    def values(self, name):
        return self.layer[name][self.covered]


class Mitsuba:
    """Mitsuba's view of one exported scene."""

    def __init__(self, xml, variant):
        import drjit as dr
        import mitsuba as mi

        self.mi, self.dr, self.variant = mi, dr, variant
        self.scene = mi.load_file(xml)
        self.vectorised = variant.startswith("llvm")

    def radiance(self, integrator, origins, dirs, spp, seed):
        """Radiance (n x spp x 3) from `integrator.sample` along `spp` rays per point, each
        from `origins[i]` along `dirs[i]`."""
        mi = self.mi
        n = len(origins)
        out = np.empty((n, spp, 3))
        if not self.vectorised:
            sampler = mi.load_dict({"type": "independent"})
            sampler.seed(seed)
            for i in range(n):
                ray = mi.RayDifferential3f(mi.Point3f(*origins[i]), mi.Vector3f(*dirs[i]))
                for k in range(spp):
                    value, _, _ = integrator.sample(self.scene, sampler, ray)
                    out[i, k] = np.array(value)
                    sampler.advance()
            return out
        # About a million lanes per launch.
        step = max(1, (1 << 20) // spp)
        for start in range(0, n, step):
            o = np.repeat(origins[start : start + step], spp, axis=0).astype(np.float32)
            d = np.repeat(dirs[start : start + step], spp, axis=0).astype(np.float32)
            sampler = mi.load_dict({"type": "independent"})
            sampler.seed(seed * 1000003 + start, len(o))
            value, _, _ = integrator.sample(self.scene, sampler, mi.RayDifferential3f(mi.Point3f(o.T), mi.Vector3f(d.T)))
            out[start : start + step] = np.array(value).T.reshape(-1, spp, 3)
        return out

    def irradiance(self, positions, normals, max_depth, spp, seed):
        """Irradiance (n x 3) at each point and the variance of each estimate (n x 3), with
        paths of at most `max_depth` segments after p (-1: unlimited).

        Each point is probed by a ray from p + eps n straight back at p, so that the path
        integrator's first vertex is p on its own surface: there it samples the environment
        and the BSDF (multiple importance sampling), which a ray leaving p cannot (a bright
        texel would be found by chance only). The radiance leaving a diffuse surface is
        albedo / pi times its irradiance, so E = pi L / albedo; the path has one segment
        more than the paths it stands for (max_depth + 1)."""
        mi = self.mi
        depth = max_depth + 1 if max_depth > 0 else -1
        integrator = mi.load_dict({"type": "path", "max_depth": depth})
        eps = 1e-4 * np.maximum(1.0, np.abs(positions).max(axis=1))
        origins = positions + eps[:, None] * normals
        albedo = self.albedo(origins, -normals, eps)
        samples = math.pi * self.radiance(integrator, origins, -normals, spp, seed) / albedo[:, None]
        return samples.mean(axis=1), samples.var(axis=1, ddof=1) / spp

    def albedo(self, origins, dirs, eps):
        """The diffuse albedo where each probe ray meets its point (which must be eps away)."""
        mi = self.mi
        if self.vectorised:
            ray = mi.Ray3f(mi.Point3f(origins.T.astype(np.float32)), mi.Vector3f(dirs.T.astype(np.float32)))
            si = self.scene.ray_intersect(ray)
            t = np.where(np.array(si.is_valid()), np.array(si.t), np.inf)
            rho = np.array(si.bsdf().eval_diffuse_reflectance(si)).T.astype(np.float64)
        else:
            t, rho = np.empty(len(origins)), np.empty((len(origins), 3))
            for i, (o, d) in enumerate(zip(origins, dirs)):
                si = self.scene.ray_intersect(mi.Ray3f(mi.Point3f(*o), mi.Vector3f(*d)))
                t[i] = si.t if si.is_valid() else np.inf
                rho[i] = np.array(si.bsdf().eval_diffuse_reflectance(si)) if si.is_valid() else 0.0
        stray = np.abs(t - eps) > 0.1 * eps
        if np.any(stray) or np.any(rho <= 0.0):
            raise SystemExit(f"mitsuba-check: {np.count_nonzero(stray)} probe rays missed their points")
        return rho

    def primary_hits(self, width, height):
        """Where the exported camera's ray through each pixel centre first hits (NaN: sky)."""
        mi = self.mi
        sensor = self.scene.sensors()[0]
        ys, xs = np.mgrid[0:height, 0:width]
        fx = ((xs.reshape(-1) + 0.5) / width).astype(np.float32)
        fy = ((ys.reshape(-1) + 0.5) / height).astype(np.float32)
        if not self.vectorised:
            out = np.full((len(fx), 3), np.nan)
            for i in range(len(fx)):
                ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f(fx[i], fy[i]), mi.Point2f(0.5, 0.5))
                si = self.scene.ray_intersect(ray)
                if si.is_valid():
                    out[i] = np.array(si.p)
            return out
        ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f(fx, fy), mi.Point2f(0.5, 0.5))
        si = self.scene.ray_intersect(ray)
        p = np.array(si.p).T.astype(np.float64)
        p[~np.array(si.is_valid())] = np.nan
        return p


class Comparison:
    """One row of the table."""

    def __init__(self, name, points, a, var_a, b, var_b, gated):
        self.name, self.points, self.gated = name, points, gated
        diff = a - b
        norm = np.sum(b**2)
        v = var_a + var_b
        self.rmse = math.sqrt(np.sum(diff**2) / norm)
        self.bias = np.sum(diff) / np.sum(b)
        self.noise_a = math.sqrt(np.sum(var_a) / norm)
        self.noise_b = math.sqrt(np.sum(var_b) / norm)
        self.excess = math.sqrt(max(0.0, self.rmse**2 - self.noise_a**2 - self.noise_b**2))
        self.excess_limit = math.sqrt(3.0 * math.sqrt(2.0 * np.sum(v**2)) / norm) + FLOOR
        self.bias_sigma = math.sqrt(np.sum(v)) / np.sum(b)
        self.bias_limit = 3.0 * self.bias_sigma + FLOOR
        self.ok = self.excess <= self.excess_limit and abs(self.bias) <= self.bias_limit

    def row(self):
        pct = lambda x: f"{100.0 * x:7.3f}"
        verdict = ("ok" if self.ok else "FAIL") if self.gated else ("-" if self.ok else "differs")
        return (
            f"{self.name:<44} {self.points:6d} {pct(self.rmse)} {pct(self.noise_a)} {pct(self.noise_b)}"
            f" {pct(self.excess)} {pct(self.excess_limit)} {pct(self.bias)} {pct(self.bias_limit)}  {verdict}"
        )


HEADER = (
    f"{'comparison (proxygi vs Mitsuba)':<44} {'points':>6} {'rRMSE%':>7} {'noiseP%':>7} {'noiseM%':>7}"
    f" {'excess%':>7} {'limit%':>7} {'bias%':>7} {'limit%':>7}  verdict"
)


def ground_mask(positions, normals, height):
    return (np.abs(positions[:, 1] - height) < 1e-3) & (normals[:, 1] > 0.999)


def compare(rows, name, mask, a, var_a, b, var_b, gated=True):
    for part, m in (("ground", mask), ("objects", ~mask)):
        if np.count_nonzero(m) == 0:
            continue
        rows.append(Comparison(f"{name}, {part}", int(np.count_nonzero(m)), a[m], var_a[m], b[m], var_b[m], gated))


def two_seeds(proxygi, args, out_stem, work):
    """Runs `proxygi ... reference ARGS --seed 1|2`; returns both frames and the time."""
    frames, seconds = [], 0.0
    for seed in (1, 2):
        path = os.path.join(work, f"{out_stem}-seed{seed}.exr")
        seconds += run([proxygi] + args + ["--seed", str(seed), "--out", path])
        frames.append(Frame(path))
    return frames, seconds


def mean_and_variance(frames, layers):
    a1 = sum(frames[0].values(layer) for layer in layers)
    a2 = sum(frames[1].values(layer) for layer in layers)
    return 0.5 * (a1 + a2), 0.25 * (a1 - a2) ** 2


def orientation_test(proxygi, work, mitsuba_variant, size, ref_spp, mi_spp):
    """A one-texel sun off every axis: the shadow must agree (see the module docs)."""
    import mitsuba as mi

    os.makedirs(work, exist_ok=True)
    # The sun's world direction: 30 degrees up, 55 degrees from -Z towards +X.
    elevation, azimuth = math.radians(30.0), math.radians(55.0)
    sun = np.array(
        [math.cos(elevation) * math.sin(azimuth), math.sin(elevation), -math.cos(elevation) * math.cos(azimuth)]
    )
    rotation, intensity = 25.0, 1.5
    # The texel holding it in the source image: the scene file turns the sky by R_y(rotation),
    # so the source direction is R_y(-rotation) sun, at the project's u = 0.5 + atan2(x, -z) / 2 pi.
    c, s = math.cos(math.radians(-rotation)), math.sin(math.radians(-rotation))
    src = np.array([c * sun[0] + s * sun[2], sun[1], -s * sun[0] + c * sun[2]])
    w, h = 64, 32
    u = 0.5 + math.atan2(src[0], -src[2]) / (2.0 * math.pi)
    v = math.acos(src[1]) / math.pi
    image = np.full((h, w, 3), 0.05, dtype=np.float32)
    image[min(h - 1, int(v * h)), int(u * w) % w] = 4000.0
    sky = os.path.join(work, "one_texel_sky.exr")
    mi.Bitmap(image).write(sky)
    # Where the texel's centre actually is (the direction shadows are cast from).
    tu, tv = (int(u * w) % w + 0.5) / w, (min(h - 1, int(v * h)) + 0.5) / h
    theta, phi = tv * math.pi, (tu - 0.5) * 2.0 * math.pi
    src_c = np.array([math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi)])
    c, s = math.cos(math.radians(rotation)), math.sin(math.radians(rotation))
    sun_c = np.array([c * src_c[0] + s * src_c[2], src_c[1], -s * src_c[0] + c * src_c[2]])
    center, radius = np.array([0.0, 0.5, 0.0]), 0.5
    # Geometry's prediction: the sphere's shadow on the ground is an ellipse centred on the
    # sphere's centre projected along the sun.
    predicted = center - sun_c * (center[1] / sun_c[1])
    # The camera looks at the shadow from beyond it, so that the sphere hides none of it.
    away = predicted / np.linalg.norm(predicted)
    eye = predicted + 3.0 * away + np.array([0.0, 5.0, 0.0])
    scene = {
        "description": "mitsuba-check orientation test: a sphere on a ground plane under one bright texel",
        "camera": {"eye": eye.tolist(), "target": (0.5 * predicted).tolist(), "up": [0, 1, 0], "fov_y_deg": 45},
        "environment": {"equirect": "one_texel_sky.exr", "intensity": intensity, "rotation_y_deg": rotation},
        "planes": [{"point": [0, 0, 0], "normal": [0, 1, 0], "half_extent": 4, "albedo": [0.5, 0.5, 0.5]}],
        "spheres": [{"center": center.tolist(), "radius": radius, "albedo": [0.5, 0.5, 0.5]}],
    }
    scene_path = os.path.join(work, "orientation.json")
    with open(scene_path, "w") as f:
        json.dump(scene, f, indent=1)
    ref_path = os.path.join(work, "orientation-reference.exr")
    common = ["--scene", scene_path]
    run([proxygi] + common + ["reference", "--lighting", "image", "--width", str(size), "--height", str(size),
                              "--spp", str(ref_spp), "--out", ref_path])
    export = os.path.join(work, "orientation-mitsuba")
    run([proxygi] + common + ["export", "--format", "mitsuba", "--out", export, "--width", str(size),
                              "--height", str(size)])
    frame = Frame(ref_path)
    positions, normals = frame.points()
    ground = ground_mask(positions, normals, 0.0)
    p, n = positions[ground], normals[ground]
    mitsuba = Mitsuba(os.path.join(export, "scene.xml"), mitsuba_variant)
    e_mi, _ = mitsuba.irradiance(p, n, 1, mi_spp, seed=11)
    e_ref = frame.values("direct")[ground]
    lum = lambda e: e @ np.array([0.2126, 0.7152, 0.0722])
    l_ref, l_mi = lum(e_ref), lum(e_mi)
    # The shadow: ground darker than half the lit ground's level (the median: most of the
    # ground is lit), weighted by the irradiance it misses; the noise of the lit ground
    # stays out of the weights.
    lit = np.median(np.concatenate([l_ref, l_mi]))

    def centroid(l):
        weight = np.where(l < 0.5 * lit, lit - l, 0.0)
        return (weight[:, None] * p).sum(0) / max(1e-12, weight.sum())

    c_ref, c_mi = centroid(l_ref), centroid(l_mi)
    correlation = float(np.corrcoef(l_ref, l_mi)[0, 1])
    d_pair = float(np.linalg.norm((c_ref - c_mi)[[0, 2]])) / radius
    d_ref = float(np.linalg.norm((c_ref - predicted)[[0, 2]])) / radius
    d_mi = float(np.linalg.norm((c_mi - predicted)[[0, 2]])) / radius
    ok = d_pair <= SHADOW_RADII and max(d_ref, d_mi) <= SHADOW_GEOMETRY_RADII
    ok = ok and correlation >= SHADOW_CORRELATION
    fmt = lambda c: f"({c[0]:+.3f}, {c[2]:+.3f})"
    log("orientation test (one-texel sun at 30 deg elevation, 55 deg azimuth, sky turned 25 deg, x1.5):")
    log(f"  shadow centroid (x, z): reference {fmt(c_ref)}, Mitsuba {fmt(c_mi)}, geometry {fmt(predicted)}")
    log(f"  apart: {d_pair:.3f} radii (limit {SHADOW_RADII}); from geometry: reference {d_ref:.3f},"
        f" Mitsuba {d_mi:.3f} (limit {SHADOW_GEOMETRY_RADII}); ground correlation {correlation:.4f}"
        f" (limit {SHADOW_CORRELATION}): {'ok' if ok else 'FAIL'}")
    return ok


def camera_check(mitsuba, frame):
    """The exported camera sees what proxygi's does: pixel-centre hits agree."""
    hits = mitsuba.primary_hits(frame.width, frame.height)
    mitsuba_covered = ~np.isnan(hits[:, 0])
    same_coverage = float(np.mean(mitsuba_covered == frame.covered))
    both = mitsuba_covered & frame.covered
    distance = np.linalg.norm(hits[both] - frame.layer["position"][both], axis=1)
    close = float(np.mean(distance < 1e-3))
    ok = same_coverage >= 0.99 and close >= 0.99
    log(f"camera: coverage agrees at {100 * same_coverage:.2f}% of pixels, hit points within 1 mm at"
        f" {100 * close:.2f}% of the covered ones (limits 99%): {'ok' if ok else 'FAIL'}")
    return ok


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--proxygi", required=True, help="the proxygi binary")
    parser.add_argument("--work", required=True, help="scratch folder")
    parser.add_argument("--variant", default="llvm_ad_rgb", choices=["llvm_ad_rgb", "scalar_rgb"])
    parser.add_argument("--size", type=int, default=64, help="image side, pixels")
    parser.add_argument("--ref-spp", type=int, default=1024, help="samples per pixel of each reference seed")
    parser.add_argument("--mitsuba-spp", type=int, default=4096, help="rays per point in Mitsuba")
    args = parser.parse_args()

    import mitsuba as mi

    mi.set_variant(args.variant)
    started = time.time()
    work = os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    size, ref_spp, mi_spp = args.size, args.ref_spp, args.mitsuba_spp
    if args.variant == "scalar_rgb":
        # One Python call per ray: fewer rays (the noise estimates account for it).
        size, mi_spp = min(size, 48), min(mi_spp, 512)
    log(f"Mitsuba {mi.__version__} ({args.variant}), {size}x{size} points, reference 2 x {ref_spp} spp,"
        f" Mitsuba {mi_spp} rays per point")

    failed = []
    if not orientation_test(args.proxygi, os.path.join(work, "orientation"), args.variant, size, ref_spp, mi_spp):
        failed.append("orientation")

    common = ["--scene", SCENE]
    dims = ["--width", str(size), "--height", str(size)]
    export = os.path.join(work, "spheres-mitsuba")
    run([args.proxygi] + common + ["export", "--format", "mitsuba", "--out", export] + dims)
    mitsuba = Mitsuba(os.path.join(export, "scene.xml"), args.variant)
    with open(SCENE) as f:
        ground_height = json.load(f)["planes"][0]["point"][1]

    reference = ["reference", "--lighting", "image", "--spp", str(ref_spp)] + dims
    one, t_one = two_seeds(args.proxygi, common + reference + ["--bounce", "shadowed"], "one-bounce", work)
    log(f"reference, one shadowed bounce: 2 seeds in {t_one:.1f} s")
    if not camera_check(mitsuba, one[0]):
        failed.append("camera")
    positions, normals = one[0].points()
    ground = ground_mask(positions, normals, ground_height)

    rows = []
    t0 = time.time()
    mi_direct, mi_direct_var = mitsuba.irradiance(positions, normals, 1, mi_spp, seed=1)
    mi_one, mi_one_var = mitsuba.irradiance(positions, normals, 2, mi_spp, seed=2)
    mi_all, mi_all_var = mitsuba.irradiance(positions, normals, -1, mi_spp, seed=3)
    log(f"Mitsuba, max_depth 1, 2 and -1: {time.time() - t0:.1f} s")
    a, var_a = mean_and_variance(one, ["direct"])
    compare(rows, "direct (max_depth 1)", ground, a, var_a, mi_direct, mi_direct_var)
    a, var_a = mean_and_variance(one, ["direct", "indirect"])
    compare(rows, "one bounce (max_depth 2)", ground, a, var_a, mi_one, mi_one_var)

    every, t_all = two_seeds(args.proxygi, common + reference + ["--bounces", "all"], "all-bounces", work)
    log(f"reference, all bounces: 2 seeds in {t_all:.1f} s")
    a, var_a = mean_and_variance(every, ["irradiance"])
    compare(rows, "all bounces (max_depth -1)", ground, a, var_a, mi_all, mi_all_var)

    gpu_path = os.path.join(work, "gpu.exr")
    t_gpu = run([args.proxygi] + common + ["render", "--out", gpu_path] + dims)
    log(f"proxygi render (GPU): {t_gpu:.1f} s")
    gpu = Frame(gpu_path)
    # The GPU's points are its rasteriser's: compare at the pixels whose point and normal
    # are the reference's (silhouettes differ).
    same = gpu.covered & one[0].covered
    same &= np.linalg.norm(gpu.layer["position"] - one[0].layer["position"], axis=1) < 1e-3
    same &= np.sum(gpu.layer["normal"] * one[0].layer["normal"], axis=1) > 0.9999
    keep = same[one[0].covered]
    zero = np.zeros_like(mi_all[keep])
    g_direct, g_total = gpu.layer["direct"][same], gpu.layer["irradiance"][same]
    compare(rows, "GPU direct (not gated)", ground[keep], g_direct, zero, mi_direct[keep], mi_direct_var[keep],
            gated=False)
    compare(rows, "GPU total vs all bounces (not gated)", ground[keep], g_total, zero, mi_all[keep],
            mi_all_var[keep], gated=False)

    log("")
    log(HEADER)
    for row in rows:
        log(row.row())
    failed += [r.name for r in rows if r.gated and not r.ok]
    ok = not failed
    log("")
    log("rRMSE: relative RMSE; noiseP / noiseM: proxygi's and Mitsuba's own noise (their expected rRMSE);")
    log("excess: rRMSE with both noises removed; limits: 3 sigma + 0.1% (see scripts/mitsuba_check.py).")
    log(f"mitsuba-check: {'passed' if ok else 'FAILED: ' + ', '.join(failed)} in {time.time() - started:.0f} s")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
