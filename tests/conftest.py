"""Every test leaves the callback hub as it found it: no model still served, and MuJoCo's
actuator callbacks either unset or the hub's own (they are installed once and never swapped:
a test that replaced them would break every later simulation)."""

import gc

import hydromj  # noqa: F401  (first: it picks MuJoCo's GL backend, read once at mujoco's import)

# isort: split
import mujoco
import pytest

from hydromj.bridge import HUB


@pytest.fixture(autouse=True)
def hub_left_clean():
    yield
    gc.collect()  # simulations a test dropped without closing unregister here
    assert HUB.served_models == 0, "a simulation is still registered with the callback hub"
    assert mujoco.get_mjcb_act_dyn() is None or HUB.is_installed(), (
        "MuJoCo's actuator callbacks were replaced"
    )
