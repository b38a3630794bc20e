"""The adapted one-cycle schedule: start, peak, end, cube-root annealing, momentum."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lerojd.training.schedule import ScheduleConfig, anneal, one_cycle

CFG = ScheduleConfig(lr=0.003, div_factor=10, pct_start=0.25, final_div=1e4, moms=(0.95, 0.85))
TOTAL = 1000


def curve(cfg=CFG, total=TOTAL):
    values = np.array([one_cycle(s, total, cfg) for s in range(total)])
    return values[:, 0], values[:, 1]


def test_starts_at_lr_over_div_factor_and_peaks_at_pct_start():
    lr, mom = curve()
    assert lr[0] == pytest.approx(0.0003)
    assert int(np.argmax(lr)) == 250
    assert lr[250] == pytest.approx(0.003)
    assert mom[0] == pytest.approx(0.95) and mom[250] == pytest.approx(0.85)
    assert np.all(np.diff(lr[:251]) > 0) and np.all(np.diff(lr[250:]) < 0)


def test_ends_near_low_over_final_div():
    lr, mom = curve()
    final = 0.0003 / 1e4
    assert final < lr[-1] < 1e-3 * 0.003  # within the last step of the floor
    assert one_cycle(TOTAL, TOTAL, CFG)[0] == pytest.approx(final)
    assert one_cycle(TOTAL + 50, TOTAL, CFG)[0] == pytest.approx(final)
    assert mom[-1] == pytest.approx(0.95, abs=1e-3)


def test_annealing_uses_the_cube_root():
    # halfway through the decay the cosine has already passed pi * cbrt(0.5) ~ 0.79 pi
    lr, _ = curve()
    mid = 250 + 375
    expected = 0.003 * 1e-5 + (0.003 - 0.003 * 1e-5) * (1 + math.cos(math.pi * 0.5 ** (1 / 3))) / 2
    assert lr[mid] == pytest.approx(expected, rel=1e-9)
    plain, _ = curve(ScheduleConfig(cube_root=False))
    assert lr[mid] < plain[mid]  # the adapted schedule descends faster ...
    assert lr[100] > plain[100]  # ... and approaches its peak sooner
    assert plain[mid] == pytest.approx(0.003 * 1e-5 + (0.003 - 0.003 * 1e-5) * 0.5, rel=1e-9)


def test_anneal_endpoints_and_clamping():
    assert anneal(1.0, 0.0, 0.0) == 1.0
    assert anneal(1.0, 0.0, 1.0) == pytest.approx(0.0)
    assert anneal(1.0, 0.0, 2.0) == pytest.approx(0.0)
    assert anneal(1.0, 0.0, 0.125) == pytest.approx((1 + math.cos(math.pi * 0.5)) / 2)


def test_bad_settings_are_errors():
    with pytest.raises(ValueError, match="pct_start"):
        ScheduleConfig(pct_start=1.5)
    with pytest.raises(ValueError, match="total_steps"):
        one_cycle(0, 0, CFG)
