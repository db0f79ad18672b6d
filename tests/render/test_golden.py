"""Regression images: tiny renders compared with committed goldens under an RMS tolerance.

Folder names encode scene, seed and size: tests/golden/<scene>_seed_<s>_<W>x<H>/. Run
``pytest tests/render/test_golden.py --regen-golden`` to rewrite them after an intended
change; a failure writes expected, actual and diff PNGs to out/golden_failures/<folder>/.
"""

from pathlib import Path

import numpy as np
import pytest

from simbench.algorithms.camera import StereoRig

from .conftest import need_mitsuba

GOLDEN = Path(__file__).resolve().parents[1] / "golden"
FAILURES = Path(__file__).resolve().parents[2] / "out" / "golden_failures"
RMS_TOLERANCE = 1.5  # 8-bit grey levels
SIZE = (160, 90)


def _scene(name: str, seed: int):
    from simbench.render import FrozenSurface, scene_parts
    from simbench.scenes.layout import benchmark_layout, fig11_layout
    from simbench.wave import Spectrum, WaveField

    if name == "fig11_flat":
        return scene_parts(fig11_layout(seed), texture_px=256), None
    wave = WaveField.from_spectrum(Spectrum.jonswap(0.02, 1.5), 32, seed=seed)
    lay = benchmark_layout([0.11, 0.21, 0.29], [0.45, 0.6, 0.55], np.radians([-15, 0, 15]),
                           seed=seed, top_size=0.1)
    return scene_parts(lay, wave, 0.3, texture_px=256), FrozenSurface(wave, 0.3)


@pytest.mark.parametrize("name, seed", [("fig11_flat", 0), ("benchmark_waves", 1)])
def test_golden_render(name, seed, request):
    need_mitsuba()
    import cv2

    from simbench.render import render_stereo

    parts, surface = _scene(name, seed)
    rig = StereoRig.d435i(0.085, np.radians(25), resolution=SIZE)
    frame = render_stereo(parts, rig, spp=4, seed=seed, surface=surface)
    folder = GOLDEN / f"{name}_seed_{seed}_{SIZE[0]}x{SIZE[1]}"
    for side, img in (("left", frame.left), ("right", frame.right)):
        path = folder / f"{side}.png"
        if request.config.getoption("--regen-golden") or not path.exists():
            folder.mkdir(parents=True, exist_ok=True)
            cv2.imwrite(str(path), img)
            continue
        expected = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        rms = float(np.sqrt(np.mean((expected.astype(float) - img.astype(float)) ** 2)))
        if rms > RMS_TOLERANCE:
            fail = FAILURES / folder.name
            fail.mkdir(parents=True, exist_ok=True)
            cv2.imwrite(str(fail / f"{side}_expected.png"), expected)
            cv2.imwrite(str(fail / f"{side}_actual.png"), img)
            diff = np.clip(128 + 4 * (img.astype(int) - expected.astype(int)), 0, 255)
            cv2.imwrite(str(fail / f"{side}_diff.png"), diff.astype(np.uint8))
        assert rms <= RMS_TOLERANCE, f"{folder.name}/{side}: RMS {rms:.2f} > {RMS_TOLERANCE}"
