"""The paper's claims (MODEL_NOTES, "What the paper reports") as measurable criteria.

Each test runs a preset of config/ and checks the metrics of the motion after a start-up
window. Where a faithful implementation does not reproduce a claim, the test pins what the
model does instead and docs/verification.md reports it with the numbers; those tests are named
`..._not_reproduced` so they read as findings, not as agreement.
"""

from __future__ import annotations

import functools
import math
import os

import numpy as np
import pytest

from drill_sim_ros.analysis.metrics import (
    drilling_summary, local_maxima, periodicity_residual, stroboscopic)
from drill_sim_ros.model.run import simulate
from drill_sim_ros.scenarios import load_scenario


# Robustness check: DRILL_SIM_CLAIMS_PROFILE_NODES=4000 pytest ... reruns every claim with a
# profile grid that changes nothing but the interpolation error, which is enough to send a
# chaotic run onto another trajectory. Claims that hold only for some grids are tested on an
# ensemble (ENSEMBLE_NODES) instead of a single run.
PROFILE_NODES = int(os.environ.get("DRILL_SIM_CLAIMS_PROFILE_NODES", "4096"))
ENSEMBLE_NODES = (4096, 4000, 4200, 3900)
FORCING_PERIODS = 8   # longest period, in forcing periods, still counted as periodic
PEAK_PERIODS = 40     # likewise in successive bit-speed peaks (constant top-drive speed)


@functools.lru_cache(maxsize=None)
def run_preset(name: str, duration: float | None = None, skip: float | None = None,
               **overrides) -> dict[str, float]:
    """Metrics of a preset over t >= skip (default: the last three quarters, at most
    10 s of start-up; 60 s for runs of 100 s or more), plus a periodicity residual."""
    scenario = load_scenario(name)
    overrides.setdefault("profile_nodes", PROFILE_NODES)
    params = scenario.params.replace(**overrides)
    duration = duration or scenario.duration
    if skip is None:
        skip = 60.0 if duration >= 100 else min(10.0, duration / 4)
    trace = simulate(params, duration, sample_dt=2e-3)
    assert trace.result.ok, trace.result.message
    series = trace.series(start=skip)
    metrics = drilling_summary(series, params.whirl_speed_min)
    bit_range = float(np.ptp(series["phi2_dot"]))
    if params.theta_amp > 0:
        strobe = stroboscopic(series["t"], series["phi2_dot"], 2 * math.pi / params.theta_freq)
        metrics["periodicity"] = periodicity_residual(strobe, bit_range, FORCING_PERIODS)
    else:
        peaks = local_maxima(series["phi2_dot"])
        metrics["periodicity"] = periodicity_residual(peaks, bit_range, PEAK_PERIODS)
    metrics["bit_speed_range"] = bit_range
    clearance = (params.D_b - params.D_p1) / 2
    metrics["upper_half_share"] = float(np.mean(series["y1"] > 0.5 * clearance))
    metrics["pipe_speed_range"] = float(np.ptp(series["phi1_dot"]))
    metrics["v0"] = params.v0
    metrics["theta"] = params.theta
    return metrics


def rop_error(m: dict[str, float]) -> float:
    return abs(m["mean_rop"] - m["v0"]) / m["v0"]


# --- Case I (Eq. 17, Fig. 7) -------------------------------------------------------------------
def test_case1_mu_sd_061_has_no_stick_slip():
    m = run_preset("fig7a")
    assert m["stick_fraction"] == 0.0
    assert m["bit_speed_min"] > 0.5


def test_case1_mu_sd_07_sticks_and_slips():
    m = run_preset("fig7b")
    assert m["stick_fraction"] > 0.05
    assert m["bit_speed_min"] == 0.0
    assert m["ssi"] > 0.9


# --- Case II without lateral motion (Fig. 8) ---------------------------------------------------
def test_case2_mu_sd_061_no_stick_and_bit_oscillates_more_than_pipe():
    m = run_preset("fig8a")
    assert m["stick_fraction"] == 0.0
    assert m["bit_speed_range"] > 3 * m["pipe_speed_range"]


@pytest.mark.slow
def test_case2_mu_sd_082_periodic_bit_stick_slip():
    m = run_preset("fig8b", duration=200.0, skip=100.0)
    assert m["stick_fraction"] > 0.1
    assert m["periodicity"] < 0.1


@pytest.mark.slow
def test_case2_mu_sd_061_periodic():
    """A slowly decaying start-up oscillation; after 300 s it repeats every forcing period."""
    m = run_preset("fig8a", duration=600.0, skip=300.0)
    assert m["periodicity"] < 0.05


