"""The path tracer's physical reading of a gr material (ext/shading/bsdf.h), through the
test bindings _core.testing.bsdf_eval (f |cos theta_i| and the sampling pdf of the continuous
lobes) and _core.testing.bsdf_sample (wi, weight, pdf, delta, transmitted, ok).

Expected values never come from the code under test. They are
  - closed forms: Lambert's albedo kd; the normalised Phong lobe (e + 2) / (2 pi) cos^e
    times cos theta_i integrates to 1 at normal incidence; the GGX normals a mirror
    reflection keeps at normal incidence (theta_m < 45 degrees) carry 1 / (1 + alpha^2) of
    D(m) cos(theta_m); the exact Fresnel reflectance;
  - integrals in microfacet-normal space computed here with numpy from the textbook GGX D,
    Smith G1 and Fresnel formulas (Walter et al. 2007), against the code's integrals in
    direction space: the two parametrisations agree only if the code's Jacobians are right;
  - Gauss-Legendre x periodic-trapezoid quadrature over the sphere, whose error is checked
    on the closed forms first.
The normal is +z; wo lies in the xz-plane at theta_o from it.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from raytracer import _core

N = np.array([0.0, 0.0, 1.0])
RNG_SEED = 20261212


def wo_at(theta_deg: float) -> np.ndarray:
    t = math.radians(theta_deg)
    return np.array([math.sin(t), 0.0, math.cos(t)])


# ---------------------------------------------------------------- quadrature over the sphere

def sphere_grid(theta_max=math.pi, panels=64, order=8, n_phi=512):
    """Nodes (M, 3) and weights (M,) for integrals over directions with theta in [0,
    theta_max] about +z: Gauss-Legendre in theta on `panels` equal panels (pi/2 is a panel
    edge when theta_max = pi, so the horizon's jump costs no accuracy), the periodic
    trapezoid rule in phi. Also returns each node's (theta panel, phi index), for binning."""
    x, w = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(0.0, theta_max, panels + 1)
    half = 0.5 * (edges[1:] - edges[:-1])
    mid = 0.5 * (edges[1:] + edges[:-1])
    theta = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    wt = (half[:, None] * w[None, :]).ravel() * np.sin(theta)
    panel = np.repeat(np.arange(panels), order)
    phi = (np.arange(n_phi) + 0.5) * (2 * math.pi / n_phi)
    T, P = np.meshgrid(theta, phi, indexing="ij")
    dirs = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], axis=-1).reshape(-1, 3)
    weights = (wt[:, None] * np.full(n_phi, 2 * math.pi / n_phi)[None, :]).ravel()
    cells = np.stack(np.meshgrid(panel, np.arange(n_phi), indexing="ij"), axis=-1).reshape(-1, 2)
    return dirs, weights, cells


GRID = sphere_grid()
M_GRID = sphere_grid(theta_max=math.pi / 2, panels=128)   # microfacet normals: upper hemisphere


def integrals(material, wo, **kw):
    """(albedo RGB, pdf integral) of the continuous lobes: the integrals over the sphere of
    bsdf_eval's f |cos| and pdf."""
    dirs, w, _ = GRID
    ev = _core.testing.bsdf_eval(material, N, wo, dirs, **kw)
    return (ev[:, :3] * w[:, None]).sum(axis=0), float((ev[:, 3] * w).sum())


def draw(material, wo, n=200_000, seed=RNG_SEED, **kw):
    u = np.random.default_rng(seed).random((n, 3))
    return _core.testing.bsdf_sample(material, N, wo, u, **kw)


# ---------------------------------------------------------------- independent formulas (numpy)

def ggx_d(cos_m, alpha):
    a2 = alpha * alpha
    t = cos_m * cos_m * (a2 - 1) + 1
    return np.where(cos_m > 0, a2 / (math.pi * t * t), 0.0)


def smith_g1(v, m, alpha):
    """Smith's masking for GGX, 2 / (1 + sqrt(1 + alpha^2 tan^2 theta_v)); 0 where v sees m's back."""
    vn = v[..., 2]
    c2 = vn * vn
    t2 = np.maximum(0.0, 1 - c2) / np.maximum(c2, 1e-300)
    g = 2 / (1 + np.sqrt(1 + alpha * alpha * t2))
    return np.where((v * m).sum(-1) * vn > 0, g, 0.0)


