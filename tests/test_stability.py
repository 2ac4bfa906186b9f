"""Issue 6, item 4: the stability matrix (studies/stability.py QUICK) at coarse
settings; README "Stability at the extremes" holds its table
(`slosh stability` writes it; `--long` the 2000- and 200-period runs)."""

import pytest

from studies.stability import EXCESS_LIMIT, QUICK, markdown, run_case, violent

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def outcomes():
    out = {}
    for case in QUICK:
        out[(case.name, case.solver)] = run_case(case)
    print("\nMEASURED stability matrix\n" + markdown(list(out.values())))
    return out


@pytest.mark.parametrize("case", QUICK, ids=[f"{c.solver}:{c.name}" for c in QUICK])
def test_case_passes(outcomes, case):
    """No NaN (the modal state may diverge only after it was flagged), no SPH
    particle outside, SPH mass bitwise unchanged, modal flag or warning where
    expected, energy growth <= 1.5 over runs of >= 20 periods."""
    o = outcomes[(case.name, case.solver)]
    assert o.passed, markdown([o])
    assert o.periods >= 0.999 * case.periods or o.flagged_at is not None, markdown([o])


def test_tiny_amplitude_is_linear_in_the_modal_system(outcomes):
    """A/L = 1e-6 against 1e-5: the same response per metre of forcing to 1e-4
    (the quadratic terms scale with A: relative 1e-5 here); no noise floor."""
    tiny = outcomes[("tiny amplitude A/L = 1e-6", "modal")]
    ref = outcomes[("A/L = 1e-5 (linear reference of the line above)", "modal")]
    ratio = (tiny.probe_rms / 1e-6) / (ref.probe_rms / 1e-5)
    print(f"MEASURED modal response per unit amplitude, 1e-6 over 1e-5: {ratio:.8f}")
    assert abs(ratio - 1) < 1e-4


def test_tiny_forcing_adds_no_noise_to_sph(outcomes):
    """SPH at A/L = 1e-6 against the same tank at rest: the wall response
    (~1e-6 m) lies below the still-water noise floor, and the forced run's
    probe RMS stays within 20% of it (no noise excited by the forcing)."""
    tiny = outcomes[("tiny amplitude A/L = 1e-6", "sph")]
    rest = outcomes[("at rest (noise floor of the line above)", "sph")]
    print(f"MEASURED SPH probe RMS forced {tiny.probe_rms:.3g} m, at rest {rest.probe_rms:.3g} m")
    assert tiny.probe_rms < 1.2 * rest.probe_rms


@pytest.fixture(scope="module")
def violent_outcomes():
    """The violent set (issue 15) at resolutions the suite affords: INSEAN at
    omega/omega_r = 1.231, h/dx = 4 for 4 periods (the first breaking bores), the lr1 extremes at
    h/dx = 4 for a third of their periods, the dam break at block h/dx = 20
    to T = 8 (its impact on the far wall and the run-up)."""
    cases = violent(resolutions=(4,), lr1_resolution=4, dam_resolution=20, scale=1 / 3, ratios=(1.231,))
    out = [run_case(c) for c in cases]
    print("\nMEASURED violent set\n" + markdown(out))
    return out


def test_violent_set_stays_in_the_tank_with_exact_mass_and_no_energy_made(violent_outcomes):
    """Each violent case runs to its end at the default sound speed: no
    particle outside, mass bitwise unchanged, every value finite, and the
    energy the scheme makes (stored energy gained beyond the body force's
    work) below EXCESS_LIMIT = 5% of the liquid's potential energy M g h/2:
    the viscosity and the walls may only take energy; the 5% covers the
    slow rise of the SPH surface at the fixed ghosts (README, Known
    limitations: 0.05% of h per second at rest, faster under heave), which
    lifts the liquid with no work done on it. The largest particle Mach
    number stays below MACH_MAX = 0.2 (density errors ~ Mach^2 = 4%) at the
    sound speed the scene's rule chose (scene.solvers.sph_sound_speed:
    every case here but the heave is run at 25 sqrt(g_max h))."""
    from sph_core.config import MACH_MAX

    for o in violent_outcomes:
        assert o.completed and o.finite and o.outside == 0 and o.mass_exact, markdown([o])
        assert o.periods >= 0.999 * o.case.periods, markdown([o])
        assert o.energy_excess < EXCESS_LIMIT, markdown([o])
        assert o.mach < MACH_MAX, markdown([o])
