"""The columns of an impedance-controlled vane's index row, as the compiled machine loop
(:mod:`hydromj.bridge.machine_ticks`) reads it and
:meth:`~hydromj.sim.machine_control.MachineControllers.vane_rows` writes it: its branch, its
hinge's qpos and dof addresses, its trajectory's and desired torque's kind codes. A module of
its own, so the run can size the rows without importing (and so compiling) the loop."""

V_BRANCH, V_QPOS, V_DOF, V_TRAJECTORY, V_TORQUE, V_SIZE = range(6)
