"""The serial buses' defaults: one home for the baud rates, actuator IDs and reply timeouts.

The drivers, their emulators, the hardware backend and the `hw` commands all
start from these (docs/hardware.md):

- the MightyZap actuators share one RS-485 bus at 57600 bps (their factory
  setting), IDs 1..6 in thesis leg order (ID i drives leg i);
- the RFT80 F/T sensor has its own UART at 115200 bps (its factory setting).
"""

from __future__ import annotations

ACTUATOR_BAUD = 57600           # MightyZap RS-485 bus [bps]
SENSOR_BAUD = 115200            # RFT80 UART [bps]
ACTUATOR_IDS: tuple[int, ...] = (1, 2, 3, 4, 5, 6)   # leg i is driven by ACTUATOR_IDS[i]
ACTUATOR_IDS_TEXT = "1-6"       # ACTUATOR_IDS as the `hw` commands' --ids takes it
ACTUATOR_TIMEOUT_S = 0.05       # a MightyZap reply [s]
SENSOR_TIMEOUT_S = 0.1          # an RFT80 reply [s]
PORT_TIMEOUT_S = 0.05           # a serial read without a protocol of its own [s]
