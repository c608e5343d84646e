"""The benchmark's peers integrate the same closed loop: NumPy RK4 = ours to round-off, RK45
close (saturation switching limits it), on a 20 s ch3.s1 horizon."""

import numpy as np

from standoff.bench import core
from standoff.cli import build_parser


def test_peers_agree_with_ours():
    sc, p = core.ch3_problem()
    sc = sc.model_copy(update={"duration": 20.0})
    p = p | {"n_steps": sc.n_steps}
    poses = core.poses_ring(3, sc)
    ours = core.run_ours(sc, poses)
    np.testing.assert_allclose(core.run_numpy_rk4(p, poses), ours, rtol=0, atol=1e-9)
    ivp, nfev = core.run_solve_ivp(p, poses[:1])
    assert nfev > 0 and np.hypot(*(ivp[0, :2] - ours[0, :2])) < 1e-2


def test_bench_parser():
    args = build_parser().parse_args(["bench", "--json", "--quick"])
    assert args.json and args.quick and callable(args.func)
