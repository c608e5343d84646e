"""Which optional parts of the closed loop a batch uses, as a compile-time value of the engine.

A tracking batch that flies without an observer, noise, faults, sensors or a varying world
should not pay for them at every RK4 stage. The engine takes a ``Features`` value (the names of
the parts some run of the batch uses); inside compiled code ``on(features, "observer")`` is a
constant, so the compiler removes every branch of a part no run uses. The engine is compiled
(and cached) once per set of parts, as it is once per law (``control.law.HeadingLawType``).
Each run still tests its own parameters inside a part that is on: a batch may mix runs with
and without it.
"""

from numba import types
from numba.extending import overload

from ..control.law import register_compile_time_value


class Features:
    """The optional parts a batch uses: a frozen set of names (see each kernel's list)."""

    __slots__ = ("names",)

    def __init__(self, names):
        self.names = frozenset(names)

    def __repr__(self):
        return f"Features({sorted(self.names)})"


class FeaturesType(types.Type):
    """Numba type of a ``Features`` value: one per set of names (its compilation key)."""

    def __init__(self, names):
        self.names = frozenset(names)
        super().__init__(name=f"Features({','.join(sorted(self.names))})")


register_compile_time_value(Features, FeaturesType, lambda value: FeaturesType(value.names))


def on(features, name):
    """True when the part ``name`` is used by the batch (a compile-time constant when compiled)."""
    return name in features.names


@overload(on, inline="always")
def _on(features, name):
    if not isinstance(name, types.StringLiteral):
        return None
    value = name.literal_value in features.names

    def impl(features, name):
        return value
    return impl
