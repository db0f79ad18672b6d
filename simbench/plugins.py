"""One registry type for everything a config can name by a word (docs/DESIGN.md, "Plug-in
contracts"): stages, output formats, presets, layouts.

A ``Registry`` maps a name to an object. Its built-ins are given where it is defined (the
package's own, as ``"module:attr"`` import paths or objects); its entry-point group adds
names from any installed distribution, loaded lazily on first use. A plug-in adds a name;
to replace a built-in it must say so, by naming its entry point ``override.<name>`` (an
entry point that reuses a built-in's name is refused: two meanings for one word is a bug,
not a choice). Every error is one line naming the config field and what is available.

This module sits below every layer (standard library only), so the scenes and the bench
register their things the same way.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from functools import lru_cache, reduce
from importlib import metadata
from typing import Any, Generic, Mapping, TypeVar

from simbench.errors import ConfigError

T = TypeVar("T")

OVERRIDE = "override."
"""Prefix of an entry point that replaces a built-in of the same name."""


def load_object(target: str, what: str = "target"):
    """The object named by ``"package.module:attr"``; ConfigError if it cannot be loaded."""
    module, sep, attr = target.partition(":")
    if not (module and sep and attr):
        raise ConfigError(f"{what}: must look like 'package.module:function', got {target!r}")
    try:
        return reduce(getattr, attr.split("."), importlib.import_module(module))
    except (ImportError, AttributeError) as err:
        raise ConfigError(f"{what}: {target!r} cannot be loaded: {err}") from None


@lru_cache(maxsize=None)
def registered(group: str) -> dict[str, str]:
    """``{name: "module:attr"}`` of an entry-point group, sorted by name."""
    return {ep.name: ep.value for ep in sorted(metadata.entry_points(group=group),
                                               key=lambda ep: ep.name)}


@dataclass(frozen=True, eq=False)
class Registry(Generic[T]):
    """Names -> objects of one kind.

    field: the config field that names them (in messages); group: the entry-point group;
    contract: what an entry must be (in messages); builtins: {name: object or "module:attr"}.
    """

    field: str
    group: str
    contract: str
    builtins: Mapping[str, Any] = field(default_factory=dict)

    def targets(self) -> dict[str, Any]:
        """{name: object or "module:attr"}: the built-ins, then the group's entry points (new
        names, and ``override.<name>`` replacing a built-in); ConfigError for an entry point
        that reuses a built-in's name without saying ``override.``."""
        out = dict(self.builtins)
        for name, target in registered(self.group).items():
            if name.startswith(OVERRIDE):
                base = name[len(OVERRIDE):]
                if base not in self.builtins:
                    raise ConfigError(f"{self.group}: entry point {name!r} overrides nothing; "
                                      f"built-ins: {', '.join(self.builtins) or 'none'}")
                out[base] = target
            elif name in self.builtins:
                raise ConfigError(f"{self.group}: entry point {name!r} reuses a built-in's name; "
                                  f"name it {OVERRIDE + name!r} to replace the built-in")
            else:
                out[name] = target
        return out

    def names(self) -> tuple[str, ...]:
        return tuple(self.targets())

    def available(self) -> str:
        return "available: " + (", ".join(self.targets()) or "none")

    def __contains__(self, name: str) -> bool:
        return name in self.targets()

    def get(self, name: str) -> T:
        """The object behind ``name``; ConfigError (one line, naming the field) otherwise."""
        targets = self.targets()
        if name not in targets:
            raise ConfigError(f"{self.field}: unknown name {name!r}; {self.available()}")
        obj = targets[name]
        return load_object(obj, self.field) if isinstance(obj, str) else obj
