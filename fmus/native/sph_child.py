"""The child process of the native SPHSloshing FMU (fmus/native/sph_proxy.c):
the FMU's own Python FMU class (the pythonfmu script and the slosh code in
its resources, the same code the in-process SPHSloshing FMU runs), driven
by value over framed requests on standard input and output. Standard
library only until the FMU's code is imported.

    python sph_child.py RESOURCES INSTANCE_NAME HOST_PID

A frame is a 4-byte little-endian length and its bytes. Requests (one byte
of operation, then its body):
  b  build: f64 start time, records (the parameters and inputs); then
     setup_experiment, enter and exit initialization mode
  s  step: f64 t, f64 h, records (the inputs); then do_step(t, h)
  g  save: the FMU state (fmus.archive bytes)
  l  load: the FMU state's bytes
A reply is: u8 status (0 ok, 2 discard, 3 error), u32 count of log lines,
each u8 status, u32 length, UTF-8 text; then for b and l the records of
every variable, for s the f64 seconds the step took here and the records
of every variable but the parameters and inputs, for g the state's bytes.
The first reply, before any request, says whether the FMU's code loaded (if
not, status 3 and why as its body: a missing package, named). Records: u32 count, each
u32 value reference, u8 type (0 real, 1 integer, 2 boolean, 3 string), u32
count n, then n f64, n i32, n i32 or n bytes.

The child leaves when its input ends (the instance was freed) and when its
host is gone (a watcher thread: the parent pid on POSIX, the host's process
handle on Windows), so a killed host leaves no process behind."""

import importlib
import os
import struct
import sys
import threading
import time
import traceback
from pathlib import Path

OK, DISCARD, ERROR = 0, 2, 3
TYPE = {"Real": 0, "Float64": 0, "Integer": 1, "Int32": 1, "Boolean": 2, "String": 3}
CAST = (float, int, bool, str)