def fresnel(cos_i, eta_i, eta_t):
    """Unpolarised dielectric reflectance (Hecht), 1 beyond the critical angle."""
    cos_i = np.clip(cos_i, 1e-12, 1.0)
    sin_t = eta_i / eta_t * np.sqrt(1 - cos_i ** 2)
    tir = sin_t >= 1
    cos_t = np.sqrt(np.maximum(0.0, 1 - sin_t ** 2))
    rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t)
    rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t)
    return np.where(tir, 1.0, 0.5 * (rs ** 2 + rp ** 2))


def reflect_about(wo, m):
    return 2 * (wo * m).sum(-1, keepdims=True) * m - wo


def refract_through(wo, m, eta):
    """Snell: the direction -wo continues in through a facet m (eta = eta_i / eta_t);
    (direction, valid) with valid False on total internal reflection."""
    c = (wo * m).sum(-1, keepdims=True)
    k = 1 - eta * eta * (1 - c * c)
    t = -eta * wo + (eta * c - np.sqrt(np.maximum(k, 0))) * m
    return t / np.linalg.norm(t, axis=-1, keepdims=True), k[..., 0] >= 0


def microfacet_integrals(wo, alpha, kind, eta_i=1.0, eta_t=1.5):
    """(albedo, pdf integral, transmitted albedo) of a GGX lobe by integrating over the
    microfacet normal m, with normals drawn from the distribution of normals visible from
    wo (Heitz 2018), density G1(wo, m) max(0, wo.m) D(m) / cos_o. For each m:
    the mirror direction counts (weight F for a dielectric, 1 for a conductor) where it is
    above the surface and wo sees m's front; the refracted direction (weight 1 - F) where
    it exists and is below the surface. f |cos_i| d(omega_i) = D G (wo.m) / cos_o d(omega_m)
    for either side, which is what makes this independent of the direction-space Jacobians."""
    m, w, _ = M_GRID
    wo = np.broadcast_to(wo, m.shape)
    cos_o = wo[:, 2]
    om = (wo * m).sum(-1)
    dm = smith_g1(wo, m, alpha) * np.maximum(om, 0) * ggx_d(m[:, 2], alpha) / cos_o   # sampling density of m
    ok = om > 0
    r = reflect_about(wo, m)
    refl = ok & (r[:, 2] > 0)
    F = fresnel(om, eta_i, eta_t) if kind == "dielectric" else np.ones_like(om)
    g_r = smith_g1(wo, m, alpha) * smith_g1(r, m, alpha)
    d = ggx_d(m[:, 2], alpha)
    albedo = (w * np.where(refl, F * d * g_r * om / cos_o, 0.0)).sum()
    pdf = (w * np.where(refl, F * dm, 0.0)).sum()
    trans = 0.0
    if kind == "dielectric":
        t, valid = refract_through(wo, m, eta_i / eta_t)
        tr = ok & valid & (t[:, 2] < 0) & (F < 1)
        g_t = smith_g1(wo, m, alpha) * smith_g1(t, m, alpha)
        trans = (w * np.where(tr, (1 - F) * d * g_t * om / cos_o, 0.0)).sum()
        pdf += (w * np.where(tr, (1 - F) * dm, 0.0)).sum()
        albedo += trans
    return float(albedo), float(pdf), float(trans)


def phong_pdf_numpy(wo, wi, e):
    """The normalised Phong sampling lobe (e + 1) / (2 pi) cos^e(alpha) about the mirror
    direction, cut at the horizon (bsdf.h draws the whole lobe and drops what falls below)."""
    r = reflect_about(wo, N)
    c = wi @ r
    return np.where((c > 0) & (wi[:, 2] > 0), (e + 1) / (2 * math.pi) * np.maximum(c, 0) ** e, 0.0)


# ---------------------------------------------------------------- the materials

def lambert(kd=(1, 1, 1)):
    return _core.Material(kd=list(kd))


def phong(e, ks=(1, 1, 1)):
    return _core.Material(kd=[0, 0, 0], ks=list(ks), shininess=e)


def conductor(r, reflect=(1, 1, 1)):
    return _core.Material(kd=[0, 0, 0], reflect=list(reflect), roughness=r)


def dielectric(r):
    return _core.Material(kd=[0, 0, 0], transmit=[1, 1, 1], roughness=r)


