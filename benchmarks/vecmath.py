"""Throughput and accuracy of sin, cos, sincos and atan2: libm, the poly_* kernels, NumPy, SVML.

    .venv/bin/python benchmarks/vecmath.py [--repeats 7] [--svml-lib PATH] [--quick]

Prints one JSON object. Times are ns per element (median over ``--repeats``) for two shapes:
``"1e6"``, one pass over blocks of 10**6 elements, and ``"8"``, 125 000 passes over 8 elements
(the engine's 8 lanes; the lane count is a compile-time constant in those loops). Every pass
advances the first input by 2**-10 (a heading being integrated: libm's branches see new
arguments) and adds the results into the output blocks (so that no pass can be skipped).
Rows:

- ``libm_loop``: a Numba loop calling math.sin etc. (libm calls; the loop stays scalar unless
  this interpreter's Numba has SVML operational, see ``svml_state``);
- ``poly_loop``: the same loop calling standoff.numerics.poly_* (vectorized by LLVM);
- ``numpy``: np.sin / np.cos / np.arctan2 writing the output blocks (``"8"``: ufunc calls
  per pass);
- ``svml_<variant><width>``: Intel SVML's vector functions called from the same loop written
  in LLVM IR and JIT-compiled with llvmlite, 4 or 8 lanes a call: ``ha`` (``__svml_sin4_ha``
  ..., high accuracy: what Numba with SVML calls without fastmath) and ``la`` (the unsuffixed
  default, its choice with fastmath). Needs libsvml.so (pip package intel-cmplr-lib-rt):
  ``--svml-lib`` or sys.prefix/lib; the rows are left out without it.

``accuracy`` gives, per implementation, the max error in ulp against 80-bit long double and the
max distance in ulps from libm, on the samples of ``_samples`` (measures of tests/test_vecmath.py).
"""

import argparse
import ctypes
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numba as nb
import numpy as np
from llvmlite import binding as llvm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from test_vecmath import LD, ulp_distance, ulp_error  # noqa: E402

from standoff.numerics import poly_atan2, poly_cos, poly_sin, poly_sincos  # noqa: E402

BIG, LANES, LANE_PASSES = 1_000_000, 8, 125_000
STEP = 2.0**-10          # each pass advances the first input (a heading) by this [rad]


# --- Numba loops over one buffer [a | b | c] of three blocks of n ---------------------------
# One buffer, not separate arrays: with a compile-time block length (the lanes) the accesses'
# distance is a constant and LLVM needs no runtime alias check. With separate arrays it would,
# and below a trip count of 16 LLVM does not emit one: an 8-lane loop over two arrays stays
# scalar ("loop not vectorized: runtime pointer checks needed"). The results are added to
# their block, not stored: stores overwritten by the next pass would let LLVM compute only
# the last pass.

def _unary_loop(f, lanes):
    @nb.njit
    def run(buf, step, passes):                   # b += f(a)
        n = lanes if lanes else buf.size // 3
        for _ in range(passes):
            for i in range(n):
                buf[i] += step
                buf[n + i] += f(buf[i])
    return run


def _pair_loop(f, lanes):
    @nb.njit
    def run(buf, step, passes):                   # (b, c) += f(a)
        n = lanes if lanes else buf.size // 3
        for _ in range(passes):
            for i in range(n):
                buf[i] += step
                s, c = f(buf[i])
                buf[n + i] += s
                buf[2 * n + i] += c
    return run


def _binary_loop(f, lanes):
    @nb.njit
    def run(buf, step, passes):                   # c += f(a, b)
        n = lanes if lanes else buf.size // 3
        for _ in range(passes):
            for i in range(n):
                buf[i] += step
                buf[2 * n + i] += f(buf[i], buf[n + i])
    return run


@nb.njit
def _libm_sincos(x):
    return math.sin(x), math.cos(x)


KERNELS = {       # name: (loop factory, libm kernel, poly kernel, numpy functions, outputs)
    "sin": (_unary_loop, math.sin, poly_sin, (np.sin,), 1),
    "cos": (_unary_loop, math.cos, poly_cos, (np.cos,), 1),
    "sincos": (_pair_loop, _libm_sincos, poly_sincos, (np.sin, np.cos), 2),
    "atan2": (_binary_loop, math.atan2, poly_atan2, (np.arctan2,), 1),
}


def _blocks(name, buf):
    """(inputs, outputs) of a kernel as views of buf's blocks."""
    a, b, c = np.split(buf, 3)
    return ([a, b], [c]) if name == "atan2" else ([a], [b, c][:KERNELS[name][4]])


