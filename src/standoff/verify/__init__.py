"""Verification campaigns (``standoff verify``) and the report's Verification section."""

from . import report  # noqa: F401  (registers the report section)
