"""Soft-string torque and drag (Johancsik et al. 1984) against closed forms: a vertical well,
a horizontal section, a build with and without weight (the capstan), a turn in azimuth, and
the field presets' string assembled from their scenario."""

import math
from pathlib import Path

import numpy as np
import pytest

from drill_sim_ros.analysis.torque_drag import (StringSection, buoyed_weight,
                                                rotating_on_bottom, sliding_off_bottom,
                                                string_from_params, torque_and_drag)
from drill_sim_ros.model.well_input import well_from_mapping
from drill_sim_ros.model.well_path import WellPathError
from drill_sim_ros.scenarios import load_scenario

MU, W, R_PIPE = 0.3, 230.0, 0.0635          # friction factor, N/m in mud, contact radius m
RADIUS = 573.0                               # m, build radius
ARC = RADIUS * math.pi / 2


def well(survey):
    return well_from_mapping({"survey": survey, "hole": [[1e5, 0.3]], "mud_density": 1200},
                             Path("."))


def pipe(length, weight=W):
    return [StringSection(length, weight, R_PIPE)]


def test_vertical_well_hook_load_is_the_buoyed_weight_less_wob_and_no_friction_torque():
    w = well([[0, 0], [3000, 0]])
    prof = torque_and_drag(w, 3000.0, pipe(3000.0), wob=45e3, bit_torque=3e3, friction=MU)
    assert prof.hook_load == pytest.approx(W * 3000 - 45e3, rel=1e-12)
    assert prof.surface_torque == pytest.approx(3e3, rel=1e-12)
    np.testing.assert_allclose(prof.tension, W * (3000 - prof.md) - 45e3, atol=1e-6)
    assert np.all(prof.normal_force < 1e-9)


def test_a_section_with_its_own_friction_factor_drags_by_it():
    w = well([[0, 90], [3000, 90]])
    string = [StringSection(200.0, 1000.0, 0.076, friction=0.0), StringSection(2800.0, W, R_PIPE)]
    slide = torque_and_drag(w, 3000.0, string, 0.0, 0.0, MU, axial_speed=-0.5, rotary_speed=0.0)
    assert slide.hook_load == pytest.approx(MU * W * 2800, rel=1e-12)   # the collars: none
    with pytest.raises(ValueError, match="friction factor >= 0"):
        torque_and_drag(w, 3000.0, [StringSection(3000.0, W, R_PIPE, friction=-0.1)], 0.0,
                        0.0, MU, axial_speed=-0.5, rotary_speed=0.0)


def test_sliding_off_bottom_picks_up_heavier_than_it_slacks_off():
    scenario = load_scenario("field_3km")
    p = scenario.params
    up = sliding_off_bottom(p, scenario.well, -0.3)
    down = sliding_off_bottom(p, scenario.well, 0.3)
    bare = sliding_off_bottom(p, scenario.well, -0.3, collar_friction=0.0)
    assert down.hook_load < bare.hook_load < up.hook_load
    assert up.tension[-1] == 0.0 and up.torque[0] == 0.0        # off bottom, not turning


def test_a_bha_below_the_pipe_adds_its_own_weight():
    w = well([[0, 0], [3000, 0]])
    string = [StringSection(200.0, 1000.0, 0.076), StringSection(2800.0, W, R_PIPE)]
    prof = torque_and_drag(w, 3000.0, string, wob=45e3, bit_torque=0.0, friction=MU)
    assert prof.hook_load == pytest.approx(1000 * 200 + W * 2800 - 45e3)
    assert prof.tension[prof.md == 2800.0][0] == pytest.approx(1000 * 200 - 45e3)


def test_horizontal_section_drag_is_mu_w_l_pulling_out_and_torque_mu_w_r_l_rotating():
    w = well([[0, 90], [2000, 90]])
    slide = torque_and_drag(w, 2000.0, pipe(2000.0), 0.0, 0.0, MU, axial_speed=-0.5,
                            rotary_speed=0.0)
    assert slide.hook_load == pytest.approx(MU * W * 2000, rel=1e-12)
    run_in = torque_and_drag(w, 2000.0, pipe(2000.0), 0.0, 0.0, MU, axial_speed=0.5,
                             rotary_speed=0.0)
    assert run_in.hook_load == pytest.approx(-MU * W * 2000, rel=1e-12)
    turn = torque_and_drag(w, 2000.0, pipe(2000.0), 20e3, 3e3, MU, rotary_speed=5.0)
    assert turn.surface_torque == pytest.approx(3e3 + MU * W * R_PIPE * 2000, rel=1e-12)
    assert turn.hook_load == pytest.approx(-20e3, rel=1e-12)


def test_friction_splits_between_drag_and_torque_by_the_sliding_velocity():
    w = well([[0, 90], [1000, 90]])
    v, omega = 0.2, 5.0
    speed = math.hypot(v, omega * R_PIPE)
    prof = torque_and_drag(w, 1000.0, pipe(1000.0), 0.0, 0.0, MU, axial_speed=-v,
                           rotary_speed=omega)
    assert prof.hook_load == pytest.approx(MU * W * 1000 * v / speed, rel=1e-12)
    assert prof.surface_torque == pytest.approx(MU * W * 1000 * R_PIPE * omega * R_PIPE / speed,
                                                rel=1e-12)


