//! [`Supervisor`]: watches the rig's data every cycle and decides when the emulator must leave
//! `Running` for the safe state or the fault state.
//!
//! Checks, per cycle and in this order: the link closed or silent for `stale_after_cycles`
//! (→ safe, `Stale`); the freshest measurement older than `max_input_age_cycles` periods on the
//! shared clock, counted from the previous cycle so that our own overruns do not count (→ safe,
//! `Late`); sequence anomalies (duplicates, reordered, gaps) above the
//! budget of a leaky bucket of `anomaly_window_cycles` (→ safe, `LinkDegraded`); any frame
//! rejected for a non-finite value (→ fault); a measured force or head displacement outside
//! its plausible range (→ fault); rig status ESTOP / ACTUATOR_FAULT / SENSOR_FAULT (→ fault).
//!
//! The emulator adds one check of the coupling itself (it needs the model's side): the
//! interface created more than `max_created_power_w` over the last `created_power_window_s`
//! (→ safe, `ActiveInterface`; [`super::energy::CreatedPowerWatch`]).

use super::lifecycle::Reason;
use catenary_bridges::{LinkStats, Poll, RigMeasurement, StatusFlags};

/// Supervisor thresholds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupervisorConfig {
    /// Cycles without fresh rig data before the safe state.
    pub stale_after_cycles: u64,
    /// Largest age of the freshest measurement, in periods (0 disables: the rig's timestamps
    /// are then not on the emulator's clock).
    pub max_input_age_cycles: u64,
    /// Window of the sequence-anomaly bucket \[cycles\].
    pub anomaly_window_cycles: u64,
    /// Anomalies allowed within the window.
    pub max_anomalies_per_window: f64,
    /// Largest plausible magnitude of a measured contact force \[N\].
    pub input_force_max_n: f64,
    /// Largest plausible magnitude of a measured head displacement \[m\].
    pub input_head_displacement_max_m: f64,
    /// Largest CW displacement of the model before it counts as diverged \[m\].
    pub divergence_limit_m: f64,
    /// Speed of the ramp to the safe CW height [m/s].
    pub safe_ramp_mps: f64,
    /// Rate of the ramp to the safe force [N/s].
    pub safe_ramp_n_per_s: f64,
    /// Largest power the interface may create (−Δ(rig − model energy) over the window) before
    /// the safe state \[W\]; 0 disables the check.
    pub max_created_power_w: f64,
    /// Window of the created power \[s\].
    pub created_power_window_s: f64,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self {
            stale_after_cycles: 10,
            max_input_age_cycles: 20,
            anomaly_window_cycles: 200,
            max_anomalies_per_window: 20.0,
            input_force_max_n: 1000.0,
            input_head_displacement_max_m: 0.3,
            divergence_limit_m: 0.5,
            safe_ramp_mps: 0.05,
            safe_ramp_n_per_s: 200.0,
            // docs/hil.md, "How much delay the coupling takes": stable runs of the EN 50318
            // and Beijing–Tianjin cases create at most 57 W over 0.25 s, unstable ones
            // 190–300 W within a second or two.
            max_created_power_w: 150.0,
            created_power_window_s: 0.25,
        }
    }
}

impl SupervisorConfig {
    /// Checks every threshold; the message names the key.
    ///
    /// # Errors
    /// The offending key and what was expected.
    pub fn validate(&self) -> Result<(), String> {
        if self.stale_after_cycles == 0 {
            return Err("supervisor.stale_after_cycles = 0: expected ≥ 1".into());
        }
        if self.anomaly_window_cycles == 0 {
            return Err("supervisor.anomaly_window_cycles = 0: expected ≥ 1".into());
        }
        for (k, v) in [
            ("max_anomalies_per_window", self.max_anomalies_per_window),
            ("input_force_max_n", self.input_force_max_n),
            (
                "input_head_displacement_max_m",
                self.input_head_displacement_max_m,
            ),
            ("divergence_limit_m", self.divergence_limit_m),
            ("safe_ramp_mps", self.safe_ramp_mps),
            ("safe_ramp_n_per_s", self.safe_ramp_n_per_s),
            ("created_power_window_s", self.created_power_window_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("supervisor.{k} = {v}: expected a finite value > 0"));
            }
        }
        let p = self.max_created_power_w;
        if !(p.is_finite() && p >= 0.0) {
            return Err(format!(
                "supervisor.max_created_power_w = {p}: expected a finite value ≥ 0 (0 disables)"
            ));
        }
        Ok(())
    }
}