CONTINUOUS = {
    "lambert": lambert((0.2, 0.5, 0.9)),
    "phong1": phong(1), "phong10": phong(10), "phong100": phong(100),
    "conductor0.2": conductor(0.2), "conductor0.5": conductor(0.5), "conductor0.9": conductor(0.9),
    "dielectric0.3": dielectric(0.3),
    "lambert+phong": _core.Material(kd=[0.4, 0.4, 0.4], ks=[0.4, 0.4, 0.4], shininess=20),
    "lambert+conductor": _core.Material(kd=[0.5, 0.3, 0.2], reflect=[0.3, 0.3, 0.3], roughness=0.5),
}
ANGLES = [0.0, 35.0, 70.0]


# ---------------------------------------------------------------- the quadrature itself

@pytest.mark.slow
def test_the_quadrature_is_accurate_on_closed_forms():
    dirs, w, _ = GRID
    assert abs(w.sum() - 4 * math.pi) < 1e-9
    assert abs((w * np.maximum(dirs[:, 2], 0)).sum() - math.pi) < 1e-9      # cosine over the hemisphere
    for e in (1, 10, 100):   # a Phong lobe about a tilted axis, cut at the horizon nowhere
        a = wo_at(20.0)
        c = np.maximum(dirs @ a, 0)
        assert abs((w * (e + 1) / (2 * math.pi) * c ** e).sum() - 1) < 1e-6
    m, wm, _ = M_GRID
    for alpha in (0.04, 0.25, 0.81):   # D(m) cos(theta_m) is a density over the hemisphere
        assert abs((wm * ggx_d(m[:, 2], alpha) * m[:, 2]).sum() - 1) < 1e-5
        # and so is the visible normals' G1(wo, m) (wo.m) D(m) / cos_o, from any wo
        for theta in (0.0, 45.0, 80.0):
            wo = np.broadcast_to(wo_at(theta), m.shape)
            om = np.maximum((wo * m).sum(-1), 0)
            dv = smith_g1(wo, m, alpha) * om * ggx_d(m[:, 2], alpha) / wo[:, 2]
            assert abs((wm * dv).sum() - 1) < 1e-3, (alpha, theta)


# ---------------------------------------------------------------- (a) the pdf integrates to what it should

@pytest.mark.parametrize("theta_o", ANGLES)
def test_lambert_pdf_and_albedo(theta_o):
    albedo, pdf = integrals(lambert((0.2, 0.5, 0.9)), wo_at(theta_o))
    assert abs(pdf - 1) < 1e-6
    assert np.allclose(albedo, [0.2, 0.5, 0.9], atol=1e-6)


@pytest.mark.parametrize("e", [1, 10, 100])
def test_phong_at_normal_incidence_pdf_is_one_and_albedo_is_ks(e):
    # (e + 2)/(2 pi) int cos^e(theta) cos(theta) d(omega) = (e + 2) int_0^1 mu^(e+1) d(mu) = 1.
    albedo, pdf = integrals(phong(e, (0.9, 0.6, 0.3)), wo_at(0.0))
    assert abs(pdf - 1) < 1e-6
    assert np.allclose(albedo, [0.9, 0.6, 0.3], atol=1e-6)


@pytest.mark.parametrize("e", [1, 10, 100])
@pytest.mark.parametrize("theta_o", [35.0, 70.0])
def test_phong_oblique_pdf_is_the_lobe_above_the_horizon(e, theta_o):
    """The sampling lobe is normalised over the whole hemisphere about the mirror direction;
    bsdf.h draws from it and drops what falls below the surface. So bsdf_eval's pdf is the
    numpy lobe cut at the horizon, its integral is < 1 (what is left after the cut), and the
    fraction of bsdf_sample calls that return a sample is that same integral."""
    wo = wo_at(theta_o)
    dirs, w, _ = GRID
    ev = _core.testing.bsdf_eval(phong(e), N, wo, dirs)
    expected = phong_pdf_numpy(wo, dirs, e)
    assert np.allclose(ev[:, 3], expected, rtol=1e-9, atol=1e-12)
    kept = float((w * expected).sum())
    assert kept <= 1 + 1e-6
    if e == 1:   # a wide lobe about an oblique mirror direction always crosses the horizon
        assert kept < 0.99
    s = draw(phong(e), wo)
    n = len(s)
    assert abs(s[:, 9].mean() - kept) < 5 * math.sqrt(kept * (1 - kept) / n) + 1e-4
    albedo, _ = integrals(phong(e), wo)
    assert np.all(albedo <= 1 + 1e-9)


