"""Run an OSP system structure in libcosim (Open Simulation Platform) through
libcosimpy, and read the time series of chosen outputs. libcosim's fixed-step
algorithm steps all slaves from the same inputs and exchanges the outputs
after the step (Jacobi order; cosim/master.py coupling "jacobi")."""

import numpy as np


def run_osp(xml_path, steps: int, outputs: dict) -> dict:
    """Take `steps` base steps; outputs: {instance: [variable, ...]}. Returns
    {"time": t [s], "<instance>.<variable>": samples} at every base step, t = 0 included."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_osp_config_file(str(xml_path))
    observer = CosimObserver.create_time_series()
    ex.add_observer(observer)
    refs = {}
    for inst, names in outputs.items():
        idx = ex.slave_index_from_instance_name(inst)
        by_name = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
        missing = [n for n in names if n not in by_name]
        if missing:
            raise KeyError(f"{inst} has no variable(s) {missing}")
        for n in names:
            refs[f"{inst}.{n}"] = (idx, by_name[n])
            observer.start_time_series(idx, by_name[n], CosimVariableType.REAL)
    if not ex.step(steps):
        from libcosimpy._internal import get_last_error_message

        raise RuntimeError(f"libcosim failed within {steps} steps: {get_last_error_message()}")
    out = {}
    for key, (idx, vr) in refs.items():
        samples, n = [], 0
        times = []
        while True:
            t, _, v = observer.time_series_real_samples(idx, vr, from_step=n, sample_count=4096)
            if not v:
                break
            times += t
            samples += v
            n += len(v)
        out["time"] = np.array(times) * 1e-9
        out[key] = np.array(samples)
    return out
