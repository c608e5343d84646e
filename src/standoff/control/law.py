"""The heading-law interface: what a guidance law declares so that the engine can fly it.

A heading law is a small pure compiled function of one ``Observation`` and the law's own
parameter row, returning the commanded heading rate u [rad/s] *before* the input constraints
(2.2), which the engine applies, the same for every law:

    @nb.njit(COMMAND_SIGNATURE)
    def command(obs, prm):                 # obs: Observation, prm: float64[::1]
        k = prm[0]                         # the law's parameters, in its params model's order
        ...
        return u

    LAW = HeadingLaw(name="my_law", command=command, params=MyParams,
                     equation="Author 2024, eq. 7", description="...")

``params`` is a pydantic model (``LawParams``: frozen, unknown keys rejected) whose fields are
floats with defaults; it is the law's TOML table ``[control.laws.<name>]``, and its field order is
the order of ``prm``. Every law flies the orbit counter-clockwise (the thesis's direction); the
engine mirrors the observation and the command for ``control.direction = "cw"``.

How the engine calls a law. A ``HeadingLaw`` passed to a compiled function is a value of the Numba
type ``HeadingLawType(key)``, its key the law's name and a hash of its module's source;
``call_command(law, obs, prm)`` resolves at compile time to a direct call of that law's
``command``, which the compiler inlines. The engine is therefore compiled once per law and cached
on disk under that key (a changed law file is a new key): a user's law from outside the package
runs at the cost of a built-in one, after one compilation on its first run. The built-in laws'
commands take no signature in their decorators, so that each compiles on its first call from
Python (``evaluate``) or ``HeadingLaw.compile`` (``standoff fly``, a JSBSim flight), not at
import: with a cold cache, import compiled all seven, ~20 s of a first run.
"""

import functools
import hashlib
import inspect
from collections import namedtuple
from dataclasses import dataclass
from typing import Annotated

import numba as nb
import numpy as np
from numba import types
from numba.extending import NativeValue, models, overload, register_model, typeof_impl, unbox
from pydantic import BaseModel, ConfigDict, Field

#: Parameter types of law models: strict (no "20" or true taken as a number), finite.
Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
PositiveReal = Annotated[float, Field(strict=True, gt=0, allow_inf_nan=False)]
NonNegativeReal = Annotated[float, Field(strict=True, ge=0, allow_inf_nan=False)]

#: What a heading law sees at one evaluation (every field float64, SI units).
Observation = namedtuple("Observation", [
    "x_r",               # measured relative position x_r = x_uav - x_target [m]
    "y_r",               # measured relative position y_r [m]
    "heading",           # heading psi [rad], integrated, not wrapped (wrap_to_pi where needed)
    "cos_heading",       # cos psi [-]
    "sin_heading",       # sin psi [-]
    "airspeed",          # airspeed v of this evaluation [m/s] (the airspeed law's command)
    "velocity_x",        # moving-target velocity the law may use T_x (estimate or assumed) [m/s]
    "velocity_y",        # T_y [m/s]; T = target velocity - wind (§2.2)
    "time",              # t [s]
    "standoff_radius",   # r_d [m]
    "max_heading_rate",  # w_max [rad/s] of (2.2)
    "threat_radius",     # r_t [m] of chapter 4; 0: no threat zone
])
OBSERVATION_FIELDS = Observation._fields
ObservationType = types.NamedUniTuple(types.float64, len(OBSERVATION_FIELDS), Observation)
#: Signature of every heading law's ``command(obs, prm) -> u [rad/s]``.
COMMAND_SIGNATURE = types.float64(ObservationType, types.float64[::1])
#: First-class function type through which the engine calls a law.
COMMAND_TYPE = types.FunctionType(COMMAND_SIGNATURE)


