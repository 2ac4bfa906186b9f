"""Studies built on runs: frequency sweeps with their steady-state tests (rao,
steady), the paper's figures and metrics (reproduce, figures) and the
stability set of violent cases (stability). Built on cosim and the solvers."""
