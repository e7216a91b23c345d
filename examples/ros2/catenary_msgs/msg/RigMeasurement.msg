# Pantograph-head measurement, rig -> emulator, once per cycle (catenary's RigMeasurement).
# Topic: <namespace>/pantograph_<i>/measurement, QoS sensor data (best effort, keep last 5).
uint64 seq                          # sender's sequence number, +1 per message
uint64 timestamp_ns                 # sender's clock (CLOCK_MONOTONIC), nanoseconds
uint32 status                       # bits: 1 VALID, 2 ESTOP, 4 ACTUATOR_FAULT, 8 SATURATED,
                                    # 16 SENSOR_FAULT, 32 FORCE_LIMIT, 64 LINK_DEGRADED, 128 NOT_READY
uint32 pantograph                   # pantograph index on the rig
float64 head_displacement_m         # head displacement from its static height, positive up
float64 head_velocity_mps
float64 contact_force_n
float64 actuator_position_m
float64 actuator_acceleration_mps2
