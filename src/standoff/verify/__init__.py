"""Verification campaigns (``standoff verify``) and the report's Verification section.

Kept import-light: ``standoff.cli`` imports ``verify.cli`` to build its parser on every command.
The report section is registered by importing ``standoff.verify.report`` (done lazily by
``verify.cli.add_parser`` when ``standoff reproduce`` runs).
"""
