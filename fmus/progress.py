"""Progress line for long runs: simulated time, wall time, estimated remaining."""

import sys
import time


class Progress:
    def __init__(self, total: float, label: str = "t", unit: str = "s", stream=None, every=0.5):
        self.total, self.label, self.unit = total, label, unit
        self.stream = sys.stderr if stream is None else stream
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()
        self.every, self._last = every, 0.0

    def update(self, done: float, force=False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < self.every:
            return
        self._last = now
        wall = now - self.start
        eta = wall * (self.total - done) / done if done > 0 else float("nan")
        self.stream.write(f"\r{self.label} = {done:.4g}/{self.total:.4g} {self.unit}  "
                          f"wall {wall:.1f} s  remaining ~{eta:.1f} s   ")
        self.stream.flush()

    def note(self, line: str) -> None:
        """One line on the stream now, whether or not it is a terminal (clears the progress line first)."""
        if self.enabled:
            self.stream.write("\r\033[K")
        self.stream.write(f"slosh: {line}\n")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.update(self.total, force=True)
            self.stream.write("\n")
