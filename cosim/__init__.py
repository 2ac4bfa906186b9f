"""Co-simulation of slosh's FMUs: the master that steps them (master, slave,
pipeline, ship_loop), the comparison of their probe signals and its plots
(compare, plots), progress lines, and the other hosts (OSP/libcosim, SSP/ecos,
a host's environment). Built on fmus; never carried inside an FMU."""
