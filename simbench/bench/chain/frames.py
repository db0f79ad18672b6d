"""One rendered frame for the chain, and the benchmark tops in it.

``render_frame`` is the one "render a frame" sequence every experiment uses: the sea at time
t -> the truth's height field -> the Mitsuba stereo pair with its per-pixel truth.
``top_masks`` finds each obstacle's flat top in the truth; ``top_medians`` takes the
paper's sample (the median depth over a top's matched interior pixels) per method.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from simbench.algorithms.camera import StereoRig
from simbench.render import StereoFrame, render_stereo, scene_parts
from simbench.render.parts import TRUTH_GRID_M, truth_surface
from simbench.scenes.layout import Layout
from simbench.wave import Spectrum, WaveField

WAVE_COMPONENTS = 64
"""Sum-of-sines components of the experiments' JONSWAP seas."""
TOP_TOLERANCE_M = 1e-3
"""A truth pixel is on an obstacle's top if its true z is within this of the top (m)."""
TOP_ERODE_PX_AT_848 = 2
"""The top's mask is eroded to its interior, away from the edges where the matcher mixes top
and seabed: by this many pixels at the D435i's 848 px width, scaled with the image width
(the same angular margin at every resolution; 1 px at 424, none at 212)."""
MIN_TOP_PIXELS = 10
"""A top with fewer matched interior pixels gives no sample."""


def jonswap_sea(hs_m: float, tp_s: float, seed) -> WaveField | None:
    """The seeded JONSWAP wave field of Hs (m) and Tp (s); None for calm water (Hs = 0)."""
    if hs_m <= 0:
        return None
    return WaveField.from_spectrum(Spectrum.jonswap(hs_m, tp_s), WAVE_COMPONENTS, seed=seed)


def render_frame(layout: Layout, rig: StereoRig, wave: WaveField | None, t_s: float, spp: int,
                 seed: int, scenes=None) -> StereoFrame:
    """The stereo pair and truth of ``layout`` seen by ``rig`` (pose in W) at time t_s (s),
    through the sea ``wave`` (None: calm); the truth's apparent depths use the same sea.
    scenes: a ``render.SceneCache`` a run's frames share (None: each loads its own scene)."""
    surface = None if wave is None else truth_surface(wave, t_s, layout.extent, TRUTH_GRID_M)
    return render_stereo(scene_parts(layout, wave, t_s, view=rig), rig, spp, seed=seed,
                         surface=surface, scenes=scenes)


def top_masks(truth, layout: Layout) -> dict[int, np.ndarray]:
    """{obstacle id: (H, W) bool interior of its flat top} from the frame's truth."""
    erode = round(TOP_ERODE_PX_AT_848 * truth.object_ids.shape[1] / 848)
    out = {}
    for ob in layout.obstacles:
        top = (truth.object_ids == ob.obj_id) & (np.abs(truth.true_points[..., 2] - ob.top_z)
                                                 < TOP_TOLERANCE_M)
        out[ob.obj_id] = ndimage.binary_erosion(top, iterations=erode) if erode else top
    return out


def top_medians(depth: dict[str, np.ndarray], matched: np.ndarray,
                tops: dict[int, np.ndarray]) -> tuple[dict[str, dict[int, float]], dict[int, int]]:
    """({method: {id: median depth (m) over the top's matched pixels}}, {id: pixel count});
    NaN for a top with fewer than MIN_TOP_PIXELS matched pixels."""
    pixels = {k: int((t & matched).sum()) for k, t in tops.items()}
    out = {m: {k: float(np.median(d[t & matched])) if pixels[k] >= MIN_TOP_PIXELS else np.nan
               for k, t in tops.items()} for m, d in depth.items()}
    return out, pixels