class LawParams(BaseModel):
    """Base of a law's parameter model: frozen, unknown keys rejected, float fields."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    def row(self):
        """The compiled parameter row ``prm`` (K,), in field order (K >= 1: a law without
        parameters gets one unused 0)."""
        values = [float(getattr(self, f)) for f in type(self).model_fields]
        return np.array(values or [0.0])


class NoParams(LawParams):
    """A law without parameters."""


@dataclass(frozen=True)
class HeadingLaw:
    """A registered heading-rate law.

    name : registry key and TOML table name ``[control.laws.<name>]``.
    command : ``@nb.njit`` function ``(Observation, prm) -> u`` [rad/s] (``COMMAND_SIGNATURE``).
    params : its ``LawParams`` model (defaults = the source's defaults).
    equation : where it comes from, e.g. "(3.8)" or "Stastny 2019, eq. 12".
    description : one line.
    orbit : True for an orbit law: started on r_d with the orbit's course, it stays on it (the
        conformance test checks it).
    """

    name: str
    command: object
    params: type = NoParams
    equation: str = ""
    description: str = ""
    orbit: bool = True

    def __post_init__(self):
        if not (isinstance(self.params, type) and issubclass(self.params, LawParams)):
            raise TypeError(f"law {self.name!r}: params must be a LawParams subclass")
        if not isinstance(self.command, nb.core.registry.CPUDispatcher):
            raise TypeError(f"law {self.name!r}: command must be an @numba.njit function "
                            "of COMMAND_SIGNATURE")
        _LAWS_BY_KEY[self.key] = self

    @functools.cached_property
    def key(self):
        """Identity of the law for the compiler: its name and a hash of its module's source, read
        once (the Numba type of every call of a kernel with the law)."""
        try:
            source = inspect.getsource(inspect.getmodule(self.command.py_func))
        except (OSError, TypeError):
            source = self.command.py_func.__code__.co_code.hex()
        return f"{self.name}-{hashlib.sha1(source.encode()).hexdigest()[:12]}"

    def compile(self):
        """Compile ``command`` for ``COMMAND_SIGNATURE`` now, or load it from the cache. Its
        first call from Python would do it then, seconds on a cold cache: a loop with a clock
        (``standoff fly`` before GUIDED, a timed JSBSim flight) calls this before it starts."""
        self.command.get_compile_result(COMMAND_SIGNATURE)   # no-op if compiled (a signature given)

    def evaluate(self, prm=None, **observation):
        """u [rad/s] for arrays of observation fields (broadcast), with ``prm`` the parameter
        row (default: the params model's defaults). The same compiled ``command`` the engine
        calls, over a loop: this law's ufunc twin."""
        prm = self.params().row() if prm is None else np.ascontiguousarray(prm, dtype=float)
        missing = set(OBSERVATION_FIELDS) - set(observation)
        if missing:
            raise TypeError(f"evaluate() needs every Observation field; missing {sorted(missing)}")
        arrays = np.broadcast_arrays(*(np.asarray(observation[f], dtype=float)
                                       for f in OBSERVATION_FIELDS))
        shape = arrays[0].shape
        obs = np.ascontiguousarray(np.stack([a.ravel() for a in arrays], axis=1))
        out = np.empty(obs.shape[0])
        _rows_kernel()(self.command, obs, prm, out)
        return out.reshape(shape)


def _evaluate_rows(command, obs, prm, out):
    """out[i] = command(Observation(*obs[i]), prm): one call per row."""
    for i in range(obs.shape[0]):
        o = obs[i]
        out[i] = command(Observation(o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7], o[8], o[9],
                                     o[10], o[11]), prm)


@functools.cache
def _rows_kernel():
    """``_evaluate_rows`` compiled for any law (COMMAND_TYPE), on first use: loading it at
    import would cost every command ~0.1 s."""
    return nb.njit(types.void(COMMAND_TYPE, types.float64[:, ::1], types.float64[::1],
                              types.float64[::1]), cache=True, error_model="numpy")(_evaluate_rows)


# --- the law as a compile-time value of the engine -------------------------------------------
_LAWS_BY_KEY = {}


class HeadingLawType(types.Type):
    """Numba type of a ``HeadingLaw``: one per law key, so that each law gets its own (cached)
    compilation of the engine with its command inlined."""

    def __init__(self, key):
        self.law_key = key
        super().__init__(name=f"HeadingLaw({key})")


def register_compile_time_value(value_class, type_class, type_of):
    """Make every ``value_class`` instance a compile-time value in compiled code: its Numba type
    is ``type_of(value)`` (a ``type_class``), which carries all of it (no run-time data), so a
    function compiles once per distinct type."""
    typeof_impl.register(value_class)(lambda value, context: type_of(value))
    register_model(type_class)(models.OpaqueModel)
    unbox(type_class)(lambda typ, obj, c: NativeValue(c.context.get_dummy_value()))


register_compile_time_value(HeadingLaw, HeadingLawType, lambda law: HeadingLawType(law.key))


def call_command(law, obs, prm):
    """``law.command(obs, prm)`` inside compiled code, resolved at compile time."""
    return law.command(obs, prm)


@overload(call_command, inline="always",
          jit_options={"cache": True, "_nrt": False, "error_model": "numpy"})
def _call_command(law, obs, prm):
    # the same Python function compiled for inlining into the engine (Numba IR inlining: no call,
    # no argument passing per evaluation)
    command = nb.njit(inline="always")(_LAWS_BY_KEY[law.law_key].command.py_func)

    def impl(law, obs, prm):
        return command(obs, prm)
    return impl
