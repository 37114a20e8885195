"""JSON-safe plain data: numpy scalars and arrays to Python, non-finite floats to ``None``."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["clean"]


def clean(obj):
    """A JSON-safe copy of ``obj``: dict keys as str, numpy -> Python, non-finite floats -> ``None``."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj
