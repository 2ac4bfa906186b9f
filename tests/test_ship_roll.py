"""ShipRoll (issue 12, item 1, and the first check of item 5): the ship alone
against the steady response of a damped oscillator, its parameters checked
by scene.ship_from_dict, its FMU state. The master does not couple it yet.

Tolerance: 0.5% (issue 12, item 5). RK4 at <= 1/200 of a period errs by
~(2 pi/200)^4 / 120 ~ 1e-8 relatively, and the peak of a 0.01 s sampled
sine by (omega dt)^2/8 < 3e-5: the bound is set by the transient left after
the run (decay exp(-zeta omega_n t) = 2e-6 after 130 s at zeta = 0.05)."""

import math

import numpy as np
import pytest

from fmus.parameters import default_values
from scene import SceneError, ship_from_dict

SHIP = {"roll_inertia": 2.0, "roll_damping": 0.4, "roll_stiffness": 8.0, "roll_axis": [0.5875, 0.0],
        "wave_moment": {"amplitude": 0.1, "omega_ratio": 1.0}}


def test_the_ship_section_is_checked_field_by_field():
    s = ship_from_dict(SHIP)
    assert s.natural_frequency == 2.0 and s.wave_moment.omega == 2.0 and s.coupling == "split"
    for change, field, text in (
            ({"roll_inertia": 0.0}, "ship.roll_inertia", "(0, inf) kg m^2"),
            ({"roll_damping": -1.0}, "ship.roll_damping", "[0, inf) N m s/rad"),
            ({"roll_stiffness": float("nan")}, "ship.roll_stiffness", "finite"),
            ({"roll_axis": [0.5]}, "ship.roll_axis", "[x0, y0]"),
            ({"wave_moment": {"amplitude": 0.1, "omega": 2.0, "omega_ratio": 1.0}}, "ship.wave_moment.omega",
             "exactly one of omega"),
            ({"wave_moment": {"amplitude": -0.1, "omega": 2.0}}, "ship.wave_moment.amplitude", "[0, inf) N m"),
            ({"rol_inertia": 1.0}, "ship.rol_inertia", "unknown key")):
        with pytest.raises(SceneError) as err:
            ship_from_dict({**SHIP, **change})
        assert err.value.field == field and text in str(err.value), (change, str(err.value))
    with pytest.raises(SceneError, match="ship.roll_inertia: missing"):
        ship_from_dict({k: v for k, v in SHIP.items() if k != "roll_inertia"})


@pytest.fixture(scope="module")
def ship_fmu(tmp_path_factory):
    from fmus.build import build_fmus

    return build_fmus(tmp_path_factory.mktemp("ship"), ["ShipRoll"])["ShipRoll"]


@pytest.mark.integration
@pytest.mark.parametrize("ratio", [0.5, 1.0, 1.5])
def test_the_ship_alone_rolls_as_a_damped_oscillator(ship_fmu, ratio):
    """Steady roll amplitude A / sqrt((c - I w^2)^2 + (b w)^2) within 0.5%."""
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(ship_fmu)) == []
    p = default_values()
    I, b, c, A = p["roll_inertia"], p["roll_damping"], p["roll_stiffness"], 0.05
    w = ratio * math.sqrt(c / I)
    res = simulate_fmu(str(ship_fmu), stop_time=160.0, output_interval=0.01,
                       start_values={"wave_omega": w, "wave_amplitude": A, "ramp_duration": 0.0,
                                     "liquid_inertia": 0.0})  # the ship alone
    last = res["time"] >= 160.0 - 5 * 2 * math.pi / w
    amplitude = 0.5 * (res["roll"][last].max() - res["roll"][last].min())
    exact = A / math.hypot(c - I * w**2, b * w)
    assert amplitude == pytest.approx(exact, rel=5e-3)
    assert np.allclose(res["sway"], 0.0) and np.allclose(res["heave_acc"], 0.0)
    print(f"MEASURED ship alone at omega/omega_n = {ratio}: amplitude/exact - 1 = {amplitude / exact - 1:+.2e}")


@pytest.mark.integration
def test_the_ship_state_survives_serialization_and_bad_parameters_are_refused(ship_fmu):
    from cosim.slave import FmuStepRefused, Slave

    a = Slave(ship_fmu, "ship_a")
    a.initialize(0.0, 10.0, {"ramp_duration": 0.0})
    for k in range(100):
        a.set({"tank_moment": 0.01 * math.sin(0.1 * k)})
        a.step(0.01 * k, 0.01)
    saved = a.save_state()
    after = []
    for k in range(100, 150):
        a.step(0.01 * k, 0.01)
        after.append(a.get(["roll", "roll_rate", "roll_acc"]))
    b = Slave(ship_fmu, "ship_b")
    b.initialize(0.0, 10.0, {"ramp_duration": 0.0})
    b.load_state(saved)
    again = []
    for k in range(100, 150):
        b.step(0.01 * k, 0.01)
        again.append(b.get(["roll", "roll_rate", "roll_acc"]))
    assert again == after and after[-1][0] != 0.0
    bad = Slave(ship_fmu, "ship_bad")
    bad.initialize(0.0, 10.0, {"roll_inertia": -1.0})
    with pytest.raises(FmuStepRefused, match="parameter roll_inertia: ship.roll_inertia"):
        bad.step(0.0, 0.01)
    for s in (a, b, bad):
        s.close()