@pytest.mark.slow
def test_case2_mu_sd_07_chaos_not_reproduced():
    """Paper: chaotic (strange attractors) at mu_sd = 0.7. Measured: no stick, and after
    300 s the stroboscopic bit speed repeats within 8 forcing periods to 0.2 % of its range:
    periodic, like mu_sd = 0.61."""
    m = run_preset("fig8c", duration=600.0, skip=300.0)
    assert m["stick_fraction"] == 0.0
    assert m["periodicity"] < 0.01


# --- Case II with lateral motion (Fig. 9) ------------------------------------------------------
def test_case2_lateral_mu_r_001_stick_slip_and_loss_of_contact():
    m = run_preset("fig9a")
    assert m["stick_fraction"] > 0.1
    assert 0.02 < m["contact_fraction"] < 0.5          # random collisions, mostly free


@pytest.mark.slow
def test_case2_lateral_mu_r_03_backward_whirl_chaotic_torsion():
    m = run_preset("fig9b", duration=200.0, skip=100.0)
    assert m["whirl_backward_share"] > 0.9
    assert m["periodicity"] > 0.3


@pytest.mark.slow
def test_case2_lateral_mu_r_06_contact_stable_backward_whirl_periodic():
    """Paper: 'always stays in contact'. Measured: in contact 80-90 % of the time."""
    m = run_preset("fig9c", duration=200.0, skip=100.0)
    assert m["contact_fraction"] > 0.75
    assert m["whirl_backward_share"] > 0.95
    assert m["periodicity"] < 0.05


# --- Case III (Eq. 20, Fig. 10) ----------------------------------------------------------------
@pytest.mark.parametrize("name", ["fig10a", "fig10b", "fig10c"])
def test_case3_mean_rop_equals_v0_within_3_percent(name):
    assert rop_error(run_preset(name)) < 0.03


@pytest.mark.slow
def test_case3_theta_592_periodic_stick_slip():
    m = run_preset("fig10a", duration=300.0, skip=150.0)
    assert m["stick_fraction"] > 0.05
    assert m["periodicity"] < 0.05


def test_case3_theta_99_no_stick_slip():
    m = run_preset("fig10b")
    assert m["stick_fraction"] == 0.0
    assert m["bit_speed_min"] > 0.3 * m["theta"]


@pytest.mark.slow
def test_case3_periodic_99_and_chaotic_785_not_reproduced():
    """Paper: 9.9 rad/s periodic, 7.85 rad/s chaotic. Measured after 150 s: the other way
    round. The successive bit-speed peaks at 9.9 rad/s never repeat, while 7.85 rad/s settles
    on an orbit that repeats after 9 to 40 peaks."""
    assert run_preset("fig10b", duration=300.0, skip=150.0)["periodicity"] > 0.3
    assert run_preset("fig10c", duration=300.0, skip=150.0)["periodicity"] < 0.05


# --- Case IV (Fig. 11) ---------------------------------------------------------------------------
def ensemble(name: str, **overrides) -> list[dict[str, float]]:
    """The preset on every grid of ENSEMBLE_NODES: physically the same run, but chaotic
    motions end up on different trajectories."""
    return [run_preset(name, profile_nodes=k, **overrides) for k in ENSEMBLE_NODES]


def test_case4_regeneration_alone_gives_violent_vibration_bit_more_than_pipe():
    m = run_preset("fig11a")
    assert m["contact_fraction"] == 0.0                     # e = 0: no lateral excitation
    assert m["bit_speed_range"] > m["theta"]
    assert m["bit_speed_range"] > 1.3 * m["pipe_speed_range"]


@pytest.mark.slow
def test_case4_mu_r_001_stick_slip_random_collisions():
    runs = ensemble("fig11b")
    assert all(m["stick_fraction"] > 0.1 for m in runs)
    assert all(m["contact_fraction"] < 0.6 for m in runs)
    assert sum(m["contact_fraction"] > 0.05 for m in runs) >= 3


@pytest.mark.slow
def test_case4_mu_r_06_permanent_contact_stable_backward_whirl():
    """Paper: permanent contact and stable backward whirl. Measured after 60 s on every
    equivalent run: in contact 84-98 % of the time, 95-100 % backward, with bit stick-slip."""
    for m in ensemble("fig11c"):
        assert m["contact_fraction"] > 0.8
        assert m["whirl_backward_share"] > 0.9
        assert m["stick_fraction"] > 0.1


