"""The Martin & Moyce dam break in PySPH's delta-SPH scheme (WCSPHScheme with
delta_sph=True, Marrone et al. 2011), set up like sph_core's case in
benchmarks/pysph_compare.py: column a x 2a at the left wall of a tank 8a
long, a = 2.25 in, block h/dx = RES (same fluid lattice, (i + 1/2) dx),
c0 = 10 sqrt(g 2a), linear EOS (Tait with gamma = 1), Wendland C2 kernel of
support 4 dx (PySPH's WendlandQuintic in 2D, h = 2 dx), delta = 0.1,
artificial viscosity ALPHA (PySPH's alpha h c0 rho0 pi_ij is sph_core's
alpha eps c0 rho0 pi_ij). Walls: PySPH's own boundary particles (4 layers,
EOS and continuity). Integrator: the scheme's default, PEC, at dt = CFL h/c0.

Runs only inside the PySPH virtual environment (it imports nothing of slosh):
    OMP_NUM_THREADS=2 python pysph_dambreak_case.py RES T_END OUT_JSON CFL ALPHA
and writes the front history x_max(t), the run's wall time (after PySPH's
code generation and compilation) and PySPH's own per-kernel profile."""

import json
import sys
import time

import numpy as np
from pysph.base.kernels import WendlandQuintic
from pysph.base.utils import get_particle_array
from pysph.solver.application import Application
from pysph.sph.scheme import WCSPHScheme

A, G, RHO0 = 2.25 * 0.0254, 9.81, 1000.0
C0 = 10.0 * np.sqrt(G * 2 * A)  # same c0 as sph_core (paper section II)
LAYERS = 4                        # kernel support 2 h = 4 dx


class MartinMoyce(Application):
    def initialize(self):
        self.res = int(sys.argv[1])
        self.dx = 2 * A / self.res
        self.h = 2.0 * self.dx
        self.t_end = float(sys.argv[2])
        self.cfl, self.alpha = float(sys.argv[4]), float(sys.argv[5])
        self.front = []
        self.clock = None

    def create_scheme(self):
        return WCSPHScheme(["fluid"], ["boundary"], dim=2, rho0=RHO0, c0=C0, h0=self.h, hdx=2.0,
                           gamma=1.0, gy=-G, alpha=self.alpha, beta=0.0, delta=0.1, delta_sph=True)

    def configure_scheme(self):
        self.scheme.configure_solver(kernel=WendlandQuintic(dim=2), tf=self.t_end, pfreq=10**9,
                                     dt=self.cfl * self.h / C0)

    def create_particles(self):
        dx, L, H = self.dx, 8 * A, 3 * A
        i, j = np.meshgrid(np.arange(self.res // 2), np.arange(self.res))
        xf, yf = (i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx
        k = np.arange(LAYERS) + 0.5
        ys = np.arange(-LAYERS, int(round(H / dx))) * dx + 0.5 * dx
        xb = np.arange(-LAYERS, int(round(L / dx)) + LAYERS) * dx + 0.5 * dx
        wall_x = np.concatenate([np.repeat(-k * dx, ys.size), np.repeat(L + k * dx, ys.size), np.tile(xb, LAYERS)])
        wall_y = np.concatenate([np.tile(ys, LAYERS), np.tile(ys, LAYERS), np.repeat(-k * dx, xb.size)])
        m = RHO0 * dx * dx
        fluid = get_particle_array(name="fluid", x=xf, y=yf, h=self.h, m=m, rho=RHO0)
        wall = get_particle_array(name="boundary", x=wall_x, y=wall_y, h=self.h, m=m, rho=RHO0)
        self.scheme.setup_properties([fluid, wall])
        return [fluid, wall]

    def pre_step(self, solver):
        if self.clock is None:
            self.clock = time.perf_counter()

    def post_step(self, solver):
        self.front.append((solver.t, float(self.particles[0].x.max())))


def main():
    res, out = sys.argv[1], sys.argv[3]
    app = MartinMoyce(fname="martin_moyce")
    outdir = out + ".pysph"
    app.run(["--openmp", "--disable-output", "-d", outdir])
    wall = time.perf_counter() - app.clock
    prof = []
    with open(f"{outdir}/profile_info.csv") as f:
        next(f)
        for line in f:
            rank, level, name, calls, secs = line.strip().split(",")
            prof.append({"level": int(level), "function": name, "calls": int(calls), "time_s": float(secs)})
    t, x = np.array(app.front).T
    json.dump({"resolution": int(res), "particles": int(app.particles[0].get_number_of_particles()),
               "wall_particles": int(app.particles[1].get_number_of_particles()), "dt": float(app.solver.dt),
               "steps": len(t), "wall_s": wall, "t": t.tolist(), "front_x": x.tolist(), "profile": prof},
              open(out, "w"))


if __name__ == "__main__":
    main()