def _buffer(name, n, rng):
    """Headings uniform in [-50, 50] rad, or (y, x) standard normal; outputs zero."""
    buf = np.zeros(3 * n)
    if name == "atan2":
        buf[:2 * n] = rng.standard_normal(2 * n)
    else:
        buf[:n] = rng.uniform(-50.0, 50.0, n)
    return buf


def _median_ns(call, elements, repeats):
    call()                                                          # warm-up / compile
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    return 1e9 * statistics.median(times) / elements


def _numpy_run(name):
    funcs = KERNELS[name][3]

    def run(buf, step, passes):
        ins, outs = _blocks(name, buf)
        for _ in range(passes):
            np.add(ins[0], step, out=ins[0])
            for f, out in zip(funcs, outs):
                f(*ins, out=out)
    return run


# --- SVML through llvmlite -----------------------------------------------------------------

_SVML_IR = """
{declares}
define void @run(ptr %buf, double %step, i64 %passes, i64 %n) {{
entry:
  %s0 = insertelement <{w} x double> poison, double %step, i64 0
  %vstep = shufflevector <{w} x double> %s0, <{w} x double> poison, <{w} x i32> zeroinitializer
  %b = getelementptr double, ptr %buf, i64 %n
  %n2 = shl i64 %n, 1
  %c = getelementptr double, ptr %buf, i64 %n2
  br label %outer
outer:
  %r = phi i64 [0, %entry], [%r1, %latch]
  br label %inner
inner:
  %i = phi i64 [0, %outer], [%i1, %inner]
  %pa = getelementptr double, ptr %buf, i64 %i
  %pb = getelementptr double, ptr %b, i64 %i
  %pc = getelementptr double, ptr %c, i64 %i
  %va0 = load <{w} x double>, ptr %pa, align 8
  %va = fadd <{w} x double> %va0, %vstep
  store <{w} x double> %va, ptr %pa, align 8
  %vb = load <{w} x double>, ptr %pb, align 8
{body}
  %i1 = add i64 %i, {w}
  %more = icmp slt i64 %i1, %n
  br i1 %more, label %inner, label %latch
latch:
  %r1 = add i64 %r, 1
  %again = icmp slt i64 %r1, %passes
  br i1 %again, label %outer, label %exit
exit:
  ret void
}}
"""

# name: the SVML functions called, their arguments and the block each result goes to
_SVML_CALLS = {"sin": [("sin", "%va", "%pb")], "cos": [("cos", "%va", "%pb")],
               "sincos": [("sin", "%va", "%pb"), ("cos", "%va", "%pc")],
               "atan2": [("atan2", "%va, %vb", "%pc")]}


def _svml_ir(name, variant, w):
    """LLVM IR of ``run(buf, step, passes, n)``: the buffer loop of ``_unary_loop`` etc. with
    w lanes per call of __svml_<f><w>[_<variant>]."""
    v = f"<{w} x double>"
    suffix = "" if variant == "la" else "_" + variant
    declares, body = [], []
    for tag, (base, args, dest) in enumerate(_SVML_CALLS[name]):
        fn = f"__svml_{base}{w}{suffix}"
        typed = ", ".join(f"{v} {a.strip()}" for a in args.split(","))
        declares.append(f"declare {v} @{fn}({', '.join([v] * len(args.split(',')))})")
        body.append(f"  %v{tag} = call {v} @{fn}({typed})\n"
                    f"  %old{tag} = load {v}, ptr {dest}, align 8\n"
                    f"  %new{tag} = fadd {v} %old{tag}, %v{tag}\n"
                    f"  store {v} %new{tag}, ptr {dest}, align 8")
    return _SVML_IR.format(declares="\n".join(declares), body="\n".join(body), w=w)


