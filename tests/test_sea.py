"""The ship in an irregular sea: the JONSWAP synthesis of motion/wave_moment.py,
the [ship.wave_moment] spectrum and table fields, and the significant roll
of the ship alone against linear theory (docs/ship.md)."""

import numpy as np
import pytest

from motion.wave_moment import jonswap_components, jonswap_shape
from scene import SceneError, load_scene


def test_jonswap_components_carry_the_asked_variance_and_repeat_with_their_seed():
    """sum a_i^2 / 2 = (H_s / 2)^2 to round-off; the components' energy peaks
    at omega_p; the same seed gives the same sea, another seed another."""
    a, w, phi = jonswap_components(2.0, 1.5, 3.3, 7, 300)
    assert abs(np.sum(a**2) / 2 - 1.0) < 1e-12 and np.all(np.diff(w) > 0)
    assert abs(w[np.argmax(a)] - 1.5) < 2 * (w[1] - w[0])
    a2, w2, phi2 = jonswap_components(2.0, 1.5, 3.3, 7, 300)
    assert np.array_equal(a, a2) and np.array_equal(w, w2) and np.array_equal(phi, phi2)
    assert not np.array_equal(phi, jonswap_components(2.0, 1.5, 3.3, 8, 300)[2])
    # gamma = 1 is the Pierson-Moskowitz shape: no peak enhancement
    x = np.linspace(0.5, 4.0, 50)
    assert np.allclose(jonswap_shape(x, 1.0, 1.0), x**-5 * np.exp(-1.25 * x**-4))


@pytest.mark.parametrize("wave,field,allowed", [
    ("{spectrum='jonswap', significant_amplitude=1.0, peak_omega_ratio=1.0, peak_enhancement=9.0}",
     "ship.wave_moment.peak_enhancement", "[1, 7]"),
    ("{spectrum='jonswap', significant_amplitude=0.0, peak_omega_ratio=1.0}", "ship.wave_moment.significant_amplitude",
     "(0, inf) N m"),
    ("{spectrum='jonswap', significant_amplitude=1.0}", "ship.wave_moment.peak_omega", "exactly one of"),
    ("{spectrum='jonswap', significant_amplitude=1.0, peak_omega=2.0, components=5}",
     "ship.wave_moment.components", "[10, 10000]"),
    ("{spectrum='pm', significant_amplitude=1.0, peak_omega=2.0}", "ship.wave_moment.spectrum", "jonswap"),
    ("{spectrum='jonswap', table='m.csv'}", "ship.wave_moment.table", "not both"),
    ("{table='missing.csv'}", "ship.wave_moment.table", "cannot be read"),
])
def test_bad_sea_fields_name_the_field(wave, field, allowed):
    with pytest.raises(SceneError) as exc:
        load_scene("antiroll", [f"ship.wave_moment={wave}"])
    assert exc.value.field == field and allowed in str(exc.value)


def test_a_wave_moment_table_bounds_the_run_and_a_sweep_refuses_a_sea(tmp_path):
    """A table moment is read at load: its end bounds run.t_end, its largest
    |M| is the bound the SPH sound speed takes; slosh rao sweeps harmonics only."""
    from studies.rao import parse_range, sweep

    t = np.arange(0.0, 20.001, 0.05)
    (tmp_path / "m.csv").write_text("t,M\n" + "".join(f"{x},{0.5 * np.sin(2.0 * x)}\n" for x in t))
    scene_toml = (tmp_path / "s.toml")
    raw = (load_scene("antiroll").base_dir)
    text = open(f"{raw}/antiroll.toml").read()
    head, rest = text.split("[ship.wave_moment]")
    rest = rest[rest.index("[motion.ramp]"):]
    scene_toml.write_text(head + "[ship.wave_moment]\ntable = \"m.csv\"\n\n" + rest.replace("t_end = 300.0", "t_end = 15.0"))
    s = load_scene(str(scene_toml))
    assert s.ship.sea.kind == "table" and abs(s.ship.wave_moment.amplitude - 0.5) < 1e-3
    with pytest.raises(SceneError, match="beyond the end of the wave-moment table"):
        load_scene(str(scene_toml), ["run.t_end=30.0"])
    with pytest.raises(ValueError, match="sweeps a harmonic wave moment"):
        sweep(load_scene("antiroll_sea"), parse_range("0.9:1.1:0.1"), "up", tmp_path / "r", solver="none")


@pytest.mark.integration
def test_the_ship_alone_in_a_jonswap_sea_rolls_as_linear_theory_says():
    """antiroll_sea, the ship alone through ShipRoll for 600 s: the
    significant roll 4 std is 4 sqrt(sum a_i^2 |H(w_i)|^2 / 2), H = 1/(c - I
    w^2 + i b w), within 5% (a finite record's cross terms of neighbouring
    components average out as 1/(dw T), about 4% here; measured 0.8%); the
    roll spectrum integrates to the variance (10%: Welch's bias at the
    sharp resonance; measured 5%) and peaks at the natural frequency."""
    import slosh

    from fmus.parameters import roll_ship, ship_values

    scene = slosh.scene("antiroll_sea", **{"output.plots": False})
    run = slosh.run(scene, solvers=[])
    r = roll_ship(ship_values(slosh.scene("antiroll_sea", **{"run.solvers": []})))
    a, w, _ = r.components
    h2 = 1.0 / np.abs(r.stiffness - r.inertia * w**2 + 1j * r.damping * w) ** 2
    exact = 2.0 * np.sqrt(np.sum(a**2 / 2 * h2))  # the significant amplitude 2 sqrt(m0) of the linear roll
    ship = run.comparison["ship"]
    print(f"MEASURED significant roll {ship['significant_roll_rad']:.6f} rad, linear theory {exact:.6f}")
    assert abs(ship["significant_roll_rad"] / exact - 1) < 0.05 and ship["significant_roll_samples"] > 59000
    om, s = (np.array(ship["roll_spectrum"][k]) for k in ("omega_rad_s", "s_rad2_s"))
    assert ship["significant_roll_double_amplitude_rad"] == 2.0 * ship["significant_roll_rad"]
    assert abs(np.trapezoid(s, om) / (ship["significant_roll_rad"] / 2) ** 2 - 1) < 0.1
    assert abs(om[np.argmax(s)] / scene.ship.natural_frequency - 1) < 0.05
