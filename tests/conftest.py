"""Every test leaves the callback hub as it found it: no model still served, MuJoCo's
callbacks removed (a simulation left registered would keep MuJoCo's process-global
callbacks pointing at it)."""

import gc

import mujoco
import pytest

from hydromj.bridge import HUB


@pytest.fixture(autouse=True)
def hub_left_clean():
    yield
    gc.collect()  # simulations a test dropped without closing unregister here
    assert HUB.served_models == 0, "a simulation is still registered with the callback hub"
    assert mujoco.get_mjcb_act_dyn() is None, "MuJoCo's actuator callbacks are still set"
