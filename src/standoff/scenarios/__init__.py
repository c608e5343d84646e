"""Scenarios layer: the thesis's scenarios as TOML data, validation, registry, claims."""

from . import seeking  # noqa: E402,F401  registers the scenario kind "seeking" (chapter 6)