@pytest.mark.parametrize("roughness", [0.2, 0.5, 0.9])
@pytest.mark.parametrize("theta_o", ANGLES)
def test_rough_conductor_pdf_and_albedo_against_microfacet_space(roughness, theta_o):
    alpha = roughness ** 2   # Burley's remapping (shading/glossy.h)
    wo = wo_at(theta_o)
    albedo, pdf = integrals(conductor(roughness), wo)
    e_albedo, e_pdf, _ = microfacet_integrals(wo, alpha, "conductor")
    assert abs(pdf - e_pdf) < 2e-4 and pdf <= 1 + 1e-6
    assert np.allclose(albedo, e_albedo, atol=2e-4)
    # Single-scattering GGX loses energy (more when rough), never gains any.
    assert np.all(albedo <= 1 + 1e-4)
    if theta_o == 0:
        # Closed form: the mirror of wo = n about m is above the horizon iff theta_m < 45
        # degrees, and P(tan^2 theta_m < 1) = 1 / (1 + alpha^2) for GGX normals.
        assert abs(pdf - 1 / (1 + alpha ** 2)) < 2e-4


@pytest.mark.slow
@pytest.mark.parametrize("theta_o", ANGLES)
@pytest.mark.parametrize("side", ["outside", "inside"])
def test_rough_dielectric_pdf_and_albedo_against_microfacet_space(theta_o, side):
    """Reflection and transmission sides together. From inside (eta 1.5 -> 1) part of the
    normals refract totally and reflect with F = 1. radiance=False: the transmitted flux is
    not scaled by (eta_i / eta_t)^2, so the albedo is the energy balance (<= 1)."""
    eta_i, eta_t = (1.0, 1.5) if side == "outside" else (1.5, 1.0)
    wo = wo_at(theta_o)
    albedo, pdf = integrals(dielectric(0.3), wo, eta_i=eta_i, eta_t=eta_t, radiance=False)
    e_albedo, e_pdf, e_trans = microfacet_integrals(wo, 0.09, "dielectric", eta_i, eta_t)
    assert abs(pdf - e_pdf) < 1e-3
    assert np.allclose(albedo, e_albedo, atol=1e-3)
    assert np.all(albedo <= 1 + 1e-3)
    dirs, w, _ = GRID
    ev = _core.testing.bsdf_eval(dielectric(0.3), N, wo, dirs, eta_i=eta_i, eta_t=eta_t, radiance=False)
    below = dirs[:, 2] < 0
    assert abs((ev[below, 0] * w[below]).sum() - e_trans) < 1e-3
    # radiance=True scales only the transmitted side, by (eta_i / eta_t)^2.
    ev_r = _core.testing.bsdf_eval(dielectric(0.3), N, wo, dirs, eta_i=eta_i, eta_t=eta_t, radiance=True)
    assert np.allclose(ev_r[below, :3], ev[below, :3] * (eta_i / eta_t) ** 2, rtol=1e-9, atol=1e-300)
    assert np.array_equal(ev_r[~below], ev[~below])


def test_mixture_pdf_integrates_to_the_continuous_lobes_share():
    """kd 0.3, ks 0.3 (Phong 10), reflect 0.2 (a smooth mirror, a delta lobe): lobes are
    picked by their mean weight, so the continuous ones get 0.6 / 0.8 of the picks, and at
    normal incidence neither loses anything below the horizon."""
    m = _core.Material(kd=[0.3, 0.3, 0.3], ks=[0.3, 0.3, 0.3], shininess=10, reflect=[0.2, 0.2, 0.2])
    albedo, pdf = integrals(m, wo_at(0.0))
    assert abs(pdf - 0.75) < 1e-6
    assert np.allclose(albedo, 0.6, atol=1e-6)
    s = draw(m, wo_at(0.0))
    delta = s[:, 7] == 1
    assert abs(delta.mean() - 0.25) < 5 * math.sqrt(0.25 * 0.75 / len(s))
    assert np.allclose(s[delta, 3:6], 0.2 / 0.25) and np.all(s[delta, 6] == 0)
    assert np.allclose(s[delta, :3], [0, 0, 1])   # the mirror direction of wo = n


