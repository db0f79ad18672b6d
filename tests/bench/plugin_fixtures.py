"""Plug-ins named by "module:function" in tests, and a third-party experiment kind."""

from pathlib import Path
from typing import Literal

import numpy as np

from simbench.bench.config import Frozen
from simbench.bench.registry import ExperimentKind
from simbench.io import write_json


def deeper_by_10pct(points_w, rig, *, n_water, surface=None):
    """A biased depth method: every point 10 % deeper below the water than measured."""
    p = np.array(points_w, dtype=float)
    p[..., 2] = np.where(p[..., 2] < 0, 1.1 * p[..., 2], p[..., 2])
    return p


def drops_points(points_w, rig, *, n_water, surface=None):
    """Breaks the contract: returns one point fewer than given."""
    return np.asarray(points_w)[1:]


NOT_CALLABLE = 3


class ToyConfig(Frozen):
    kind: Literal["toy"] = "toy"
    name: str = "toy"
    seed: int = 0
    value: float = 1.0


def run_toy(cfg, out: Path, ctx) -> dict:
    write_json(out / "toy.json", {"value": cfg.value})
    return {"twice": 2 * cfg.value}


TOY = ExperimentKind(config="tests.bench.plugin_fixtures:ToyConfig",
                     runner="tests.bench.plugin_fixtures:run_toy", writes=("toy.json",))
