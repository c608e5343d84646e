"""Dryden turbulence, discrete gust and drifting wind against MIL-F-8785C and closed forms."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch

from standoff.models import turbulence as tb
from standoff.models.gauss_markov import linear_gaussian_step, white_noise

# A UAV at 25 m/s, 30 m above ground, in moderate turbulence: L = 30 / (0.177 + 0.000823 *
# 98.43)^1.2 = 152 m, tau = L / V = 6.1 s; the 0.2 s step is 1/30 of tau.
ALTITUDE, AIRSPEED, DT = 30.0, 25.0, 0.2


@pytest.fixture(scope="module")
def moderate():
    sigma = tb.low_altitude_intensity(ALTITUDE, tb.WIND_SPEED_AT_6M["moderate"])
    length = tb.low_altitude_scale_length(ALTITUDE)
    return sigma, length, tb.dryden_filters(sigma, length, AIRSPEED, DT)


def _series(filters, seed, n_runs, n_steps):
    noise = white_noise(seed, n_runs, n_steps, tb.DRYDEN_STATES)
    return tb.dryden_series(noise, filters.transition, filters.noise_factor, filters.output,
                            filters.initial_factor)


def test_levels_are_the_standards_w20():
    # MIL-F-8785C: light, moderate, severe = W20 of 15, 30, 45 kt; 1 kt = 1852 m / 3600 s
    assert tb.WIND_SPEED_AT_6M["moderate"] == pytest.approx(30 * 1852 / 3600, rel=1e-15)
    assert tb.WIND_SPEED_AT_6M["severe"] == pytest.approx(3 * tb.WIND_SPEED_AT_6M["light"])


def test_at_1000_ft_the_low_altitude_model_gives_l_equal_h_and_sigma_equal_sigma_w():
    # GIVEN h = 1000 ft, where 0.177 + 0.000823 h = 1: L_u = h and sigma_u = sigma_w = 0.1 W20
    h = 304.8
    assert tb.low_altitude_scale_length(h) == pytest.approx(h, rel=1e-12)
    assert tb.low_altitude_intensity(h, 15.0) == pytest.approx(1.5, rel=1e-12)


def test_low_altitude_formulas_in_feet():
    # h = 100 ft = 30.48 m: factor 0.177 + 0.0823 = 0.2593; L = 100 / 0.2593^1.2 ft;
    # sigma_u = 0.1 W20 / 0.2593^0.4 with W20 = 30 kt = 50.63 ft/s
    factor = 0.2593
    assert tb.low_altitude_scale_length(30.48) == pytest.approx(100 / factor ** 1.2 * 0.3048)
    w20_ft = 30 * 6076.12 / 3600
    assert (tb.low_altitude_intensity(30.48, tb.WIND_SPEED_AT_6M["moderate"])
            == pytest.approx(0.1 * w20_ft / factor ** 0.4 * 0.3048, rel=1e-5))


@pytest.mark.parametrize("spectrum", [tb.longitudinal_spectrum, tb.lateral_spectrum])
def test_spectra_integrate_to_sigma_squared(spectrum):
    value, _ = quad(lambda w: spectrum(w, 2.0, 150.0), 0, np.inf, limit=200)
    assert value == pytest.approx(4.0, rel=1e-6)


def test_u_filter_is_the_exact_ar1(moderate):
    # u: x[k+1] = e^{-V dt / L} x[k] + sigma sqrt(1 - e^{-2 V dt / L}) n[k]
    sigma, length, f = moderate
    rho = math.exp(-AIRSPEED * DT / length)
    assert f.transition[0, 0] == pytest.approx(rho, rel=1e-12)
    assert f.noise_factor[0, 0] == pytest.approx(sigma * math.sqrt(1 - rho ** 2), rel=1e-10)
    assert np.all(f.transition[0, 1:] == 0) and np.all(f.noise_factor[1:, 0] == 0)


def test_stationary_variance_of_the_realisation_is_sigma_squared(moderate):
    sigma, _, f = moderate
    p = f.initial_factor @ f.initial_factor.T
    np.testing.assert_allclose(np.diag(f.output @ p @ f.output.T), sigma ** 2, rtol=1e-10)
    # the discrete step preserves it: Phi P Phi^T + G G^T = P
    np.testing.assert_allclose(f.transition @ p @ f.transition.T + f.noise_factor @ f.noise_factor.T,
                               p, rtol=1e-9, atol=1e-12 * np.abs(p).max())


@pytest.fixture(scope="module")
def long_sample(moderate):
    # 8 runs x 50 000 steps of 0.2 s: 13 000 correlation times, variance known to ~1.2 %
    return _series(moderate[2], seed=2026, n_runs=8, n_steps=50_000)


def test_sample_variance_within_5_percent(moderate, long_sample):
    sigma = moderate[0]
    var = long_sample.reshape(-1, 2).var(axis=0)
    np.testing.assert_allclose(var, sigma ** 2, rtol=0.05)


@pytest.mark.parametrize("component, spectrum", [(0, tb.longitudinal_spectrum),
                                                  (1, tb.lateral_spectrum)])
def test_welch_psd_within_20_percent_over_a_decade(moderate, long_sample, component, spectrum):
    # frozen field: one-sided PSD in Hz S(f) = (2 pi / V) Phi(2 pi f / V); the decade starts at
    # the corner f_c = V / (2 pi L) = 0.026 Hz, far below the 2.5 Hz Nyquist frequency
    sigma, length, _ = moderate
    f, s = welch(long_sample[:, :, component].T, fs=1 / DT, nperseg=1024, axis=-1)
    s = s.mean(axis=0)
    f_c = AIRSPEED / (2 * math.pi * length)
    band = (f >= f_c) & (f <= 10 * f_c)
    assert band.sum() > 40
    analytic = 2 * math.pi / AIRSPEED * spectrum(2 * math.pi * f[band] / AIRSPEED, sigma, length)
    ratio = s[band] / analytic
    assert np.all(np.abs(ratio - 1) < 0.2), (ratio.min(), ratio.max())


def test_compiled_series_equals_the_numpy_reference_sampler(moderate):
    f = moderate[2]
    seed = np.random.SeedSequence(7).spawn(1)[0]
    u, v = tb.sample_dryden(f, 500, np.random.default_rng(seed))
    out = _series(f, seed=7, n_runs=1, n_steps=500)
    np.testing.assert_allclose(out[:, 0, 0], u, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(out[:, 0, 1], v, rtol=1e-12, atol=1e-12)


def test_compiled_series_has_the_bits_of_the_general_gauss_markov_step(moderate):
    # dryden_step's scalar sums are linear_gaussian_step's, in its order: step by step through
    # the general (n,) step, with u, v summed from 0 as C . x, the series is the same, bit for bit
    f = moderate[2]
    noise = white_noise(5, 3, 400, tb.DRYDEN_STATES)
    expected = np.empty((400, 3, 2))
    for b in range(3):
        x, y = np.zeros(3), np.empty(3)
        for k in range(400):
            phi, g = (f.transition, f.noise_factor) if k else (np.zeros((3, 3)), f.initial_factor)
            linear_gaussian_step(x, noise[k, b], np.array(phi), np.array(g), y)
            for i in range(2):
                acc = 0.0
                for j in range(3):
                    acc += f.output[i, j] * y[j]
                expected[k, b, i] = acc
            x, y = y, x
    assert np.array_equal(_series(f, seed=5, n_runs=3, n_steps=400), expected)


def test_the_filters_are_computed_once_and_read_only(moderate):
    sigma, length, f = moderate
    assert tb.dryden_filters(sigma, length, AIRSPEED, DT) is f
    with pytest.raises(ValueError, match="read-only"):
        f.transition[0, 0] = 0.0


def test_same_seed_bit_identical_and_batch_invariant(moderate):
    f = moderate[2]
    a = _series(f, seed=11, n_runs=5, n_steps=300)
    assert np.array_equal(a, _series(f, seed=11, n_runs=5, n_steps=300))
    small = _series(f, seed=11, n_runs=3, n_steps=300)
    assert np.array_equal(a[:, :3], small)       # run b does not depend on the batch size
    assert not np.array_equal(a[:, 0], a[:, 1])


def test_zero_intensity_is_a_zero_process():
    f = tb.dryden_filters(0.0, 150.0, AIRSPEED, DT)
    assert np.all(_series(f, seed=1, n_runs=2, n_steps=50) == 0.0)


def test_turbulence_in_frame_rotates_u_onto_the_axis():
    wx, wy = tb.turbulence_in_frame(2.0, 1.0, math.pi / 2)   # u along +y, v along -x
    assert (wx, wy) == pytest.approx((-1.0, 2.0), abs=1e-15)


@pytest.mark.parametrize("hold, after", [(True, 4.0), (False, 0.0)])
def test_discrete_gust_profile(hold, after):
    # V_m = 4 m/s, d_m = 100 m: half amplitude at d_m / 2, peak at d_m
    p = lambda x: tb.discrete_gust_profile(x, 4.0, 100.0, hold)   # noqa: E731
    assert p(-1.0) == 0.0 and p(0.0) == 0.0
    assert p(50.0) == pytest.approx(2.0, rel=1e-15)
    assert p(100.0) == pytest.approx(4.0, rel=1e-15)
    assert p(150.0) == pytest.approx(4.0 if hold else 2.0, rel=1e-15)
    assert p(250.0) == after


def test_discrete_gust_in_time_and_direction():
    # flown at 20 m/s from t0 = 10 s, the d_m = 100 m peak is met at t = 15 s, blowing along +y
    wx, wy = tb.discrete_gust(15.0, 20.0, 10.0, 3.0, 100.0, math.pi / 2, True)
    assert (wx, wy) == pytest.approx((0.0, 3.0), abs=1e-15)
    assert tb.discrete_gust(9.9, 20.0, 10.0, 3.0, 100.0, 0.0, True) == (0.0, 0.0)


def test_drifting_wind_turns_and_ramps():
    # (5, 0) m/s turning at 0.01 rad/s points along +y after pi / 0.02 s = 157 s
    assert tb.drifting_wind(math.pi / 0.02, 5.0, 0.0, 0.01, 0.0) == pytest.approx((0.0, 5.0), abs=1e-12)
    # ramp 0.1 m/s^2: |W| = 5 + 0.1 * 30 = 8 after 30 s, direction kept
    assert tb.drifting_wind(30.0, 3.0, 4.0, 0.0, 0.1) == pytest.approx((4.8, 6.4), rel=1e-14)
    assert tb.drifting_wind(100.0, 3.0, 4.0, 0.0, -0.1) == (0.0, 0.0)
    assert tb.drifting_wind(10.0, 0.0, 0.0, 0.0, 0.2) == pytest.approx((2.0, 0.0))
