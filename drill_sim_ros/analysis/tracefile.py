"""Save and load a decimated time series as .npz: one array per sample field, plus the
parameters and scenario as JSON."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np

from ..model.layout import SAMPLE_FIELDS
from ..model.run import Trace

FORMAT = "drill_sim_ros.trace/1"


def save_trace(path: Path, trace: Trace, metadata: dict[str, Any] | None = None,
               overwrite: bool = False) -> Path:
    """Write `trace` to `path` (.npz appended if missing). Refuses to replace an existing file
    unless `overwrite`."""
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_suffix(path.suffix + ".npz")
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path} exists; choose another --out or pass --force")
    meta = {"format": FORMAT, "params": dataclasses.asdict(trace.params),
            "status": trace.result.status, "message": trace.result.message,
            "wall_time_s": trace.wall_time, **(metadata or {})}
    arrays = {name: trace.data[:, i] for i, name in enumerate(SAMPLE_FIELDS)}
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as fh:
        np.savez_compressed(fh, metadata=np.array(json.dumps(meta)), **arrays)
    return path


def load_trace(path: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The arrays by field name and the metadata of a file written by `save_trace`."""
    try:
        with np.load(Path(path), allow_pickle=False) as npz:
            meta = json.loads(str(npz["metadata"]))
            arrays = {name: npz[name] for name in npz.files if name != "metadata"}
    except (OSError, KeyError, ValueError) as exc:
        raise ValueError(f"{path}: not a drill_sim_ros trace file ({exc})") from None
    if meta.get("format") != FORMAT:
        raise ValueError(f"{path}: unknown trace format {meta.get('format')!r}")
    return arrays, meta
