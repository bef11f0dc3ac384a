"""Regime labels from the settled metrics: the rules of sweep/regime.py on metric sets like
those the presets' settled motions have (docs/verification.md)."""

import math

import pytest

from drill_sim_ros.sweep.regime import NOT_JUDGED, regime_of


def metrics(stick=0.0, bounce=0.0, quadrants=(0.0, 0.0, 1.0, 0.0), revolutions=0.0,
            backward=0.5, contact=1.0):
    return {"stick_fraction": stick, "bounce_fraction": bounce, "contact_fraction": contact,
            **{f"quadrant_{q}": v for q, v in zip(("I", "II", "III", "IV"), quadrants)},
            "whirl_net_revolutions": revolutions, "whirl_backward_speed_share": backward}


@pytest.mark.parametrize("m, lateral, text", [
    # Case III: Fig. 10a sticks 14 % of the time, Fig. 10b oscillates without sticking
    (metrics(stick=0.141), False, "stick-slip"),
    (metrics(), False, "no stick-slip, oscillating"),
    (metrics(bounce=0.17), False, "bit bounce"),
    (metrics(stick=0.3, bounce=0.2), False, "stick-slip + bit bounce"),
    (metrics(stick=1e-4), False, "no stick-slip, oscillating"),  # below STICK_MIN
    # Sec. 5: Fig. 12a/12b rest in quadrant III, Fig. 14b climbs into quadrant IV
    (metrics(), True, "no stick-slip, oscillating; no whirl"),
    (metrics(quadrants=(0.0, 0.0, 0.77, 0.23)), True, "no stick-slip, oscillating; no whirl"),
    # Fig. 12d: every quadrant, 444 revolutions in 144 s, all backward
    (metrics(quadrants=(0.26, 0.27, 0.24, 0.23), revolutions=-444, backward=1.0), True,
     "no stick-slip, oscillating; backward whirl (global)"),
    # Fig. 14a: random collisions reach every quadrant but revolve 0.02 rev/s: no whirl
    (metrics(stick=0.006, quadrants=(0.04, 0.035, 0.46, 0.46), revolutions=-4.05,
             backward=0.51, contact=0.37), True, "stick-slip; no whirl"),
    # at 600 s Fig. 14a's collisions leave quadrant I under 3 %: no whirl all the same
    (metrics(stick=0.01, quadrants=(0.029, 0.03, 0.48, 0.46), revolutions=0.9, contact=0.33),
     True, "stick-slip; no whirl"),
    # the paper's Fig. 12b local whirl: along the wall through quadrants II to IV, forward
    # and backward alternating
    (metrics(quadrants=(0.0, 0.2, 0.6, 0.2), backward=0.5), True,
     "no stick-slip, oscillating; alternating whirl (local)"),
    (metrics(quadrants=(0.25, 0.25, 0.25, 0.25), revolutions=30, backward=0.2), True,
     "no stick-slip, oscillating; forward whirl (global)"),
])
def test_regime_labels(m, lateral, text):
    assert regime_of(m, lateral, span=144.0).text == text


def test_a_bit_speed_that_does_not_oscillate_is_steady_drilling():
    assert regime_of(metrics(), False, 60.0, steady=True).text == "no stick-slip, steady"
    assert regime_of(metrics(stick=0.2), False, 60.0, steady=True).text == "stick-slip"


def test_unjudged_metrics_give_no_label():
    assert regime_of(metrics(stick=math.nan), True, 10.0).text == NOT_JUDGED
