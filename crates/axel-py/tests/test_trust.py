"""Issue 23's Python items: parameters named in their own units, a point given as a string
refused by saying so, sweep.plans and plot.plan checking their inputs, real defaults in the
signatures (no ``Ellipsis``), and the Planner's repr and options as attributes."""

import inspect

import pytest

import axel
import axel.sweep
from axel._axel import Planner, detect_obstacles, plan


@pytest.fixture(scope="module")
def wall():
    return axel.synthetic_wall(width_m=300.0, length_m=1600.0, seed=1)


def test_signatures_show_their_real_defaults():
    for f in (plan, Planner):
        params = inspect.signature(f).parameters
        assert all(p.default is not Ellipsis for p in params.values()), inspect.signature(f)
        assert params["tether_length_m"].default == 4500.0
        assert params["gravity_m_s2"].default == 1.625  # the Moon's
        assert params["snag_height_m"].default == 0.1
        assert params["min_distinctness_m"].default == 10.0


def test_theta_max_is_named_in_degrees(wall):
    with pytest.raises(axel.DemError) as info:
        detect_obstacles(wall, theta_max_deg=400.0)
    text = str(info.value)
    assert "theta_max_deg" in text and "400" in text, text
    assert "theta_max_rad" not in text, text
    assert info.value.name == "theta_max_deg"


def test_a_point_given_as_a_string_says_so(wall):
    planner = Planner(wall)
    with pytest.raises(ValueError) as info:
        planner.plan("150,1100", (140.0, 1500.0))
    text = str(info.value)
    assert "anchor" in text and "string" in text and "(150, 1100)" in text, text
    with pytest.raises(ValueError, match="goal must be a point"):
        plan(wall, (150.0, 1100.0), [1.0, 2.0, 3.0])


def test_planner_repr_and_options(wall):
    planner = Planner(wall, mu=0.4, tether_length_m=3000.0)
    r = repr(planner)
    assert r.startswith("Planner(") and "mu=0.4" in r and "tether_length_m=3000" in r, r
    assert planner.mu == 0.4
    assert planner.tether_length_m == 3000.0
    assert planner.gravity_m_s2 == 1.625
    assert planner.rover == "axel2"
    assert planner.controllability == "coulomb"
    assert planner.cost == "shortest"
    assert planner.max_sleeves == 25
    assert planner.all_classes is False


def test_sweep_plans_checks_its_pairs(wall):
    with pytest.raises(ValueError, match=r"anchors_goals\[0\]"):
        axel.sweep.plans(wall, [(150.0, 1100.0)], [0.3])
    with pytest.raises(ValueError, match="mus must be numbers"):
        axel.sweep.plans(wall, [((150.0, 1100.0), (140.0, 1500.0))], ["x"])


def test_plot_plan_checks_its_inputs():
    import axel.plot

    with pytest.raises(TypeError, match="takes an axel Plan"):
        axel.plot.plan({"anchor": (0, 0)})
