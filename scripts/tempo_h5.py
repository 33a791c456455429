"""Shared by the plot scripts: open a tempo recording with a clear one-line error, list its demonstrations
in natural order (demo_2 before demo_10)."""
import os
import sys

import h5py


def open_recording(path, tool):
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        sys.exit(f"{tool}: {path}: cannot open: {e}")
    if f.attrs.get("tempo_kind") != "recording":
        f.close()
        sys.exit(f"{tool}: {path}: /tempo_kind: expected a tempo recording")
    return f


def demo_names(f, tool, wanted=None):
    names = sorted(f["data"].keys(), key=lambda s: int(s.split("_")[-1]))
    for name in wanted or []:
        if name not in names:
            sys.exit(f"{tool}: {os.path.basename(f.filename)}: /data/{name}: no such demonstration")
    return list(wanted) if wanted else names
