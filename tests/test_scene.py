"""scene: built-in scenes and validation before any computation."""

import math

import pytest

from scene import BUILTIN, SceneError, load_scene, read_raw, scene_from_dict


@pytest.mark.parametrize("name", BUILTIN)
def test_builtin_scenes_load(name):
    s = load_scene(name)
    assert s.name == name
    assert 0 < s.fluid.depth < s.tank.height
    assert s.run.comm_step <= s.run.t_end


def test_lr1_resolves_omega_ratio_to_the_potential_flow_frequency():
    s = load_scene("lr1", ["motion.sway.omega_ratio=0.8"])
    k = math.pi / 1.175
    assert s.omega_r == pytest.approx(math.sqrt(9.81 * k * math.tanh(k * 0.06)), rel=1e-14)
    assert s.motion.sway.omega == pytest.approx(0.8 * s.omega_r, rel=1e-14)


BAD = [
    (["tank.length=0"], "tank.length", "(0, inf)"),
    (["tank.breadth=-0.1"], "tank.breadth", "(0, inf)"),
    (["fluid.depth=0.3"], "fluid.depth", "tank.height"),
    (["fluid.depth=nan"], "fluid.depth", "finite"),
    (["fluid.depth=inf"], "fluid.depth", "finite"),
    (["motion.sway.omega_ratio=0"], "motion.sway.omega_ratio", "(0, inf)"),
    (["motion.sway.omega_ratio=-2"], "motion.sway.omega_ratio", "(0, inf)"),
    (["motion.sway.omega=2.0"], "motion.sway.omega", "exactly one"),
    (["modal.modes=0"], "modal.modes", "[1, 512]"),
    (["modal.modes=2.5"], "modal.modes", "integer"),
    (["run.comm_step=100"], "run.comm_step", "run.t_end"),
    (["run.solvers=['fem']"], "run.solvers", "modal"),
    (["fluid.colour='blue'"], "fluid.colour", "unknown key"),
    (["motion.roll.amplitude=2.0", "motion.roll.omega=1.0"], "motion.roll.amplitude", "pi/2"),
    (["sph.resolution=1"], "sph.resolution", "[2, 400]"),
    (["motion.ramp.duration=-1"], "motion.ramp.duration", "[0, inf)"),
    (["sph.cfl=3"], "sph.cfl", "(0, 2]"),
    (["sph.eps_over_dx=0.5"], "sph.eps_over_dx", "[1, 3]"),
    (["sph.block=[2.0, 0.1]"], "sph.block", "tank.length"),
    (["sph.block=[0.1, 0.1]", "sph.settle=0.5"], "sph.settle", "must be 0"),
    (["tank.height=0"], "tank.height", "(0, inf)"),
    (["fluid.density=0"], "fluid.density", "(0, inf)"),
    (["fluid.viscosity=-1e-6"], "fluid.viscosity", "[0, inf)"),
    (["fluid.depth=0"], "fluid.depth", "(0, tank.height"),
    (["motion.sway.amplitude=-0.01"], "motion.sway.amplitude", "[0, inf) m"),
    (["motion.sway.phase=inf"], "motion.sway.phase", "finite"),
    (["motion.heave.amplitude=0.01", "motion.heave.omega=-1.0"], "motion.heave.omega", "(0, inf)"),
    (["motion.roll.amplitude=0.1", "motion.roll.omega=1.0", "motion.roll.axis=[0.5]"], "motion.roll.axis", "[x0, y0]"),
    (["motion.ramp.start=-1"], "motion.ramp.start", "[0, inf)"),
    (["motion.sway={}"], "motion.sway.amplitude", "missing"),
    (["motion.heave.amplitude=0.1", "motion.heave.omega=11.0"], "motion.heave.amplitude", "effective gravity"),
    (["modal.dt=-0.001"], "modal.dt", "[0, inf)"),
    (["modal.steepness_limit=0"], "modal.steepness_limit", "(0, inf)"),
    (["modal.modes=1000"], "modal.modes", "[1, 512]"),
    (["modal.sums='spectral'"], "modal.sums", "direct"),
    (["run.t_end=0"], "run.t_end", "(0, inf)"),
    (["run.comm_step=0"], "run.comm_step", "(0, run.t_end"),
    (["run.coupling='parallel'"], "run.coupling", "gauss-seidel"),
    (["run.fmu_kind='fortran'"], "run.fmu_kind", "native"),
    (["run.checkpoint_interval=-1"], "run.checkpoint_interval", "[0, inf)"),
    (["sph.resolution=500"], "sph.resolution", "[2, 400]"),
    (["sph.cfl=0"], "sph.cfl", "(0, 2]"),
    (["sph.viscosity=-1"], "sph.viscosity", "[0, inf)"),
    (["sph.sound_speed=-1"], "sph.sound_speed", "[0, inf)"),
    (["sph.snapshot_interval=-0.1"], "sph.snapshot_interval", "[0, inf)"),
    (["sph.settle=-0.1"], "sph.settle", "[0, inf)"),
    (["sph.walls='dummy'"], "sph.walls", "ghosts"),
    (["sph.shifting=1"], "sph.shifting", "true or false"),
    (["probes.x_over_L=[1.5]"], "probes.x_over_L", "[0, 1]"),
    (["probes.x_over_L=[0.05]"], "probes.x_over_L", "no other probe is computed"),
    (["sensors.pressure=[{name='w', x=1.2, y=0.01}]"], "sensors.pressure[0].x", "[0, tank.length = 1.175] m"),
    (["sensors.pressure=[{name='w', x=1.0, y=-0.01}]"], "sensors.pressure[0].y", "[0, tank.height = 0.3] m"),
    (["sensors.pressure=[{name='a b', x=1.0, y=0.0}]"], "sensors.pressure[0].name", "letters, digits and _"),
    (["sensors.pressure=[{name='a', x=1.0, y=0.0}, {name='a', x=0.0, y=0.0}]"], "sensors.pressure[1].name",
     "distinct"),
    (["sensors.pressure=[{name='a', x=1.0}]"], "sensors.pressure[0].y", "missing"),
    (["sensors.pressure=[{name='a', x=1.0, y=0.0, z=1}]"], "sensors.pressure[0].z", "unknown key"),
    (["sensors.pressure=[" + ", ".join(f"{{name='s{k}', x=0.5, y=0.0}}" for k in range(9)) + "]"],
     "sensors.pressure", "at most 8"),
    (["output.plots=3"], "output.plots", "true or false"),
]


