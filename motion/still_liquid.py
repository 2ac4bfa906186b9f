"""Rigid-body properties of the still liquid layer 0 < x < L, 0 < y < h of a
tank of breadth D (tank frame, DESIGN section 1), about the roll axis
r0 = (x0, y0): what a ship carrying the tank feels of the liquid when it
does not slosh (issue 12)."""


def liquid_mass(length, breadth, depth, density):
    """m = rho D L h [kg]."""
    return density * breadth * length * depth


def liquid_roll_inertia(length, breadth, depth, density, axis):
    """I_l = rho D int int ((x - x0)^2 + (y - y0)^2) dx dy over the layer [kg m^2]:
    the roll inertia of the liquid frozen in the tank. The Euler body force
    roll_acc (ry, -rx) of DESIGN section 3 over the frozen layer has the moment
    -I_l roll_acc about r0 on the tank."""
    x0, y0 = axis
    L, h = length, depth
    return density * breadth * (h * ((L - x0) ** 3 + x0 ** 3) + L * ((h - y0) ** 3 + y0 ** 3)) / 3.0


def liquid_roll_stiffness(length, breadth, depth, density, axis, g=9.81):
    """c_l = m g (h/2 - y0) + rho g D L^3 / 12 [N m/rad]: the small-angle heeling
    moment per radian of the liquid (weight above the axis, and the
    free-surface effect of the tilted surface, rho g D L^3/12 = rho g times
    the waterplane's second moment, the classic free-surface correction of
    naval architecture) for the axis at mid-length. A ship's stiffness
    without the liquid, c, becomes c - c_l with it (issue 12, item 5)."""
    m = liquid_mass(length, breadth, depth, density)
    return m * g * (depth / 2.0 - axis[1]) + density * g * breadth * length ** 3 / 12.0
