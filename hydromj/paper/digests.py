"""Bit-for-bit digests of the paper's runs: what "the paper's variant runs what it ran before"
means, checked by the tests and kept in ``docs/digests.json`` by
``python scripts/write_digests.py``.

The bits hold for the same versions of MuJoCo, NumPy, SciPy and numba on any thread count,
not across them (a patch release of MuJoCo rounds differently), so the file keys each set of
digests by the versions that made them (:func:`versions_key`)."""

from __future__ import annotations

import hashlib
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hydromj.paper.experiments import SPECS_DIR
from hydromj.sim.machine_traces import flat_names
from hydromj.versions import versions

if TYPE_CHECKING:
    from hydromj.sim.recorder import Result

DIGEST_RUNS = (("contact_cycloid", "torsional_wall"), ("step_zeta_0.6", "free_space"))
"""The paper's runs digested (the spec's name, its scene), 0.8 s each, on the shipped folded
elbow and on the tendon elbow (the rotor a MuJoCo body, the shaft a tendon)."""
DIGEST_DURATION_S = 0.8
"""How long each digested run is [s]."""
NUMERIC_VERSIONS = ("mujoco", "numpy", "scipy", "numba")
"""The distributions whose versions a digest holds for."""


def versions_key() -> str:
    """The versions the digests of this process hold for: ``mujoco 4.2.0, numpy 2.4.6, ...``."""
    found = versions()
    return ", ".join(f"{name} {found[name]}" for name in NUMERIC_VERSIONS)


def traces_digest(result: Result) -> str:
    """A digest of every trace of ``result``, names and bits [32 hex digits]. A trace with a
    flat name (the elbow's ``theta_rad``, which the run keeps as ``joint/elbow/actual_rad``)
    is digested under it: what the paper's runs are known by, so the one vocabulary's names
    move no digest, and a digest that moves is a bit that moved."""
    flat = flat_names(result.aliases)
    digest = hashlib.sha256()
    for name in sorted(result.traces, key=lambda n: flat.get(n, n)):
        digest.update(flat.get(name, name).encode())
        digest.update(np.ascontiguousarray(result.traces[name]).tobytes())
    return digest.hexdigest()[:32]


def paper_digests() -> dict[str, str]:
    """``{"NAME/folded": digest, "NAME/tendon": digest}`` for every run of
    :data:`DIGEST_RUNS`, the paper variant, as this process computes them now."""
    from hydromj.batch import run_one
    from hydromj.environments.builder import DEFAULT_MODEL, write_scene
    from hydromj.sim import load_scene
    from hydromj.spec import RunSpec

    found = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, scene in DIGEST_RUNS:
            spec = RunSpec.from_toml(SPECS_DIR / f"{name}.toml")
            spec = spec.with_changes({"run.duration_s": DIGEST_DURATION_S})
            found[f"{name}/folded"] = traces_digest(run_one(spec))
            tendon = write_scene(
                load_scene(scene).environment,
                Path(folder) / f"{name}_tendon.xml",
                model=DEFAULT_MODEL.parent / "elbow_tendon.xml",
            )
            on_tendon = RunSpec.from_dict({**spec.to_dict(), "scene": str(tendon)})
            found[f"{name}/tendon"] = traces_digest(run_one(on_tendon))
    return found