def read_exact(fd: int, n: int) -> bytes:
    chunks, left = [], n
    while left:
        chunk = os.read(fd, left)
        if not chunk:
            return b""
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def write_frame(fd: int, data: bytes) -> None:
    view = memoryview(struct.pack("<I", len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def watch_host(pid: int) -> None:
    """Exit at once when the host process is gone (even mid-step)."""
    if os.name == "nt":
        import ctypes

        kernel32 = ctypes.windll.kernel32
        handle = kernel32.OpenProcess(0x00100000, False, pid)  # SYNCHRONIZE

        def wait():
            kernel32.WaitForSingleObject(handle, 0xFFFFFFFF)
            os._exit(0)
    else:
        def wait():
            while os.getppid() == pid:
                time.sleep(0.2)
            os._exit(0)
    threading.Thread(target=wait, daemon=True).start()


def new_slave(resources: str, name: str):
    """An instance of the FMU's class, loaded as pythonfmu loads it: the
    script named by resources/slavemodule.txt, with resources on sys.path."""
    sys.path.insert(0, resources)
    module = importlib.import_module((Path(resources) / "slavemodule.txt").read_text().strip())
    cls = next(c for c in vars(module).values()
               if isinstance(c, type) and c.__module__ == module.__name__ and hasattr(c, "_get_fmu_state"))
    return cls(instance_name=name, resources=resources, visible=False)


class Driver:
    """The slave and its variables by value reference."""

    def __init__(self, slave):
        self.slave = slave
        self.vars = [(vr, TYPE[type(v).__name__], v) for vr, v in slave.vars.items()]
        self.by_ref = {(vr, t): v for vr, t, v in self.vars}
        # what a step can change: every variable but the parameters and the inputs
        self.changing = [x for x in self.vars if x[2].causality.name not in ("parameter", "input")]

    def logs(self) -> bytes:
        queue = self.slave.log_queue
        out = [struct.pack("<I", len(queue))]
        for m in queue:
            text = str(m.msg).encode("utf-8", "replace")
            out.append(struct.pack("<BI", int(getattr(m.status, "value", m.status)), len(text)) + text)
        queue.clear()
        return b"".join(out)

    def records(self, variables=None) -> bytes:
        variables = self.vars if variables is None else variables
        out = [struct.pack("<I", len(variables))]
        for vr, t, v in variables:
            value = v.getter()
            if t == 3:
                data = str(value).encode("utf-8")
                out.append(struct.pack("<IBI", vr, t, len(data)) + data)
            elif t == 0:
                values = [float(x) for x in value] if hasattr(value, "__len__") else [float(value)]
                out.append(struct.pack(f"<IBI{len(values)}d", vr, t, len(values), *values))
            else:
                out.append(struct.pack("<IBIi", vr, t, 1, int(value)))
        return b"".join(out)

    def set_records(self, data: bytes, at: int) -> None:
        (count,) = struct.unpack_from("<I", data, at)
        at += 4
        for _ in range(count):
            vr, t, n = struct.unpack_from("<IBI", data, at)
            at += 9
            if t == 3:
                value = data[at:at + n].decode("utf-8")
                at += n
            else:
                fmt = "d" if t == 0 else "i"
                values = struct.unpack_from(f"<{n}{fmt}", data, at)
                at += 8 * n if t == 0 else 4 * n
                value = CAST[t](values[0])
            self.by_ref[vr, t].setter(value)

    def build(self, data: bytes) -> tuple:
        (start,) = struct.unpack_from("<d", data, 1)
        self.set_records(data, 9)
        s = self.slave
        s.setup_experiment(start) if s.API.VERSION == 3 else s.setup_experiment(start, None, None)
        s.enter_initialization_mode()
        s.exit_initialization_mode()
        return (ERROR if s._refusal is not None else OK), self.records()

    def step(self, data: bytes) -> tuple:
        t, h = struct.unpack_from("<dd", data, 1)
        self.set_records(data, 17)
        began = time.perf_counter()
        ok = self.slave.do_step(t, h)
        took = time.perf_counter() - began
        return (OK if ok else DISCARD), struct.pack("<d", took) + self.records(self.changing)

    def save(self, data: bytes) -> tuple:
        s = self.slave
        return OK, s._fmu_state_to_bytes(s._get_fmu_state())

    def load(self, data: bytes) -> tuple:
        s = self.slave
        before = s._refusal
        s._set_fmu_state(s._fmu_state_from_bytes(data[1:]))
        return (ERROR if s._refusal is not None and s._refusal is not before else OK), self.records()


def main() -> int:
    resources, name, host = sys.argv[1], sys.argv[2], int(sys.argv[3])
    fd_in, fd_out = os.dup(0), os.dup(1)
    os.dup2(2, 1)  # a stray print goes to the stderr file, never into the replies
    sys.stdout = sys.stderr
    watch_host(host)
    os.environ["SLOSH_FMU_ECHO"] = "0"  # the native layer writes the error lines on the host's stderr
    try:
        driver = Driver(new_slave(resources, name))
    except Exception as exc:
        text = str(exc) if isinstance(exc, ImportError) else traceback.format_exc(limit=4)
        write_frame(fd_out, struct.pack("<BI", ERROR, 0) + text.strip().encode())  # the C layer logs it
        return 1
    write_frame(fd_out, struct.pack("<BI", OK, 0))
    ops = {b"b": driver.build, b"s": driver.step, b"g": driver.save, b"l": driver.load}
    while True:
        head = read_exact(fd_in, 4)
        if not head:
            return 0  # the instance was freed
        data = read_exact(fd_in, struct.unpack("<I", head)[0])
        try:
            status, body = ops[data[:1]](data)
        except Exception:
            driver.slave.log(f"the SPH child failed: {traceback.format_exc(limit=4)}")
            driver.slave.log_queue[-1].status = ERROR
            status, body = ERROR, b""
        write_frame(fd_out, struct.pack("<B", status) + driver.logs() + body)


if __name__ == "__main__":
    sys.exit(main())
