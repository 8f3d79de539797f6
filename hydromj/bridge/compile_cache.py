"""What the numba caches of the compiled modules in ``bridge/`` are keyed on beyond their
sources, whether a cache will load, and the MuJoCo library they call into.

Below the hub and every compiled module: the compiled modules check their cache against
these stamps when they are imported, and the hub asks them before a compile, so neither
imports the other.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import mujoco

from hydromj.bridge import blocks
from hydromj.bridge.structs import struct_layout


def callbacks_cache_stamp() -> str:
    """What the native callbacks' numba cache is keyed on beyond their sources: this MuJoCo
    build's struct offsets and the block layout, compiled in as constants."""
    layout = struct_layout()
    sources = (
        Path(blocks.__file__).read_bytes()
        + Path(blocks.__file__).with_name("chain.py").read_bytes()
        + Path(blocks.__file__).with_name("circuit_blocks.py").read_bytes()
        + Path(blocks.__file__).with_name("pointers.py").read_bytes()
    )
    digest = hashlib.sha256(sources).hexdigest()[:16]
    return f"layout {layout.describe() if layout else None} blocks {digest}"


def loop_cache_stamp() -> str:
    """What the compiled tick loop's numba cache is keyed on beyond the hydraulics' sources:
    the control functions it inlines, the pointer readers and this build's offsets."""
    from hydromj.bridge.structs import loop_layout
    from hydromj.control import (
        base,
        feedback,
        impedance_filter,
        impedance_tick,
        pd_servo,
        reduced_model,
        second_order,
        trajectories,
    )

    layout = loop_layout()
    digest = hashlib.sha256()
    for module in (base, feedback, impedance_filter, impedance_tick, pd_servo, reduced_model):
        digest.update(Path(module.__file__).read_bytes())
    for module in (second_order, trajectories):
        digest.update(Path(module.__file__).read_bytes())
    for name in ("pointers.py", "mujoco_c.py", "readings.py", "constraint_rows.py"):
        digest.update(Path(__file__).with_name(name).read_bytes())
    return f"loop {layout.describe() if layout else None} {digest.hexdigest()[:16]}"


def kinematics_cache_stamp() -> str:
    """What the compiled pose kernel's cache is keyed on beyond its source: the C
    declarations it calls and the MuJoCo build."""
    declarations = Path(__file__).with_name("mujoco_c.py").read_bytes()
    return f"kinematics {mujoco.__version__} {hashlib.sha256(declarations).hexdigest()[:16]}"


def cache_is_fresh(module: str, functions: tuple[str, ...], stamp: str) -> bool:
    """Whether ``functions`` of the compiled module ``module`` of this package (a file name
    in ``bridge/``) will load from numba's cache under ``stamp``."""
    from hydromj.hydraulics import compiled

    path = str(Path(__file__).with_name(module))
    return compiled.cache_is_fresh(path, functions, stamp)


def library_path() -> str:
    """The wheel's MuJoCo library, the one the bindings loaded."""
    return os.path.join(os.path.dirname(mujoco.__file__), f"libmujoco.so.{mujoco.__version__}")
