"""The N-element string (model/string_*.py): N = 1 is Eq. 2, parameters and the stable step."""

import numpy as np
import pytest

from drill_sim_ros.model import Simulator, SimParams, case_params
from drill_sim_ros.model import string_layout as S
from drill_sim_ros.model.string_coefficients import string_coefficients
from drill_sim_ros.model.string_sim import StringSimulator
from drill_sim_ros.scenarios import list_scenarios

SHORT_STEPS = 20_000            # 0.2 s at dt = 1e-5
PAPER_PRESETS = [s for s in list_scenarios() if s.name.startswith("fig")]


@pytest.mark.parametrize("preset", PAPER_PRESETS, ids=lambda s: s.name)
def test_elements_one_runs_the_paper_kernel_and_the_string_kernel_agrees(preset):
    """N = 1 dispatches to the paper kernel (bit for bit by construction: the preset digests
    do not move); the string kernel at N = 1 stays within 1e-12 of it over 0.2 s. The lumped
    cases (I, III) have no pipe element: the string kernel refuses them."""
    p = preset.params
    assert type(Simulator(p)) is Simulator
    if p.lumped:
        with pytest.raises(ValueError, match="lumped"):
            p.replace(elements=2)
        return
    paper, string = Simulator(p), StringSimulator(p)
    for _ in range(SHORT_STEPS // 2000):
        assert paper.advance(2000).ok and string.advance(2000).ok
        a, b = paper.latest_array(), string.latest_array()
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-15 * np.max(np.abs(a)))
    a_stats, b_stats = paper.read_stats(), string.read_stats()
    for name in ("contact_time", "forward_whirl_time", "backward_whirl_time",
                 "bit_speed_min", "bit_speed_max", "elapsed"):
        assert getattr(b_stats, name) == pytest.approx(getattr(a_stats, name), rel=1e-12)
    assert a_stats.time_in_mode == pytest.approx(b_stats.time_in_mode, rel=1e-12)


def test_elements_above_one_run_on_the_string_kernel_with_the_same_sample():
    p = case_params("section5", elements=8, L_p=40.0)
    sim = Simulator(p)
    assert isinstance(sim, StringSimulator) and sim.substeps > 1
    result = sim.advance(50_000)
    assert result.ok and result.steps == 50_000 - 50_000 % sim.substeps
    first = Simulator(p).latest()
    assert first["y1"] < 0.0 and first["phi1_dot"] == p.theta     # the start mirrors it too
    latest = sim.latest()
    assert latest["mode"] == 1.0 and latest["W_b"] > 0.0
    assert latest["x1"] == sim.element_state()["x"][-1]        # Disk 1: the bottom element
    loads = sim.element_loads()
    assert loads["torque"].shape == (8,) and np.all(loads["torque"] > 0.0)


def test_steady_start_of_a_string_holds_the_bit_loads():
    """Springs pre-loaded from the bit up: drilling starts at theta and V0 without a jolt."""
    p = case_params("IV", elements=20, L_p=100.0, lateral=False)
    sim = StringSimulator(p)
    sim.advance(20_000)
    s = sim.latest()
    assert s["phi2_dot"] == pytest.approx(p.theta, rel=1e-3)
    assert s["z2_dot"] == pytest.approx(p.v0, rel=2e-2)
    assert np.allclose(sim.element_state()["phi_dot"], p.theta, rtol=1e-3)


def test_geometry_springs_use_half_length_end_springs():
    p = SimParams(elements=4, L_p=1000.0)
    c = string_coefficients(p).coef
    kt = c[S.C_KT]
    assert kt[0] == pytest.approx(2 * kt[1]) and kt[-1] == pytest.approx(2 * kt[1])
    one = string_coefficients(SimParams(stiffness_source="geometry")).coef
    assert one[S.C_KT, 0] == pytest.approx(kt[1] / 4 * 2)                  # 2 GI0 / L_p
    assert one[S.C_KT, 0] == pytest.approx(1876.0, rel=1e-3)           # Eq. 37


