"""The registry of heading laws: one line per built-in law, user laws loaded by reference.

A law is named in a scenario by ``[control] heading_law``:

- a registered name (``HEADING_LAWS`` below, or one added with ``register``);
- ``"path/to/file.py:NAME"``: the ``HeadingLaw`` bound to ``NAME`` in that file (relative paths
  from the working directory);
- ``"package.module:NAME"``: the same from an importable module.

Loading a file or module runs its code (it is the user's own law), once per process.
"""

import hashlib
import importlib
import importlib.util
import sys
from functools import cache
from pathlib import Path

import numpy as np

from ..errors import InputError
from . import bang_bang, gvf, heading_rate, l1, lvf, npfg
from .law import OBSERVATION_FIELDS, HeadingLaw, _rows_kernel

#: Built-in heading laws by name. Adding a law: its module defines ``LAW``; one line here.
HEADING_LAWS = {law.name: law for law in (
    heading_rate.LAW,        # (3.8)
    bang_bang.BANG_BANG,     # (4.4)
    bang_bang.SMOOTHED,      # (4.14)
    npfg.LAW,                # PX4 NPFG loiter (Stastny & Siegwart 2019)
    l1.LAW,                  # ArduPilot L1 loiter (AP_L1_Control::update_loiter)
    lvf.LAW,                 # Frew, Lawrence & Morris 2008
    gvf.LAW,                 # Paparazzi gvf_control_2D
)}


class LawError(InputError):
    """A heading law cannot be loaded or does not fit the interface; one line."""


def register(law):
    """Add a ``HeadingLaw`` under ``law.name`` (a user's, from outside the package)."""
    if not isinstance(law, HeadingLaw):
        raise LawError(f"register: {law!r} is not a HeadingLaw")
    if law.name in HEADING_LAWS and HEADING_LAWS[law.name] is not law:
        raise LawError(f"register: a law named '{law.name}' is already registered")
    HEADING_LAWS[law.name] = law


def _import_file(path):
    """The module at ``path``, imported once under a name derived from its absolute path."""
    path = path.resolve()
    name = "standoff_user_law_" + hashlib.sha1(str(path).encode()).hexdigest()[:12]
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


@cache
def heading_law(spec):
    """The ``HeadingLaw`` named by ``spec`` (module docstring); raises ``LawError``."""
    if spec in HEADING_LAWS:
        return HEADING_LAWS[spec]
    target, sep, attr = spec.rpartition(":")
    if not sep or not target or not attr:
        raise LawError(f"'{spec}' is not a registered law ({', '.join(sorted(HEADING_LAWS))}) "
                       "nor 'path/to/file.py:NAME' or 'module:NAME'")
    try:
        if target.endswith(".py"):
            if not Path(target).is_file():
                raise LawError(f"'{spec}': no such file {target}")
            module = _import_file(Path(target))
        else:
            module = importlib.import_module(target)
    except LawError:
        raise
    except Exception as err:   # the user's code: any failure is the user's to fix
        raise LawError(f"'{spec}': importing {target} failed: {type(err).__name__}: {err}") from None
    law = getattr(module, attr, None)
    if law is None:
        raise LawError(f"'{spec}': {target} defines no '{attr}'")
    if not isinstance(law, HeadingLaw):
        raise LawError(f"'{spec}': {attr} is a {type(law).__name__}, not a standoff HeadingLaw")
    _check_callable(spec, law)
    return law


def _check_callable(spec, law):
    """Call the law once on a plain observation: its command must take (Observation, prm) and
    return one float."""
    obs = np.ones((1, len(OBSERVATION_FIELDS)))
    out = np.empty(1)
    try:
        _rows_kernel()(law.command, obs, law.params().row(), out)
    except Exception as err:
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise LawError(f"'{spec}': {law.name}.command does not fit the interface "
                       f"(command(obs: Observation, prm: float64[::1]) -> float64, compiled with "
                       f"COMMAND_SIGNATURE): {first}") from None
