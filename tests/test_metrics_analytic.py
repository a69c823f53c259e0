"""The chattering and improvement metrics on signals with known answers (issue 11, item 7c)."""
import numpy as np
import pytest

from heavyarm.diagrams.run.metrics import HF_CUTOFF, high_frequency_share, improvement, total_variation_rate

DT = 1e-3
T = np.arange(0.0, 2.0, DT)          # 2000 samples, 2 s: whole periods of 1, 5 and 10 Hz


def test_high_frequency_share_of_sines():
    """All of a 10 Hz sine is above the 5 Hz cutoff, none of a 1 Hz one (the linear detrend of two
    periods leaks 1 % of it above 5 Hz).  Catches the cutoff read in rad/s (10 Hz = 62.8 rad/s
    would still pass, 1 Hz = 6.3 rad/s would not) or the share taken of the wrong side."""
    assert HF_CUTOFF == 5.0
    assert high_frequency_share(np.sin(2 * np.pi * 10 * T), DT) > 0.99
    assert high_frequency_share(np.sin(2 * np.pi * 1 * T), DT) < 0.02
    assert high_frequency_share(3.0 * T + 0.01 * np.sin(2 * np.pi * 1 * T), DT) < 0.02


def test_high_frequency_share_of_a_ramp_is_zero():
    """An exact ramp leaves only rounding about its trend (~1e-16): below HF_FLOOR it has no share."""
    assert high_frequency_share(3.0 * T + 1.0, DT) < 0.01
    assert high_frequency_share(1e5 * (3.0 * T + 1.0), DT) < 0.01
    # ... while a ramp with a 10 Hz ripple of a millionth of its size still shows its ripple
    assert high_frequency_share(3.0 * T + 1.0 + 1e-6 * np.sin(2 * np.pi * 10 * T), DT) > 0.9


def test_dominant_frequency_and_settling_time_on_analytic_signals():
    """A 2.5 Hz sine's spectral peak is at 2.5 Hz; 0.05 exp(-t / 0.2) leaves the 1 cm band at
    t = 0.2 ln 5 = 0.3219 s."""
    from heavyarm.diagrams.run.metrics import dominant_frequency, settling_time
    t = np.arange(0.0, 4.0, DT)
    assert dominant_frequency(0.01 * np.sin(2 * np.pi * 2.5 * t), DT) == pytest.approx(2.5, abs=0.25)
    assert settling_time(0.05 * np.exp(-t / 0.2), t) == pytest.approx(0.2 * np.log(5.0), abs=2 * DT)
    assert settling_time(np.full_like(t, 0.02), t) == float("inf") and settling_time(0 * t, t) == 0.0


def test_total_variation_of_a_square_wave_and_a_sine():
    """A +-1 square wave of 5 Hz has a jump of 2 every 0.1 s: 19 jumps inside [0, 1.999 s], so
    TV/s = 38 / 1.999.  A sine of amplitude A and frequency f moves 4 A f per second."""
    square = np.where(np.floor(np.round(T / 0.1, 9)) % 2 == 0, 1.0, -1.0)
    assert total_variation_rate(square, T) == pytest.approx(38.0 / 1.999, rel=1e-12)
    assert total_variation_rate(3.0 * np.sin(2 * np.pi * 10 * T), T) == pytest.approx(4 * 3.0 * 10, rel=2e-3)
    assert total_variation_rate(np.full_like(T, 7.0), T) == 0.0


def test_improvement_definition():
    """100 (theirs - ours) / theirs: positive when ours is smaller; undefined against zero."""
    assert improvement(7.0, 10.0) == pytest.approx(30.0)
    assert improvement(12.0, 10.0) == pytest.approx(-20.0)
    assert np.isnan(improvement(1.0, 0.0))