def test_gravity_acts_along_each_elements_inclination():
    p = case_params("section5", elements=3, L_p=30.0)
    inc = np.array([0.0, np.pi / 4, np.pi / 2])
    c = string_coefficients(p, inclination=inc).coef
    lateral, axial = c[S.C_FLAT, :3], c[S.C_FAX, :3]
    assert lateral[0] == 0.0 and axial[2] == 0.0
    assert axial[0] > 0.0 and lateral[2] < 0.0
    assert lateral[1] == pytest.approx(-axial[1])
    assert np.hypot(lateral[1], axial[1]) == pytest.approx(axial[0])


def test_a_string_step_above_the_stable_one_is_refused_in_one_line():
    p = case_params("section5", elements=200, L_p=1000.0, string_dt=5e-3)
    with pytest.raises(ValueError, match=r"exceeds the stable step .* s of this 200-element") \
            as err:
        StringSimulator(p)
    assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match="whole multiple of dt"):
        SimParams(string_dt=1.5e-5)


def test_the_automatic_string_step_is_within_the_stable_step():
    p = case_params("section5", elements=200, L_p=1000.0)
    c = string_coefficients(p)
    dt_s = c.sparams[S.SP_DT]
    assert p.dt < dt_s <= 0.8 * c.stable_dt
    assert c.sparams[S.SP_SUB] == round(dt_s / p.dt)


def test_an_ensemble_row_is_refused_for_a_string():
    from drill_sim_ros.model.simulator import RigArrays, ring_size
    p = SimParams(elements=2)
    with pytest.raises(ValueError, match="own arrays"):
        Simulator(p, RigArrays.allocate(ring_size(p)))


def test_rotation_tracks_cos_and_sin_of_the_angle():
    from drill_sim_ros.model.string_step import rotate
    c, s, phi = 1.0, 0.0, 0.0
    rng = np.random.default_rng(3)
    for d in rng.uniform(-0.01, 0.01, 100_000):
        c, s = rotate(c, s, d)
        phi += d
    assert abs(c - np.cos(phi)) < 1e-11 and abs(s - np.sin(phi)) < 1e-11


