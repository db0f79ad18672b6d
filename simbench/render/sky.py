"""An analytic sky (zenith-to-horizon gradient, dark ground, a sun disc) as an equirectangular
environment map for Mitsuba, in linear RGB radiance (arbitrary but consistent units).

Both integrators see the same sky: Mitsuba's ``envmap`` emitter built from this bitmap.
The sun is a disc of ``sun_radius_deg`` (default 1.5 deg, larger than the real 0.27 deg so
the map resolves it and glints on waves have a visible size).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# World (z up) from Mitsuba's envmap frame (y up): local x -> x, y -> z, z -> -y.
ENVMAP_TO_WORLD = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0],
                            [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Sky:
    """Sky radiance model. Colours are linear RGB; angles in degrees in W (z up, x forward).

    sun_elevation_deg / sun_azimuth_deg: sun position (azimuth from +x towards +y);
    sun_radiance: radiance of the disc; zenith, horizon, ground: sky colours.
    """

    sun_elevation_deg: float = 45.0
    sun_azimuth_deg: float = 30.0
    sun_radius_deg: float = 1.5
    sun_radiance: tuple[float, float, float] = (2800.0, 2700.0, 2500.0)
    zenith: tuple[float, float, float] = (0.35, 0.55, 0.95)
    horizon: tuple[float, float, float] = (0.95, 0.95, 1.0)
    ground: tuple[float, float, float] = (0.15, 0.14, 0.12)

    def __post_init__(self) -> None:
        if not 0.0 < self.sun_elevation_deg <= 90.0:
            raise ValueError(f"sun_elevation_deg must be in (0, 90] deg, got {self.sun_elevation_deg}")
        if not 0.1 <= self.sun_radius_deg <= 10.0:
            raise ValueError(f"sun_radius_deg must be in [0.1, 10] deg, got {self.sun_radius_deg}")

    @property
    def sun_direction(self) -> np.ndarray:
        """Unit vector towards the sun in W."""
        el, az = np.radians(self.sun_elevation_deg), np.radians(self.sun_azimuth_deg)
        return np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])

    def radiance(self, directions: np.ndarray) -> np.ndarray:
        """Radiance (..., 3) arriving from unit ``directions`` (..., 3) in W."""
        d = np.asarray(directions, float)
        out = without_sun(self, d)
        sun = (d @ self.sun_direction) >= np.cos(np.radians(self.sun_radius_deg))
        return np.where(sun[..., None], np.array(self.sun_radiance), out)

    def bitmap(self, width: int = 1024) -> np.ndarray:
        """Equirectangular map (width/2, width, 3) float32 in Mitsuba's envmap layout; use it
        with ``ENVMAP_TO_WORLD`` as the emitter's to_world."""
        h = width // 2
        theta = (np.arange(h) + 0.5) / h * np.pi
        phi = (np.arange(width) + 0.5) / width * 2.0 * np.pi
        th, ph = np.meshgrid(theta, phi, indexing="ij")
        return self._supersampled(th, ph, width).astype(np.float32)

    def _supersampled(self, th, ph, width) -> np.ndarray:
        """Average 4x4 sub-texel samples so the sun disc's edge is anti-aliased."""
        acc = np.zeros(th.shape + (3,))
        step = np.pi / (width // 2)
        for a in (np.arange(4) + 0.5) / 4 - 0.5:
            for b in (np.arange(4) + 0.5) / 4 - 0.5:
                t2, p2 = th + a * step, ph + 2 * b * step
                d = np.stack([np.sin(t2) * np.sin(p2), np.sin(t2) * np.cos(p2), np.cos(t2)], -1)
                acc += self.radiance(d)
        return acc / 16.0

    @property
    def sun_irradiance(self) -> np.ndarray:
        """Irradiance of the sun disc on a plane facing it (RGB)."""
        solid = 2.0 * np.pi * (1.0 - np.cos(np.radians(self.sun_radius_deg)))
        return np.asarray(self.sun_radiance) * solid

    def ambient_irradiance(self, n_water: float | None = None, samples: int = 256) -> np.ndarray:
        """Sky irradiance without the sun on an upward-facing plane (RGB): in air, or under
        flat water of index ``n_water`` (Fresnel-transmitted, by conservation of etendue)."""
        theta = (np.arange(samples) + 0.5) / samples * (np.pi / 2)
        phi = (np.arange(2 * samples) + 0.5) / (2 * samples) * 2 * np.pi
        th, ph = np.meshgrid(theta, phi, indexing="ij")
        d = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1)
        weight = np.cos(th) * np.sin(th) * (np.pi / 2 / samples) * (2 * np.pi / (2 * samples))
        if n_water is not None:
            weight = weight * (1.0 - fresnel_unpolarised(np.cos(th), n_water))
        return np.tensordot(weight, without_sun(self, d), axes=([0, 1], [0, 1]))


def without_sun(sky: Sky, d: np.ndarray) -> np.ndarray:
    """Sky radiance with the sun disc replaced by the surrounding sky."""
    up = d[..., 2:3]
    t = np.clip(1.0 - up, 0.0, 1.0) ** 3
    return np.where(up >= 0.0, (1.0 - t) * np.array(sky.zenith) + t * np.array(sky.horizon),
                    np.array(sky.ground))


def fresnel_unpolarised(cos_i: np.ndarray, n: float) -> np.ndarray:
    """Fresnel reflectance from air into a medium of index n (unpolarised)."""
    cos_i = np.clip(np.asarray(cos_i, float), 0.0, 1.0)
    sin_t = np.sqrt(1.0 - cos_i**2) / n
    cos_t = np.sqrt(1.0 - sin_t**2)
    rs = (cos_i - n * cos_t) / (cos_i + n * cos_t)
    rp = (n * cos_i - cos_t) / (n * cos_i + cos_t)
    return 0.5 * (rs**2 + rp**2)
