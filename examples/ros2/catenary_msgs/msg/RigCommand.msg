# Actuator command, emulator -> rig, once per cycle (catenary's RigCommand).
# Topic: <namespace>/pantograph_<i>/command, QoS sensor data (best effort, keep last 5).
uint32 CW_HEIGHT=1                  # track cw_height_m / cw_velocity_mps
uint32 CONTACT_FORCE=2              # track contact_force_n
uint64 seq                          # sender's sequence number, +1 per message
uint64 timestamp_ns                 # sender's clock (CLOCK_MONOTONIC), nanoseconds
uint32 status                       # same bits as RigMeasurement.status
uint32 pantograph
uint32 mode                         # CW_HEIGHT or CONTACT_FORCE
float64 cw_height_m
float64 cw_velocity_mps
float64 contact_force_n
