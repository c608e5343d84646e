"""Scenarios layer: the thesis's scenarios as TOML data, validation, registry, claims."""
