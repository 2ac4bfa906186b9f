"""FMI 2.0 co-simulation FMUs (pythonfmu) over motion/ and modal_core/, and
the master that co-simulates them through fmpy."""
