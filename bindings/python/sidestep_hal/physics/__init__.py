"""COMAN in MuJoCo for the MuJoCo HAL (``sidestep_hal.mujoco_hal``): the config
files (``config``), the two compiled models (``model``: physics and judge), the
harness (``harness``), one simulated robot (``sim``), the log (``log``) and
checks without IPC (``selftest``). Needs the ``[mujoco]`` extra."""
