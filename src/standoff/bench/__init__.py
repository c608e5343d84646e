"""Benchmarks of the compiled simulator against two peers on the same ch.3 closed loop."""