@pytest.mark.slow
def test_case4_longer_stick_phases_with_mu_r_not_reproduced():
    """Paper: the stick phase lasts longer as mu_r grows. Measured: the time stuck at
    mu_r = 0.6 is not consistently above that at 0.01 over the equivalent runs."""
    low, high = ensemble("fig11b"), ensemble("fig11c")
    longer = [h["stick_fraction"] > lo["stick_fraction"] for lo, h in zip(low, high)]
    assert not all(longer)


@pytest.mark.slow
def test_case4_eq12_literal_bounces_and_loses_the_rate_of_penetration():
    """Finding: with Eq. 12 read literally the profile records the bit's flight during
    bounce and the bit later 'cuts' that air: 15 % or more bounce in every run, a mean ROP 15 %
    or more off V0 in most, down to the bit walking backward."""
    runs = ensemble("fig11c")
    assert all(m["bounce_fraction"] > 0.15 for m in runs)
    assert sum(rop_error(m) > 0.15 for m in runs) >= 3
    assert any(m["mean_rop"] < 0.0 for m in runs)


@pytest.mark.slow
def test_case4_with_rock_surface_memory_no_wall_contact_not_reproduced():
    """Keeping the rock surface during bounce removes the phantom cutting; then the pipe
    never reaches the wall at theta = 3 pi and the Fig. 11c whirl is not reproduced."""
    for m in ensemble("fig11c", bounce_keeps_rock_surface=True):
        assert m["contact_fraction"] == 0.0
        assert m["bounce_fraction"] == 0.0
        assert rop_error(m) < 0.05


# --- Section 5, mu_r = 0.3 (Figs. 12-13) -----------------------------------------------------
def test_sec5_5pi3_stays_lower_left_without_whirl():
    m = run_preset("fig12a")
    assert m["quadrant_III"] > 0.99
    assert abs(m["whirl_net_revolutions"]) < 0.5


def test_sec5_8pi3_local_whirl_not_reproduced_but_whirl_alternates():
    """Paper: local whirl reaching quadrants II and IV. Measured: the pipe stays in quadrant
    III; forward and backward whirl speeds alternate with equal shares (Fig. 13b holds)."""
    m = run_preset("fig12b")
    assert m["quadrant_III"] > 0.99
    assert 0.3 < m["whirl_forward_share"] < 0.7
    assert 0.4 < m["whirl_backward_speed_share"] < 0.6


def test_sec5_4pi_global_whirl_mostly_backward_random_collisions():
    m = run_preset("fig12c")
    assert min(m[f"quadrant_{q}"] for q in ("I", "II", "III", "IV")) > 0.1
    assert m["whirl_backward_share"] > 0.8
    assert m["contact_fraction"] < 0.9


def test_sec5_5pi_permanent_contact_steady_backward_whirl_speed_up_to_15_theta():
    m = run_preset("fig12d")
    assert m["contact_fraction"] > 0.95
    assert m["whirl_backward_share"] > 0.95
    assert 1.3 < m["whirl_max_ratio_in_contact"] < 1.8


# --- Section 5, theta = 8 pi / 3 (Figs. 14-15) ------------------------------------------------
def test_sec5_mu_r_001_random_collisions_never_reaches_top_no_whirl():
    for m in ensemble("fig14a"):
        assert 0.05 < m["contact_fraction"] < 0.6
        assert m["upper_half_share"] < 0.01     # above half the clearance: "the top"
        assert abs(m["whirl_net_revolutions"]) < 5


def test_sec5_mu_r_015_climbs_wall_without_collisions_or_whirl():
    m = run_preset("fig14b")
    assert m["contact_fraction"] > 0.95
    assert abs(m["whirl_net_revolutions"]) < 0.5


def test_sec5_mu_r_03_and_06_whirl_not_reproduced_from_steady_start():
    """Paper: local (0.3) and global (0.6) whirl. Measured from the steady start: the pipe
    rests in quadrant III, in contact, without whirl for both."""
    for name in ("fig14c", "fig14d"):
        m = run_preset(name)
        assert m["quadrant_III"] > 0.99
        assert abs(m["whirl_net_revolutions"]) < 0.5


@pytest.mark.slow
def test_sec5_mu_r_06_backward_whirl_with_collisions_from_rest():
    """Started from rest the same parameters revolve backward (3 to 48 net revolutions in
    50 s) with random collisions, on every grid: the whirl of Figs. 14d and 15 is one of two
    coexisting motions. It fills all four quadrants in only some runs."""
    runs = ensemble("fig14d", initial_state="rest")
    for m in runs:
        assert m["whirl_net_revolutions"] < -3
        assert m["whirl_backward_share"] > 0.5
        assert m["contact_fraction"] < 0.5
    assert any(min(m[f"quadrant_{q}"] for q in ("I", "II", "III", "IV")) > 0.05 for m in runs)
