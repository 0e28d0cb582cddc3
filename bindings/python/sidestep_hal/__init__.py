"""sidestep_hal: a HAL client for the sidestep controller.

- ``sidestep_msgs`` (a top-level module of this package): the wire messages as
  ctypes structures, checked against the Rust layout.
- ``sidestep_hal.channels``: every service and the settings its openers must use.
- ``sidestep_hal.client``: ``HalNode`` and its typed ports.
"""

import sidestep_msgs as msgs
from sidestep_msgs import FAULT_FLAGS, fault_names

from . import channels
from .client import (HalNode, LatestReader, Publisher, QueueReader, SnapshotPublisher,
                     check_target, fresh_publisher_epoch, monotonic_ns)

#: The iceoryx2 version the Rust crate is built with; other versions refuse each other.
ICEORYX2_VERSION = "0.9.3"

__all__ = ["msgs", "channels", "HalNode", "Publisher", "SnapshotPublisher", "LatestReader",
           "QueueReader", "check_target", "fresh_publisher_epoch", "monotonic_ns",
           "FAULT_FLAGS", "fault_names", "ICEORYX2_VERSION"]