def test_a_weightless_build_pulled_out_is_the_capstan():
    w = well([[0, 0], [ARC, 90]])
    prof = torque_and_drag(w, ARC, pipe(ARC, 0.0), wob=-1e5, bit_torque=0.0, friction=MU,
                           axial_speed=-1.0, rotary_speed=0.0, step=10.0)
    assert prof.hook_load == pytest.approx(1e5 * math.exp(MU * math.pi / 2), rel=1e-5)


def test_a_weightless_build_rotating_takes_mu_r_f_beta_of_torque():
    w = well([[0, 0], [ARC, 90]])
    prof = torque_and_drag(w, ARC, pipe(ARC, 0.0), wob=-1e5, bit_torque=2e3, friction=MU)
    assert prof.hook_load == pytest.approx(1e5, rel=1e-12)
    assert prof.surface_torque == pytest.approx(2e3 + MU * R_PIPE * 1e5 * math.pi / 2,
                                                rel=1e-9)


def test_a_weightless_turn_in_azimuth_is_the_capstan_too():
    w = well([[0, 90, 0], [ARC, 90, 90]])
    prof = torque_and_drag(w, ARC, pipe(ARC, 0.0), wob=-1e5, bit_torque=0.0, friction=MU,
                           axial_speed=-1.0, rotary_speed=0.0, step=10.0)
    assert prof.hook_load == pytest.approx(1e5 * math.exp(MU * math.pi / 2), rel=1e-5)


def build_pull_out_closed_form(f0: float, w: float, mu: float, r: float) -> float:
    """Tension at the top of a 0 -> 90 deg build pulled out with tension f0 at its bottom:
    dF/dI + mu F = R w (mu sin I - cos I) while the tension holds the pipe on the high side."""
    a = (mu ** 2 - 1) / (1 + mu ** 2)
    b = -2 * mu / (1 + mu ** 2)
    return (f0 - r * w * a) * math.exp(mu * math.pi / 2) + r * w * b


@pytest.mark.parametrize("f0", [2e5, 3e5])
def test_a_heavy_build_pulled_out_follows_the_closed_form(f0):
    w = well([[0, 0], [ARC, 90]])
    prof = torque_and_drag(w, ARC, pipe(ARC), wob=-f0, bit_torque=0.0, friction=MU,
                           axial_speed=-1.0, rotary_speed=0.0, step=5.0)
    assert f0 / RADIUS > W                                  # the high side throughout
    assert prof.hook_load == pytest.approx(build_pull_out_closed_form(f0, W, MU, RADIUS),
                                           rel=1e-5)


def test_the_profile_converges_with_the_square_of_the_step():
    w = well([[0, 0], [ARC, 90]])
    exact = build_pull_out_closed_form(3e5, W, MU, RADIUS)
    errors = [abs(torque_and_drag(w, ARC, pipe(ARC), -3e5, 0.0, MU, axial_speed=-1.0,
                                  rotary_speed=0.0, step=h).hook_load - exact)
              for h in (40.0, 20.0)]
    assert 3.0 < errors[0] / errors[1] < 5.0


def test_the_field_presets_string_and_well_give_the_expected_gradients():
    for name, kop, eob in (("field_3km", 1000.0, 1900.0), ("field_5km", 2000.0, 2900.0)):
        s = load_scenario(name)
        p = s.params
        prof = rotating_on_bottom(p, s.well)
        w_pipe = buoyed_weight(p.rho, p.D_p1, p.D_p2, s.well.mud_density, p.g)
        assert w_pipe == pytest.approx(27.24 * 9.81 * (1 - 1200 / 8000), rel=1e-3)
        vertical = prof.md <= kop
        np.testing.assert_allclose(np.diff(prof.tension[vertical]), -w_pipe * 1.0, rtol=1e-9)
        np.testing.assert_allclose(np.diff(prof.torque[vertical]), 0.0, atol=1e-9)
        lateral = (prof.md >= eob) & (prof.md <= p.L_p)
        share = p.theta * p.D_p1 / 2 / math.hypot(p.v0, p.theta * p.D_p1 / 2)
        np.testing.assert_allclose(np.diff(prof.torque[lateral]),
                                   -p.mu_r * w_pipe * p.D_p1 / 2 * share, rtol=1e-9)
        assert prof.md[0] == 0.0 and prof.md[-1] == p.L_p + p.L_c
        assert prof.surface_torque > prof.torque[-1] > 0.0
        assert 0.0 < prof.hook_load < sum(x.weight * x.length
                                          for x in string_from_params(p, 1200.0))


def test_a_string_that_does_not_move_or_reaches_above_the_survey_is_refused():
    w = well([[100, 0], [3000, 0]])
    with pytest.raises(ValueError, match="must move"):
        torque_and_drag(w, 3000.0, pipe(2000.0), 0.0, 0.0, MU, rotary_speed=0.0)
    with pytest.raises(WellPathError, match="above the survey"):
        torque_and_drag(w, 3000.0, pipe(3000.0), 0.0, 0.0, MU)


def test_the_command_prints_a_preset_profile_and_refuses_a_scenario_without_a_well(capsys):
    from drill_sim_ros.analysis.torque_drag import main
    assert main(["field_3km", "2"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:2] == ["md", "m"] and out[-1].startswith("hook load ")
    assert [line.split()[0] for line in out[1:-1]] == ["0", "1000", "1900", "2800", "3000"]
    assert main(["fig12a"]) == 2
    assert "has no well" in capsys.readouterr().err
    assert main([]) == 2
