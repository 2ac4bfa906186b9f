"""The Dask client of the studies (the sweeps of studies.rao, the maps of
studies.tank_design): a local cluster of single-threaded worker processes,
or a running scheduler by its address."""

import os
import signal
from contextlib import contextmanager


@contextmanager
def dask_client(scheduler: str, n_workers: int):
    """A dask.distributed Client: scheduler "local" starts a LocalCluster of
    n_workers processes (one thread each) whose workers ignore SIGINT (a
    Ctrl-C reaches the whole process group; the study decides) and log at
    error level only; any other value is a scheduler's address. The client
    and the local cluster are closed on the way out."""
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler == "local":
        # inherited by the spawned workers: SIGINT ignored, Dask's own log at error level only
        # (a cancelled point is not a warning here)
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        env = os.environ.get("DASK_LOGGING__DISTRIBUTED")
        os.environ["DASK_LOGGING__DISTRIBUTED"] = "error"
        try:
            # the scheduler's HTTP server on a free local port: with None it takes 8787, and a second study on
            # the machine warned that the port was in use
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                                   dashboard_address="127.0.0.1:0")
        finally:
            signal.signal(signal.SIGINT, previous)
            if env is None:
                del os.environ["DASK_LOGGING__DISTRIBUTED"]
            else:
                os.environ["DASK_LOGGING__DISTRIBUTED"] = env
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