class Svml:
    """SVML's vector functions in loops JIT-compiled by one llvmlite engine (the library loaded
    into this process)."""

    def __init__(self, lib):
        llvm.initialize_native_target()
        llvm.initialize_native_asmprinter()
        intlc = Path(lib).with_name("libintlc.so.5")              # libsvml's one dependency
        if intlc.exists():
            llvm.load_library_permanently(str(intlc))
        llvm.load_library_permanently(str(lib))
        tm = llvm.Target.from_default_triple().create_target_machine(
            cpu=llvm.get_host_cpu_name(), features=llvm.get_host_cpu_features().flatten(), opt=2)
        self._engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), tm)  # owns tm

    def loop(self, name, variant, w):
        fname = f"run_{name}_{variant}{w}"
        mod = llvm.parse_assembly(_svml_ir(name, variant, w).replace("@run(", f"@{fname}("))
        mod.verify()
        self._engine.add_module(mod)
        self._engine.finalize_object()
        fn = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_double, ctypes.c_int64,
                              ctypes.c_int64)(self._engine.get_function_address(fname))

        def run(buf, step, passes):
            fn(buf.ctypes.data, step, passes, buf.size // 3)
        return run


def _find_svml(path):
    for p in ([path] if path else []) + [os.path.join(sys.prefix, "lib", "libsvml.so")]:
        if p and os.path.exists(p):
            return p
    return None


def _svml_state():
    from numba.misc import numba_sysinfo
    info = numba_sysinfo.get_sysinfo()
    return {k: info.get(k) for k in ("SVML State", "SVML Lib Loaded", "LLVM SVML Patched",
                                     "SVML Operational")}


# --- accuracy ------------------------------------------------------------------------------

def _samples(rng):
    """sin/cos: uniform on |x| <= 1.6e6 and on [-2 pi, 2 pi], and k pi/2; atan2: uniform on
    [-1, 1]^2 and both signs with |y|, |x| in 1e-150..1e150."""
    x = np.concatenate([rng.uniform(-1.6e6, 1.6e6, 1_000_000),
                        rng.uniform(-2 * math.pi, 2 * math.pi, 500_000),
                        np.arange(1, 400_001) * (math.pi / 2)])
    wide = rng.choice([-1.0, 1.0], (2, 500_000)) * 10.0 ** rng.uniform(-150, 150, (2, 500_000))
    yx = np.concatenate([rng.uniform(-1, 1, (2, 1_000_000)), wide], axis=1)
    return x, (yx[0], yx[1])


def _accuracy(runners, rng):
    """Max ulp error (vs long double) and max ulps from libm of each implementation."""
    x, (y2, x2) = _samples(rng)
    args = {"sin": [x], "cos": [x], "atan2": [y2, x2]}
    refs = {"sin": np.sin(x.astype(LD)), "cos": np.cos(x.astype(LD)),
            "atan2": np.arctan2(y2.astype(LD), x2.astype(LD))}
    got = {}
    for impl, runs in runners.items():
        got[impl] = {}
        for f, a in args.items():
            buf = np.concatenate(a + [np.zeros_like(a[0])] * (3 - len(a)))
            runs[f](buf, 0.0, 1)
            got[impl][f] = buf[2 * a[0].size:] if f == "atan2" else buf[a[0].size:2 * a[0].size]
    out = {"points": {"sin/cos": int(x.size), "atan2": int(x2.size)}}
    for impl, values in got.items():
        out[impl] = {f: {"max_ulp": round(float(ulp_error(v, refs[f]).max()), 3),
                         "max_ulps_from_libm": int(ulp_distance(v, got["libm"][f]).max())}
                     for f, v in values.items()}
    return out


# --- main ----------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--svml-lib", default=None, help="path of libsvml.so")
    ap.add_argument("--quick", action="store_true", help="3 repeats, no accuracy pass")
    opts = ap.parse_args()
    repeats = 3 if opts.quick else opts.repeats
    rng = np.random.default_rng(1)
    svml_lib = _find_svml(opts.svml_lib)
    svml = Svml(svml_lib) if svml_lib else None
    shapes = (("1e6", BIG, 1, 0), ("8", LANES, LANE_PASSES, LANES))
    # runs[name][impl][lanes]: run(buf, step, passes)
    runs = {name: {"libm_loop": {n: factory(libm_f, n) for n in (0, LANES)},
                   "poly_loop": {n: factory(poly_f, n) for n in (0, LANES)},
                   "numpy": {n: _numpy_run(name) for n in (0, LANES)}}
            for name, (factory, libm_f, poly_f, _, _) in KERNELS.items()}
    for name in KERNELS:
        for v, w in ([(v, w) for v in ("ha", "la") for w in (4, 8)] if svml else []):
            run = svml.loop(name, v, w)
            runs[name][f"svml_{v}{w}"] = {0: run, LANES: run}

    table = {}
    for name, impls in runs.items():
        table[name] = {impl: {} for impl in impls}
        for shape, n, passes, lanes in shapes:
            buf = _buffer(name, n, rng)
            for impl, run in impls.items():
                table[name][impl][shape] = round(_median_ns(
                    lambda: run[lanes](buf, STEP, passes), n * passes, repeats), 2)

    result = {"unit": "ns per element, median of %d" % repeats,
              "cpu": llvm.get_host_cpu_name(), "numba": nb.__version__,
              "svml_state": _svml_state(), "svml_lib": svml_lib, "throughput": table}
    if not opts.quick:
        runners = {impl.replace("_loop", ""): {f: runs[f][impl][0] for f in ("sin", "cos", "atan2")}
                   for impl in runs["sin"]}
        result["accuracy"] = _accuracy(runners, rng)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