@pytest.mark.parametrize("overrides,field,allowed", BAD)
def test_bad_input_names_the_field_and_its_range(overrides, field, allowed):
    with pytest.raises(SceneError) as exc:
        load_scene("lr1", overrides)
    assert exc.value.field == field
    assert allowed in str(exc.value)


def test_missing_required_field():
    raw, base = read_raw("lr1")
    del raw["tank"]["height"]
    with pytest.raises(SceneError, match=r"tank\.height: missing"):
        scene_from_dict(raw, base)
    raw, base = read_raw("lr1")
    del raw["run"]
    with pytest.raises(SceneError, match=r"^run: missing"):
        scene_from_dict(raw, base)


def test_motion_table_scene(tmp_path):
    t = [i * 0.1 for i in range(101)]
    (tmp_path / "m.csv").write_text("t,x,y,theta\n" + "".join(f"{x},{0.01 * math.sin(2 * x)},0,0\n" for x in t))
    raw, _ = read_raw("lr1")
    del raw["motion"]
    raw["motion"] = {"table": "m.csv"}
    raw["run"]["t_end"] = 10.0
    s = scene_from_dict(raw, tmp_path)
    assert s.motion_config().table.time[-1] == pytest.approx(10.0)
    raw["run"]["t_end"] = 11.0
    with pytest.raises(SceneError, match="beyond the end of the motion table"):
        scene_from_dict(raw, tmp_path)


def test_sph_sound_speed_is_raised_where_the_scene_has_bores_or_a_block():
    """scene.solvers.sph_sound_speed (issue 15): the paper's 10 sqrt(g_max h)
    where the modal system of the scene stays in its range (lr1 at 0.8), 25
    sqrt(g_max h) where it leaves it (A/h = 3 at resonance: breaking) or
    the liquid starts as a block (h: its height), the scene's own value if
    set; the SPH FMU is given what the rule chose, and a ship's coupled modal
    run decides for its tank (antiroll at 1 N m stays in range, 4 N m breaks)."""
    from cosim.master import instances
    from cosim.ship_loop import sound_speed
    from scene.solvers import sph_sound_speed

    def paper(s, h):
        return 10.0 * math.sqrt(s.gravity_bound() * h)

    gentle = load_scene("lr1", ["motion.sway.omega_ratio=0.8"])
    c0, why = sph_sound_speed(gentle)
    assert c0 == pytest.approx(paper(gentle, 0.06), rel=1e-15) and "stays in its range" in why
    huge = load_scene("lr1", ["motion.sway.amplitude=0.18", "motion.sway.omega_ratio=1.0", "run.solvers=['sph']"])
    c0, why = sph_sound_speed(huge)
    assert c0 == pytest.approx(2.5 * paper(huge, 0.06), rel=1e-15) and "breaking" in why
    assert {name: values for name, _, values in instances(huge)}["sph"]["sound_speed"] == c0
    block = load_scene("still", ["sph.block=[0.1, 0.2]", "tank.height=0.4", "fluid.depth=0.2"])
    assert sph_sound_speed(block)[0] == pytest.approx(2.5 * paper(block, 0.2), rel=1e-15)
    assert sph_sound_speed(load_scene("lr1", ["sph.sound_speed=12.5"])) == (12.5, "sph.sound_speed")
    for amplitude, factor in ((1.0, 1), (4.0, 2.5)):
        ship = load_scene("antiroll", [f"ship.wave_moment.amplitude={amplitude}", "run.t_end=60.0"])
        assert sound_speed(ship)[0] == pytest.approx(factor * paper(ship, 0.06), rel=1e-15)


def test_the_docs_name_every_built_in_scene_and_their_toml_parses():
    """The README's scene list is scene.model.BUILTIN, and every ```toml block of the README and docs/ is TOML
    (issue 47)."""
    import re
    import tomllib
    from pathlib import Path

    from scene.model import BUILTIN

    root = Path(__file__).parent.parent
    readme = (root / "README.md").read_text()
    listed = re.search(r"SCENE is a built-in name \(([^)]*)\)", readme).group(1)
    assert re.findall(r"`(\w+)`", listed) == list(BUILTIN)
    blocks = [b for f in [root / "README.md", *sorted((root / "docs").glob("*.md"))]
              for b in re.findall(r"```toml\n(.*?)```", f.read_text(), re.S)]
    assert len(blocks) >= 2
    for block in blocks:
        tomllib.loads(block)
