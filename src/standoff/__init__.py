"""standoff: guidance and control of fixed-wing UAVs under input constraints.

Layers, data flowing one way (a lower layer never imports a higher one)::

    models -> estimators -> guidance -> control -> simulation -> scenarios -> report / cli

See docs/conventions.md for array shapes, units and frames.
"""

__version__ = "0.1.0"
