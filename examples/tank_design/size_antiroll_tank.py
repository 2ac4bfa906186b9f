"""Size the anti-roll tank of the antiroll ship (slosh's Python API,
docs/ship.md "Sizing a tank"): the linear check of the scene's own tank
against Den Hartog's optimum, then a small map of the largest steady roll
over a band of wave frequencies with the modal tank, and its best cell.

    python examples/tank_design/size_antiroll_tank.py [OUT]

Writes OUT/design.csv and OUT/map.png (default out/tank_design); a few
tens of seconds on one core. docs/ship.md has the full maps."""

import sys

import numpy as np

import slosh
from studies.tank_design import best, den_hartog, equivalent_tank, two_dof_rao


def main(out="out/tank_design"):
    ship = slosh.scene("antiroll")
    eq = equivalent_tank(ship)
    f, zeta = den_hartog(eq.mass_ratio)
    print(f"the scene's tank as a tuned absorber: mass ratio {eq.mass_ratio:.3f}, tuning {eq.tuning:.3f} "
          f"(Den Hartog: {f:.3f}), damping ratio {eq.zeta_1:.4f} (Den Hartog: {zeta:.3f})")
    omega = np.linspace(0.5, 1.5, 201) * ship.ship.natural_frequency
    print(f"its linear roll per wave moment peaks at {two_dof_rao(ship, omega).max():.4g} rad/(N m)")
    rows = slosh.design(ship, depths=[0.045, 0.06], lengths=[1.0, 1.175], omega_ratio="0.6:1.4:0.2", out=out)
    for r in rows:
        print(f"h = {r['depth_m']:.3f} m, L = {r['length_m']:.3f} m: roll {r['roll_rad']:.4g} rad "
              f"({100 * r['reduction']:+.1f}% off the ship alone), tuning {r['tuning']:.3f}")
    b = best(rows)
    print(f"best cell: h = {b['depth_m']} m, L = {b['length_m']} m ({out}/map.png)")


if __name__ == "__main__":
    main(*sys.argv[1:])
