"""The output formats of ``simbench generate`` (a leaf module: the config validates format
names against it without importing the writers)."""

from __future__ import annotations

from dataclasses import dataclass

from simbench.plugins import Registry


@dataclass(frozen=True)
class OutputFormat:
    """An output of ``simbench generate`` beside the EuRoC folder. writer:
    ``"module:function"``, ``writer(dataset, out) -> out``, called on the complete dataset;
    suffix: ``out`` is the dataset's sibling ``<dataset><suffix>``; what: its name in
    messages; needs: ``"module"`` (must import) or ``"module:function"`` (called, raises
    ConfigError) for each dependency, checked before any work starts; extra: the pip extra."""

    writer: str
    suffix: str
    what: str
    needs: tuple[str, ...]
    extra: str = "camera"


FORMATS = {"euroc": None,
           "rosbag2": OutputFormat("simbench.bench.datasets.rosbag2:write_rosbag2", ".rosbag2",
                                   "ROS 2 bag (MCAP)", ("rosbags.rosbag2", "rosbags.typesys")),
           "realsense": OutputFormat("simbench.bench.datasets.realsense:write_realsense", ".db3",
                                     "RealSense recording (rosbag2 sqlite)",
                                     ("simbench.bench.datasets.realsense:load_pyrealsense2",))}
"""Output formats of ``simbench generate``: the EuRoC layout always ("euroc": nothing more);
each other format an OutputFormat (rosbag2: ``<out>.rosbag2/``, realsense: ``<out>.db3``)."""


FORMAT = Registry("format", "simbench.output_formats",
                  "an OutputFormat (simbench.bench.datasets.formats)", FORMATS)
"""Every output format ``simbench generate`` can write: FORMATS and any a package registers in
the entry-point group ``simbench.output_formats`` (``name = "module:AN_OUTPUT_FORMAT"``)."""


def output_path(name: str, dataset):
    """Where format ``name`` puts the dataset at ``dataset``: its sibling
    ``<dataset><suffix>`` (the dataset's own folder is hash-verified and holds only what its
    manifest lists); None for "euroc" (the dataset is all)."""
    from pathlib import Path

    fmt = FORMAT.get(name)
    if fmt is None:
        return None
    dataset = Path(dataset)
    return dataset.with_name(dataset.name + fmt.suffix)
