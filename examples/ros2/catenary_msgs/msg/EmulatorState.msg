# The emulator's lifecycle state, published on every change on <ns>/state (latched:
# reliable, transient local, keep last 1).
uint64 cycle        # loop cycle of the change
string state        # configured, armed, running, safe, fault, stopped
string reason       # none, stale, late, link_degraded, non_finite_input, implausible_input,
                    # rig_fault, model_divergence, end_of_run, operator,
                    # active_interface, no_rig
