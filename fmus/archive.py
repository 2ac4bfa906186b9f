"""Serialization without pickle of nested dicts holding numpy arrays and
JSON values: the FMU states (fmus.adapter), the master's checkpoints and
the sweep states (studies.rao) use this one format."""

import io
import json
import os
from pathlib import Path

import numpy as np


def pack(tree: dict) -> bytes:
    """Nested dict of arrays and JSON values -> bytes (arrays into an .npz archive, the rest as JSON)."""
    arrays = {}

    def encode(node):
        if isinstance(node, dict):
            return {k: encode(v) for k, v in node.items()}
        if isinstance(node, np.ndarray):
            key = f"a{len(arrays)}"
            arrays[key] = node
            return {"__array__": key}
        if isinstance(node, np.generic):
            return node.item()
        return node

    meta = json.dumps(encode(tree)).encode("utf-8")
    buf = io.BytesIO()
    np.savez(buf, __meta__=np.frombuffer(meta, dtype=np.uint8), **arrays)
    return buf.getvalue()


def unpack(data: bytes) -> dict:
    """Inverse of pack (never unpickles)."""
    with np.load(io.BytesIO(bytes(data)), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}

    def decode(node):
        if isinstance(node, dict):
            if set(node) == {"__array__"}:
                return arrays[node["__array__"]].copy()
            return {k: decode(v) for k, v in node.items()}
        return node

    return decode(json.loads(arrays.pop("__meta__").tobytes().decode("utf-8")))


def write_atomic(path, data: bytes) -> None:
    """Write bytes to path through a temporary file and a rename (fsynced)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def flatten(d: dict, prefix="") -> dict:
    """Nested dict -> {'a.b.c': value}."""
    out = {}
    for key, value in d.items():
        if isinstance(value, dict):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[prefix + key] = value
    return out
