"""Confines Cyclone DDS to the loopback interface, for the ROS 2 peers of the tests.

Import this before `cyclonedds`: when CYCLONEDDS_URI is unset it is set to `lo` only
(multicast on lo, unicast discovery to 127.0.0.1), so no DDS packet leaves the machine.
"""

import os

LOOPBACK_ONLY = (
    "<CycloneDDS><Domain id='any'><General><Interfaces>"
    "<NetworkInterface name='lo' multicast='true'/></Interfaces>"
    "<AllowMulticast>true</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<Peers><Peer address='127.0.0.1'/></Peers></Discovery></Domain></CycloneDDS>"
)
os.environ.setdefault("CYCLONEDDS_URI", LOOPBACK_ONLY)
