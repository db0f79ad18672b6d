"""Ambient (sky) irradiance on a surface of any tilt, above or under flat water.

The split integrator shades opaque points with E(n) = cubic(n_z) fitted to the irradiance
of an azimuthally symmetric environment (the sky without the sun):
- in air: the sky above; below the horizon the water, which mirrors the sky with
  Fresnel weight F and lets the seabed's light out with weight (1 - F) / n^2;
- under water: the sky inside Snell's window, n^2 (1 - F) L_sky, plus the seabed's light
  reflected back down by the surface (totally outside the window), and the seabed below.
The seabed's own radiance is solved self-consistently (a few fixed-point passes).
Absorption is left to the integrator (it knows each point's depth). RGB, sky units.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .sky import Sky, fresnel_unpolarised, without_sun

N_THETA = 360
N_Z = np.linspace(-1.0, 1.0, 41)


@dataclass(frozen=True)
class AmbientFit:
    """Cubic coefficients (4, 3), lowest order first, of E(n_z) per RGB channel.

    air: total irradiance above water; water: total under water (the seabed everywhere at
    its mean radiance); window: under water, from the sky through Snell's window only;
    tir: geometric factor (4,) of the light returned by the surface (beyond the critical
    angle, and the Fresnel part inside the window) per unit seabed radiance; seabed_radiance:
    the mean seabed radiance (3,). The lower hemisphere's factor is exactly pi (1 - n_z) / 2.
    """

    air: np.ndarray
    water: np.ndarray
    window: np.ndarray
    tir: np.ndarray
    seabed_radiance: np.ndarray

    def air_irradiance(self, n_z) -> np.ndarray:
        return _poly(self.air, n_z)

    def water_irradiance(self, n_z) -> np.ndarray:
        return _poly(self.water, n_z)


def _poly(c: np.ndarray, n_z) -> np.ndarray:
    z = np.asarray(n_z, float)[..., None]
    return c[0] + c[1] * z + c[2] * z**2 + c[3] * z**3


def _zenith_angles():
    theta = (np.arange(N_THETA) + 0.5) / N_THETA * np.pi
    return theta, np.pi / N_THETA


def _irradiance(radiance: np.ndarray, theta: np.ndarray, dtheta: float) -> np.ndarray:
    """E(n_z) (len(N_Z), 3) of an azimuthally symmetric radiance (N_THETA, 3) over zenith
    angle theta, integrating the clamped cosine over azimuth numerically."""
    phi = (np.arange(180) + 0.5) / 180 * 2 * np.pi
    out = []
    for nz in N_Z:
        nx = np.sqrt(max(0.0, 1.0 - nz * nz))
        cos = np.maximum(nx * np.sin(theta)[:, None] * np.cos(phi) + nz * np.cos(theta)[:, None], 0.0)
        w = cos.sum(axis=1) * (2 * np.pi / 180) * np.sin(theta) * dtheta
        out.append(w @ radiance)
    return np.array(out)


def _sky_at(sky: Sky, theta: np.ndarray) -> np.ndarray:
    d = np.stack([np.sin(theta), np.zeros_like(theta), np.cos(theta)], -1)
    return without_sun(sky, d)


def _environments(sky: Sky, n: float, l_up: np.ndarray):
    """Radiance (N_THETA, 3) arriving from zenith angle theta, in air and in water."""
    theta, _ = _zenith_angles()
    cos = np.cos(theta)
    up = cos > 0
    mirror = _sky_at(sky, np.pi - theta)
    f_air = fresnel_unpolarised(np.abs(cos), n)[:, None]
    air = np.where(up[:, None], _sky_at(sky, theta), f_air * mirror + (1 - f_air) / n**2 * l_up)
    sin_a = np.clip(n * np.sin(theta), 0.0, 1.0)
    inside = up & (n * np.sin(theta) < 1.0)
    theta_a = np.arcsin(sin_a)
    f_w = fresnel_unpolarised(np.cos(theta_a), n)[:, None]
    from_sky = n**2 * (1 - f_w) * _sky_at(sky, theta_a) + f_w * l_up
    water = np.where(inside[:, None], from_sky, l_up)
    return air, water


def ambient_fit(sky: Sky, n_water: float, seabed_albedo: float, seabed_depth: float = 0.4,
                sigma=(0.0, 0.0, 0.0), passes: int = 4) -> AmbientFit:
    """Fit E(n_z) in air and under water for this sky, water index and seabed (cached: the
    same inputs come back every frame of a run, and the fit takes ~0.1 s)."""
    return _ambient_fit(sky, float(n_water), float(seabed_albedo), float(seabed_depth),
                        tuple(float(v) for v in np.ravel(sigma)), int(passes))


@lru_cache(maxsize=32)
def _ambient_fit(sky: Sky, n_water: float, seabed_albedo: float, seabed_depth: float,
                 sigma: tuple, passes: int) -> AmbientFit:
    theta, dtheta = _zenith_angles()
    sun_down = sky.sun_irradiance * sky.sun_direction[2] * (
        1 - fresnel_unpolarised(sky.sun_direction[2], n_water))
    atten = np.exp(-np.asarray(sigma) * seabed_depth)
    l_up = np.zeros(3)
    for _ in range(passes):
        air, water = _environments(sky, n_water, l_up * atten)
        e_bed = _irradiance(water, theta, dtheta)[-1] * atten + sun_down * atten
        l_up = seabed_albedo * e_bed / np.pi
    e_air, e_water = _irradiance(air, theta, dtheta), _irradiance(water, theta, dtheta)
    _, window = _environments(sky, n_water, np.zeros(3))
    _, unit = _environments(Sky(zenith=(0, 0, 0), horizon=(0, 0, 0), ground=(0, 0, 0),
                                sun_elevation_deg=sky.sun_elevation_deg), n_water, np.ones(3))
    upper = (np.cos(theta) > 0)[:, None]
    tir = _irradiance(np.where(upper, unit, 0.0), theta, dtheta)[:, 0]
    fit = lambda e: np.polynomial.polynomial.polyfit(N_Z, e, 3)  # noqa: E731
    out = AmbientFit(fit(e_air), fit(e_water), fit(_irradiance(window, theta, dtheta)), fit(tir),
                     l_up * atten)
    for a in (out.air, out.water, out.window, out.tir, out.seabed_radiance):
        a.setflags(write=False)  # shared by every caller of the cache
    return out