def test_cli_refuses_a_string_step_above_the_stable_one(capsys):
    from drill_sim_ros.cli import main
    code = main(["run", "--scenario", "fig12b", "--duration", "1", "--quiet", "--set",
                 "elements=200", "--set", "string_dt=5e-3"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "stable step" in err


def test_cli_modes_prints_one_line_per_mode_with_the_continuum(capsys):
    from drill_sim_ros.cli import main
    assert main(["modes", "uniform_2km", "--set", "elements=30", "--count", "2"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("scenario uniform_2km: 30 element(s)")
    kinds = [line.split()[:2] for line in lines[1:]]
    assert kinds == [["torsional", "1"], ["torsional", "2"], ["axial", "1"], ["axial", "2"],
                     ["lateral", "1"], ["lateral", "2"]]
    assert all("continuum" in line and line.rstrip().endswith("%)") for line in lines[1:])


def test_a_vertical_string_hangs_on_the_hook_with_its_buoyed_weight():
    """Inclination 0 for every element: the weights act along the hole. From rest, damped,
    with no rock under the bit (epsilon = sigma = 0), the top spring ends up carrying the
    whole buoyed weight of the pipe and nothing moves across the hole."""
    n = 10
    p = case_params("section5", elements=n, L_p=50.0, initial_state="rest", theta=0.0,
                    v0=0.0, w0=0.0, epsilon=0.0, sigma=0.0, eta=0.3)
    sim = StringSimulator(p, inclination=np.zeros(n))
    c = sim.coefficients.coef
    weight = float(np.sum(c[S.C_FAX, :n]))
    assert weight > 0.0 and np.all(c[S.C_FLAT, :n] == 0.0)
    assert sim.advance(500_000).ok
    tension = sim.element_loads()["tension"]
    assert tension[0] == pytest.approx(weight, rel=1e-3)
    assert np.all(np.diff(tension) < 0.0)                  # less weight below each spring
    state = sim.element_state()
    assert np.max(np.abs(state["x"])) == 0.0 and np.max(np.abs(state["y"])) == 0.0


def test_the_hook_load_closes_the_axial_balance_of_a_string_along_a_well():
    """Mean over the second half of 20 s: the hook carries the elements' buoyed weight along
    their inclinations plus Eq. 2's W_0 (applied on the BHA, Disk 2) less the bit's load W_b,
    within the axial momentum the string still changes (measured: 0.19 of 349 kN)."""
    from drill_sim_ros.model import layout
    from drill_sim_ros.scenarios import load_scenario
    scenario = load_scenario("field_3km")
    p = scenario.params.replace(elements=10)
    sim = Simulator(p, well=scenario.well)
    steps, every = round(20.0 / p.dt), 100
    trace = np.zeros((steps // every + 1, layout.N_SAMPLE))
    assert sim.advance(steps, trace, every).ok
    second_half = trace[sim.last_trace_rows // 2:sim.last_trace_rows]
    field = {name: i for i, name in enumerate(layout.SAMPLE_FIELDS)}
    hook = second_half[:, field["hook_load"]].mean()
    bit_load = second_half[:, field["W_b"]].mean()
    weight = sim.coefficients.coef[S.C_FAX].sum()
    assert weight == pytest.approx(357.8e3, rel=0.01)   # 227.1 N/m over TVD 1000 + 573 m
    assert bit_load > 10e3
    assert hook == pytest.approx(weight + p.w0 - bit_load, abs=1.0e3)


def pick_up_and_slack_off(axial_drag: bool, speed: float = 0.3) -> tuple[float, float, float]:
    """field_3km with 10 elements, not turning and off bottom: 10 s pulling out at `speed`
    (m/s), then 8 s running in; (mean hook load of each second half, mean of the elements'
    summed wall normal force over both) in N."""
    from drill_sim_ros.model import layout
    from drill_sim_ros.scenarios import load_scenario
    scenario = load_scenario("field_3km")
    p = scenario.params.replace(elements=10, theta=0.0, w0=0.0, v0=-speed,
                                axial_drag=axial_drag)
    sim = Simulator(p, well=scenario.well)
    hook, normal = [], []
    for v0, seconds in ((-speed, 10.0), (speed, 8.0)):
        sim.set_inputs(v0=v0)
        steps, every = round(seconds / p.dt / 10), 100
        loads = []
        for chunk in range(10):
            trace = np.zeros((steps // every + 1, layout.N_SAMPLE))
            assert sim.advance(steps, trace, every).ok
            if chunk >= 5:
                loads.append(trace[:sim.last_trace_rows,
                                   layout.SAMPLE_FIELDS.index("hook_load")].mean())
                normal.append(sim.element_loads()["F_n"].sum())
        hook.append(float(np.mean(loads)))
    return hook[0], hook[1], float(np.mean(normal))


def test_axial_drag_opens_the_hook_load_between_pulling_out_and_running_in():
    """Without rotation all wall friction is drag: picking up carries mu_r g9(v / chi) times
    the wall's normal force more than the string's weight, slacking off as much less
    (measured: 201.5 kN apart against 2 x 0.293 x 334.5 = 196.0 kN at 100 elements,
    0.5 kN without axial_drag, the axial damping)."""
    from drill_sim_ros.model.forces import regularized_friction
    up, down, normal = pick_up_and_slack_off(True)
    mu_eff = 0.3 * regularized_friction(0.3, 1.0 / 0.5)
    assert up - down == pytest.approx(2.0 * mu_eff * normal, rel=0.05)
    up_off, down_off, _ = pick_up_and_slack_off(False)
    assert abs(up_off - down_off) < 0.01 * (up - down)
    assert down < down_off < up_off < up


def test_axial_drag_is_refused_on_the_papers_one_lump():
    with pytest.raises(ValueError, match="axial_drag needs elements > 1"):
        SimParams(axial_drag=True)
    assert SimParams(axial_drag=True, elements=2).axial_drag
