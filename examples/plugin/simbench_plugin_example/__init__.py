"""Example simbench plug-ins (see examples/plugin/README.md)."""