# ---------------------------------------------------------------- (b) evaluate matches sample

@pytest.mark.parametrize("name", list(CONTINUOUS))
@pytest.mark.parametrize("theta_o", ANGLES)
def test_sample_weight_and_pdf_match_eval(name, theta_o):
    m = CONTINUOUS[name]
    wo = wo_at(theta_o)
    s = draw(m, wo, n=20_000)
    ok = (s[:, 9] == 1) & (s[:, 7] == 0)
    assert ok.sum() > 1000
    wi = s[ok, :3]
    assert np.allclose(np.linalg.norm(wi, axis=1), 1, atol=1e-9)
    ev = _core.testing.bsdf_eval(m, N, wo, wi)
    assert np.all(ev[:, 3] > 0)
    assert np.allclose(s[ok, 6], ev[:, 3], rtol=1e-9)
    assert np.allclose(s[ok, 3:6], ev[:, :3] / ev[:, 3:4], rtol=1e-9)
    assert np.array_equal(s[ok, 8] == 1, wi[:, 2] < 0)   # transmitted = wi below the surface


# ---------------------------------------------------------------- (c) sampled directions follow the pdf

def histogram_chi2(material, wo, n=200_000, **kw):
    """Chi-square of bsdf_sample's continuous directions against bsdf_eval's pdf over cells
    of 2 theta-panels x 16 phi-nodes of GRID (the pdf integrated exactly over each cell by
    the grid's own nodes). Cells expecting fewer than 20 samples are pooled."""
    dirs, w, cells = GRID
    pdf = _core.testing.bsdf_eval(material, N, wo, dirs, **kw)[:, 3]
    cell = (cells[:, 0] // 2) * 32 + cells[:, 1] // 16
    expected = np.bincount(cell, weights=pdf * w, minlength=32 * 32) * n
    s = draw(material, wo, n=n, **kw)
    keep = (s[:, 9] == 1) & (s[:, 7] == 0)
    wi = s[keep, :3]
    theta = np.arccos(np.clip(wi[:, 2], -1, 1))
    phi = np.mod(np.arctan2(wi[:, 1], wi[:, 0]), 2 * math.pi)
    ti = np.minimum((theta / (2 * math.pi / 64)).astype(int), 31)
    pj = np.minimum((phi / (2 * math.pi / 32)).astype(int), 31)
    observed = np.bincount(ti * 32 + pj, minlength=32 * 32).astype(float)
    big = expected >= 20
    o = np.append(observed[big], observed[~big].sum())
    e = np.append(expected[big], expected[~big].sum())
    if e[-1] < 20:
        o, e = o[:-1], e[:-1]
    chi2 = float(((o - e) ** 2 / e).sum())
    return chi2, len(e) - 1, keep.sum(), expected.sum()


HISTOGRAM_CASES = [("lambert", 0.0, {}), ("phong1", 35.0, {}), ("phong10", 70.0, {}), ("phong100", 35.0, {}),
                   ("conductor0.2", 35.0, {}), ("conductor0.5", 0.0, {}), ("conductor0.9", 70.0, {}),
                   ("dielectric0.3", 35.0, {}),
                   ("dielectric0.3", 70.0, {"eta_i": 1.5, "eta_t": 1.0}),
                   ("lambert+phong", 35.0, {}), ("lambert+conductor", 70.0, {})]


@pytest.mark.parametrize("name, theta_o, kw", HISTOGRAM_CASES)
def test_sampled_directions_follow_the_pdf(name, theta_o, kw):
    chi2, dof, count, expected_count = histogram_chi2(CONTINUOUS[name], wo_at(theta_o), **kw)
    # The chi-square statistic has mean dof and variance 2 dof: 5 sigma.
    assert chi2 < dof + 5 * math.sqrt(2 * dof), (chi2, dof)
    # And as many continuous samples as the pdf's integral promises (binomial, 5 sigma).
    p = min(1.0, expected_count / 200_000)
    assert abs(count - expected_count) < 5 * math.sqrt(200_000 * p * (1 - p)) + 1


@pytest.mark.parametrize("theta_o, eta_i, eta_t", [(35.0, 1.0, 1.5), (70.0, 1.5, 1.0)])
def test_rough_dielectric_sampler_energy(theta_o, eta_i, eta_t):
    """What bsdf_sample returns for rough glass is what bsdf_eval describes: it returns a
    sample exactly as often as eval's pdf integrates to (the microfacet-space integral), and
    its mean weight is the albedo (<= 1: the surface creates no energy)."""
    wo = wo_at(theta_o)
    m = dielectric(0.3)
    albedo, pdf = integrals(m, wo, eta_i=eta_i, eta_t=eta_t, radiance=False)
    s = draw(m, wo, eta_i=eta_i, eta_t=eta_t, radiance=False)
    n = len(s)
    assert abs(s[:, 9].mean() - pdf) < 5 * math.sqrt(pdf * (1 - pdf) / n)
    w = s[:, 3]
    assert abs(w.mean() - albedo[0]) < 5 * w.std() / math.sqrt(n) + 1e-4


# ---------------------------------------------------------------- (d) energy

@pytest.mark.parametrize("name", list(CONTINUOUS))
@pytest.mark.parametrize("theta_o", ANGLES)
def test_albedo_of_white_materials_is_at_most_one_and_the_sampler_agrees(name, theta_o):
    """The albedo by quadrature of eval, and E[weight] over bsdf_sample (the estimator the
    path tracer uses): equal within the Monte Carlo error, both <= 1 per channel (for a
    material whose colours are at most white)."""
    m = CONTINUOUS[name]
    wo = wo_at(theta_o)
    albedo, _ = integrals(m, wo)
    assert np.all(albedo <= 1 + 1e-4)
    s = draw(m, wo, n=100_000)
    wgt = s[:, 3:6]   # 0 where no sample: the path ends
    mc = wgt.mean(axis=0)
    se = wgt.std(axis=0) / math.sqrt(len(s))
    assert np.all(np.abs(mc - albedo) < 5 * se + 1e-4), (mc, albedo, se)


def test_energy_cap_kd_07_ks_05():
    """Classic scenes have kd 0.7 and ks 0.5: every lobe is divided by the largest channel
    of kd + ks (1.2), so at normal incidence the albedo is (0.7 + 0.5) / 1.2 = 1 exactly,
    and below 1 elsewhere."""
    m = _core.Material(kd=[0.7, 0.7, 0.7], ks=[0.5, 0.5, 0.5], shininess=10)
    albedo, pdf = integrals(m, wo_at(0.0))
    assert np.allclose(albedo, 1.0, atol=1e-6) and abs(pdf - 1) < 1e-6
    for t in (35.0, 70.0, 85.0):
        albedo, _ = integrals(m, wo_at(t))
        assert np.all(albedo <= 1 + 1e-9)
    # A red mixture: only the channel over 1 decides the scale (kd + ks = 1.4 in red).
    m = _core.Material(kd=[0.9, 0.2, 0.1], ks=[0.5, 0.5, 0.5], shininess=10)
    albedo, _ = integrals(m, wo_at(0.0))
    assert np.allclose(albedo, np.array([1.4, 0.7, 0.6]) / 1.4, atol=1e-6)


# ---------------------------------------------------------------- (e) reciprocity

@pytest.mark.parametrize("name", ["lambert", "phong1", "phong10", "phong100", "conductor0.2", "conductor0.5",
                                  "conductor0.9", "lambert+phong", "lambert+conductor"])
def test_reciprocity(name):
    m = CONTINUOUS[name]
    rng = np.random.default_rng(7)
    # Pairs in the upper hemisphere, biased toward mirror configurations so the peaked lobes
    # are non-zero: wi near the mirror direction of wo.
    pairs = []
    for _ in range(60):
        a = rng.normal(size=3)
        a[2] = abs(a[2]) + 0.2
        a /= np.linalg.norm(a)
        mir = reflect_about(a, N)
        b = mir + 0.15 * rng.normal(size=3)
        b[2] = abs(b[2]) + 0.02
        b /= np.linalg.norm(b)
        pairs.append((a, b))
    nonzero = 0
    for a, b in pairs:
        f_ab = _core.testing.bsdf_eval(m, N, a, b[None, :])[0, :3] / b[2]   # f(wo=a, wi=b)
        f_ba = _core.testing.bsdf_eval(m, N, b, a[None, :])[0, :3] / a[2]
        assert np.allclose(f_ab, f_ba, rtol=1e-9, atol=1e-12)
        nonzero += bool(np.any(f_ab > 1e-6))
    assert nonzero > 30


# ---------------------------------------------------------------- (f) the smooth dielectric

@pytest.mark.parametrize("eta_i, eta_t", [(1.0, 1.5), (1.5, 1.0)])
@pytest.mark.parametrize("theta_o", [0.0, 30.0, 45.0, 60.0, 80.0])
def test_smooth_dielectric_reflects_with_fresnel_probability(eta_i, eta_t, theta_o):
    m = _core.Material(kd=[0, 0, 0], transmit=[1, 1, 1])
    wo = wo_at(theta_o)
    F = float(fresnel(math.cos(math.radians(theta_o)), eta_i, eta_t))
    n = 100_000
    for radiance in (True, False):
        s = draw(m, wo, n=n, eta_i=eta_i, eta_t=eta_t, radiance=radiance)
        assert np.all(s[:, 9] == 1) and np.all(s[:, 7] == 1) and np.all(s[:, 6] == 0)
        refl = s[:, 8] == 0
        assert abs(refl.mean() - F) < 5 * math.sqrt(max(F * (1 - F), 1e-12) / n) + 1e-9, (refl.mean(), F)
        assert np.allclose(s[refl, :3], reflect_about(wo, N))
        assert np.allclose(s[refl, 3:6], 1.0)
        if F < 1:
            t, valid = refract_through(wo, N, eta_i / eta_t)
            assert valid
            assert np.allclose(s[~refl, :3], t)
            scale = (eta_i / eta_t) ** 2 if radiance else 1.0
            assert np.allclose(s[~refl, 3:6], scale)
    # The choice is u_lobe < F: on an even grid of u the reflected fraction is F to 1 / n.
    u = np.column_stack([(np.arange(n) + 0.5) / n, np.full(n, 0.5), np.full(n, 0.5)])
    s = _core.testing.bsdf_sample(m, N, wo, u, eta_i=eta_i, eta_t=eta_t)
    assert abs((s[:, 8] == 0).mean() - F) <= 2.0 / n


def test_smooth_dielectric_has_no_continuous_part():
    m = _core.Material(kd=[0, 0, 0], transmit=[1, 1, 1])
    dirs, w, _ = GRID
    ev = _core.testing.bsdf_eval(m, N, wo_at(30.0), dirs)
    assert np.all(ev == 0)


@pytest.mark.parametrize("eta_o, eta_b", [(1.0, 1.5), (1.5, 1.0)])
def test_rough_dielectric_transmission_obeys_generalised_reciprocity(eta_o, eta_b):
    """Veach (1997, eq. 5.14): for the radiance BTDF, f(wi -> wo) / eta_o^2 = f(wo -> wi) /
    eta_i^2, each eta the index on that direction's side. And the flux (adjoint) BTDF that
    photons use, radiance=False, is the radiance one with the directions swapped (eq. 3.20).
    bsdf_eval(wo, wi) gives f(wi -> wo) |cos_i|; the reverse query looks from wi's side, its
    normal flipped and the indices swapped."""
    m = dielectric(0.3)
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(200):
        a = rng.normal(size=3)
        a[2] = abs(a[2]) + 0.1
        a /= np.linalg.norm(a)
        b = rng.normal(size=3)
        b[2] = -abs(b[2]) - 0.1
        b /= np.linalg.norm(b)
        fwd = {rad: _core.testing.bsdf_eval(m, N, a, b[None], eta_i=eta_o, eta_t=eta_b, radiance=rad)[0, :3] / abs(b[2])
               for rad in (True, False)}
        rev = {rad: _core.testing.bsdf_eval(m, -N, b, a[None], eta_i=eta_b, eta_t=eta_o, radiance=rad)[0, :3] / abs(a[2])
               for rad in (True, False)}
        assert np.allclose(fwd[True] / eta_o ** 2, rev[True] / eta_b ** 2, rtol=1e-9, atol=1e-300)
        assert np.allclose(fwd[False], rev[True], rtol=1e-9, atol=1e-300)
        checked += bool(fwd[True][0] > 1e-4)
    assert checked > 30   # pairs where the lobe is not negligible (TIR and grazing give 0)