/// What the supervisor makes of one cycle's input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// A fresh, plausible measurement.
    Fresh(RigMeasurement),
    /// Nothing new this cycle, not yet stale: hold the last input.
    Hold,
    /// Leave `Running`: to the safe state (`fault == false`) or the fault state.
    Trip {
        /// The reason.
        reason: Reason,
        /// Fault (true) or safe state (false).
        fault: bool,
    },
}

/// Per-channel supervisor state.
#[derive(Debug, Clone, Copy)]
pub struct Supervisor {
    config: SupervisorConfig,
    period_ns: u64,
    last: LinkStats,
    bucket: f64,
    silent_cycles: u64,
    last_now_ns: Option<u64>,
}

impl Supervisor {
    /// A supervisor for a loop of `period_ns`.
    pub fn new(config: SupervisorConfig, period_ns: u64) -> Self {
        Self {
            config,
            period_ns,
            last: LinkStats::default(),
            bucket: 0.0,
            silent_cycles: 0,
            last_now_ns: None,
        }
    }

    /// The thresholds.
    pub fn config(&self) -> &SupervisorConfig {
        &self.config
    }

    /// Sequence-anomaly bucket level.
    pub fn anomaly_level(&self) -> f64 {
        self.bucket
    }

    /// Forgets the link counters seen so far (call when arming, so earlier anomalies do not
    /// count).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn rebase(&mut self, stats: LinkStats) {
        self.last = stats;
        self.bucket = 0.0;
        self.silent_cycles = 0;
    }

    /// Judges one cycle: the poll result, the link's counters after it, and the time now.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn judge(&mut self, now_ns: u64, poll: &Poll<RigMeasurement>, stats: LinkStats) -> Verdict {
        let c = self.config;
        // The age of a measurement is taken at the previous cycle, which the rig answered: our
        // own overruns (skipped periods) are not the link's delay.
        let reference_ns = self.last_now_ns.replace(now_ns).unwrap_or(now_ns);
        let non_finite = stats.rejected.non_finite
            - self.last.rejected.non_finite.min(stats.rejected.non_finite);
        let anomalies = (stats.duplicates + stats.out_of_order + stats.gaps)
            .saturating_sub(self.last.duplicates + self.last.out_of_order + self.last.gaps);
        self.last = stats;
        let w = c.anomaly_window_cycles as f64;
        self.bucket = self.bucket * (1.0 - 1.0 / w) + anomalies as f64;
        if non_finite > 0 {
            return Verdict::Trip {
                reason: Reason::NonFiniteInput,
                fault: true,
            };
        }
        let m = match poll {
            Poll::Closed => {
                return Verdict::Trip {
                    reason: Reason::Stale,
                    fault: false,
                };
            }
            Poll::Empty { .. } => {
                self.silent_cycles += 1;
                if self.silent_cycles >= c.stale_after_cycles {
                    return Verdict::Trip {
                        reason: Reason::Stale,
                        fault: false,
                    };
                }
                None
            }
            Poll::Ready(r) => Some(r.msg),
        };
        if self.bucket > c.max_anomalies_per_window {
            return Verdict::Trip {
                reason: Reason::LinkDegraded,
                fault: false,
            };
        }
        let Some(m) = m else {
            return Verdict::Hold;
        };
        if m.status.intersects(
            StatusFlags::ESTOP | StatusFlags::ACTUATOR_FAULT | StatusFlags::SENSOR_FAULT,
        ) {
            return Verdict::Trip {
                reason: Reason::RigFault,
                fault: true,
            };
        }
        let finite = m.contact_force_n.is_finite() && m.head_displacement_m.is_finite();
        if !finite
            || m.contact_force_n.abs() > c.input_force_max_n
            || m.head_displacement_m.abs() > c.input_head_displacement_max_m
        {
            return Verdict::Trip {
                reason: if finite {
                    Reason::ImplausibleInput
                } else {
                    Reason::NonFiniteInput
                },
                fault: true,
            };
        }
        if c.max_input_age_cycles > 0
            && reference_ns.saturating_sub(m.timestamp_ns) > c.max_input_age_cycles * self.period_ns
        {
            // Fresh by sequence, but old: a delayed link.
            return Verdict::Trip {
                reason: Reason::Late,
                fault: false,
            };
        }
        if !m.status.contains(StatusFlags::VALID) || m.status.contains(StatusFlags::NOT_READY) {
            // The rig does not vouch for these values: as silence.
            self.silent_cycles += 1;
            if self.silent_cycles >= c.stale_after_cycles {
                return Verdict::Trip {
                    reason: Reason::Stale,
                    fault: false,
                };
            }
            return Verdict::Hold;
        }
        self.silent_cycles = 0;
        Verdict::Fresh(m)
    }
}
