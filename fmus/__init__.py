"""What an FMU carries and how it is built: the four FMU models (tank_motion,
modal_sloshing, sph_sloshing, ship_roll) over motion/, modal_core/ and
sph_core/, their adapter, parameters and FMI 2.0/3.0 bindings, the FMU-state
archive, VTK snapshots, the bundler (bundle, boot), the build and the C layer
of FMI's calling rules (strict). The hosts that run FMUs are in cosim/."""
