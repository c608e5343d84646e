"""Simulation layer: fixed-step RK4 closed loops, batched over a leading run axis."""
