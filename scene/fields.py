"""Reading one TOML table: types, ranges and unknown keys, each failure a
SceneError that names the field and its allowed range."""

import math

_REQ = object()


class SceneError(ValueError):
    """A scene field is missing, unknown or out of range."""

    def __init__(self, field_name: str, message: str):
        self.field = field_name
        super().__init__(f"{field_name}: {message}")


class Section:
    """Reads one TOML table, checks types and ranges, and rejects unknown keys."""

    def __init__(self, data, path):
        if not isinstance(data, dict):
            raise SceneError(path, f"must be a table, got {type(data).__name__}")
        self.data, self.path, self.used = data, path, set()

    def name(self, key):
        return f"{self.path}.{key}" if self.path else key

    def get(self, key, default=_REQ):
        self.used.add(key)
        if key not in self.data:
            if default is _REQ:
                raise SceneError(self.name(key), "missing (required)")
            return default
        return self.data[key]

    def num(self, key, default=_REQ, lo=None, hi=None, lo_open=True, hi_open=True, rng=None):
        """A finite float in (lo, hi) (bounds open unless lo_open/hi_open is False)."""
        v = self.get(key, default)
        if v is None:
            return None
        rng = rng or range_text(lo, hi, lo_open, hi_open)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise SceneError(self.name(key), f"must be a number {rng}, got {v!r}")
        v = float(v)
        if not math.isfinite(v):
            raise SceneError(self.name(key), f"must be a finite number {rng}, got {v}")
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise SceneError(self.name(key), f"= {v:g} is out of range: allowed {rng}")
        if hi is not None and (v > hi or (hi_open and v == hi)):
            raise SceneError(self.name(key), f"= {v:g} is out of range: allowed {rng}")
        return v

    def integer(self, key, default=_REQ, lo=None, hi=None):
        v = self.get(key, default)
        rng = f"in [{lo}, {hi}]"
        if isinstance(v, bool) or not isinstance(v, int):
            raise SceneError(self.name(key), f"must be an integer {rng}, got {v!r}")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise SceneError(self.name(key), f"= {v} is out of range: allowed {rng}")
        return v

    def boolean(self, key, default=_REQ):
        v = self.get(key, default)
        if not isinstance(v, bool):
            raise SceneError(self.name(key), f"must be true or false, got {v!r}")
        return v

    def text(self, key, default=_REQ):
        v = self.get(key, default)
        if v is not None and not isinstance(v, str):
            raise SceneError(self.name(key), f"must be a string, got {v!r}")
        return v

    def sub(self, key, required=False):
        if key not in self.data and not required:
            self.used.add(key)
            return None
        return Section(self.get(key), self.name(key))

    def finish(self, allowed=None):
        unknown = set(self.data) - self.used - set(allowed or ())
        if unknown:
            known = ", ".join(sorted(self.used | set(allowed or ()))) or "(none)"
            raise SceneError(self.name(sorted(unknown)[0]), f"unknown key; allowed keys here: {known}")


def range_text(lo, hi, lo_open, hi_open):
    if lo is None and hi is None:
        return "(any finite value)"
    left = "(" if lo_open else "["
    right = ")" if hi_open else "]"
    return f"in {left}{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}{right}"

