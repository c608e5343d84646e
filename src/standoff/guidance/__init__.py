"""guidance layer."""
