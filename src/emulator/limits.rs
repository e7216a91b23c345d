//! [`CommandLimiter`]: every command leaves through it, so the rig is never commanded outside
//! its limits (position, velocity, acceleration of a position command; range and rate of a
//! force command).

/// Limits on what the emulator may command, in the rig's absolute coordinates.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandLimits {
    /// Lowest commanded CW height \[m\].
    pub cw_height_min_m: f64,
    /// Highest commanded CW height \[m\].
    pub cw_height_max_m: f64,
    /// Largest commanded vertical speed [m/s].
    pub velocity_max_mps: f64,
    /// Largest commanded vertical acceleration [m/s²].
    pub acceleration_max_mps2: f64,
    /// Largest commanded contact force (displacement-in causality) \[N\]; the lowest is 0.
    pub force_max_n: f64,
    /// Largest rate of change of a commanded force [N/s].
    pub force_rate_max_n_per_s: f64,
}

impl CommandLimits {
    /// Checks the limits are ordered, finite and positive; the message names the key.
    ///
    /// # Errors
    /// The offending key and what was expected.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("velocity_max_mps", self.velocity_max_mps),
            ("acceleration_max_mps2", self.acceleration_max_mps2),
            ("force_max_n", self.force_max_n),
            ("force_rate_max_n_per_s", self.force_rate_max_n_per_s),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("limits.{k} = {v}: expected a finite value > 0"));
            }
        }
        if !(self.cw_height_min_m.is_finite()
            && self.cw_height_max_m.is_finite()
            && self.cw_height_min_m < self.cw_height_max_m)
        {
            return Err(format!(
                "limits.cw_height_min_m = {} and cw_height_max_m = {}: expected finite, min < max",
                self.cw_height_min_m, self.cw_height_max_m
            ));
        }
        Ok(())
    }
}

/// What the limiter did to one command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Clipped {
    /// The position (or force) range was hit.
    pub range: bool,
    /// The velocity (or force rate) limit was hit.
    pub rate: bool,
    /// The acceleration limit was hit.
    pub acceleration: bool,
}

impl Clipped {
    /// Any limit was hit.
    pub fn any(self) -> bool {
        self.range || self.rate || self.acceleration
    }
}

/// Shapes position commands to the limits: a command is clipped to the stroke, its change per
/// cycle to `velocity_max·dt`, and the change of that change to `acceleration_max·dt²`, in this
/// order of priority (the range always holds). The velocity sent with it is the limited one.
///
/// A command within the limits passes unchanged. One that the acceleration limit cannot reach
/// this cycle is approached along the braking curve: the velocity steers toward the wanted
/// signal's own velocity plus the relative speed from which the limit can still stop at it
/// (√(2a|e|), discretised), so that catching up does not overshoot. The earlier limiter steered
/// toward e/dt, the speed that would reach it in one cycle; clipped in many cycles in a row it
/// overshot and rang, and at 5 kHz against the reference rig that made the force-in loop ring
/// or fault for some draws of the load-cell noise (docs/hil.md, "The command limiter catches up
/// along the braking curve").
#[derive(Debug, Clone, Copy)]
pub struct CommandLimiter {
    limits: CommandLimits,
    dt_s: f64,
    last: Option<(f64, f64)>,
    last_wanted: Option<f64>,
    /// The last commands were held back by the acceleration limit and have not caught up.
    catching_up: bool,
}

impl CommandLimiter {
    /// A limiter for cycles of `dt_s`.
    pub fn new(limits: CommandLimits, dt_s: f64) -> Self {
        Self {
            limits,
            dt_s,
            last: None,
            last_wanted: None,
            catching_up: false,
        }
    }

    /// The limits.
    pub fn limits(&self) -> &CommandLimits {
        &self.limits
    }

    /// Starts from `value` at rest (no rate limit on the first command after a reset).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn reset(&mut self, value: f64) {
        self.last = Some((value, 0.0));
        self.last_wanted = None;
        self.catching_up = false;
    }

    /// The limited position command and its velocity for a wanted position.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn position(&mut self, wanted_m: f64) -> (f64, f64, Clipped) {
        let l = self.limits;
        let mut c = Clipped::default();
        let mut y = wanted_m;
        if !y.is_finite() {
            // Never forward a non-finite command: hold.
            y = self.last.map_or(l.cw_height_min_m, |(p, _)| p);
            c.range = true;
        }
        let (y_prev, v_prev) = self
            .last
            .unwrap_or((y.clamp(l.cw_height_min_m, l.cw_height_max_m), 0.0));
        let dt = self.dt_s;
        // The velocity that reaches the wanted value this cycle.
        let v_reach = (y - y_prev) / dt;
        let mut v = v_reach;
        let dv_max = l.acceleration_max_mps2 * dt;
        // The wanted signal's own velocity (0 on the first command after a reset).
        let v_wanted = self.last_wanted.map_or(0.0, |w| (y - w) / dt);
        self.last_wanted = Some(y);
        if self.catching_up || (v_reach - v_prev).abs() > dv_max {
            // Out of reach: steer toward the wanted signal along the braking curve (its own
            // velocity plus the relative speed from which the acceleration limit can still
            // stop at it), never past it this cycle, and bound the change. Caught up once the
            // command lands on it at a velocity the next cycle can follow.
            let a = l.acceleration_max_mps2;
            let e = y - y_prev;
            let half = 0.5 * a * dt;
            let brake = ((half * half + 2.0 * a * e.abs()).sqrt() - half).copysign(e);
            let mut v_des = v_wanted + brake;
            if (v_des - v_reach) * e.signum() > 0.0 {
                v_des = v_reach;
            }
            v = v_des.clamp(v_prev - dv_max, v_prev + dv_max);
            let on_it = (v - v_reach).abs() <= 1e-12 * (1.0 + v_reach.abs());
            self.catching_up = !(on_it && (v - v_wanted).abs() <= dv_max);
            c.acceleration = !on_it;
        }
        if v.abs() > l.velocity_max_mps {
            v = l.velocity_max_mps.copysign(v);
            c.rate = true;
        }
        y = y_prev + v * dt;
        if y < l.cw_height_min_m || y > l.cw_height_max_m {
            y = y.clamp(l.cw_height_min_m, l.cw_height_max_m);
            v = (y - y_prev) / dt;
            c.range = true;
        }
        self.last = Some((y, v));
        (y, v, c)
    }

    /// The limited force command for a wanted force: clipped to `[0, force_max]` and its change
    /// per cycle to `force_rate_max·dt`.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn force(&mut self, wanted_n: f64) -> (f64, Clipped) {
        let l = self.limits;
        let mut c = Clipped::default();
        let prev = self.last.map(|(f, _)| f);
        let mut f = if wanted_n.is_finite() {
            wanted_n
        } else {
            c.range = true;
            prev.unwrap_or(0.0)
        };
        if let Some(p) = prev {
            let df = l.force_rate_max_n_per_s * self.dt_s;
            if (f - p).abs() > df {
                f = p + df.copysign(f - p);
                c.rate = true;
            }
        }
        if !(0.0..=l.force_max_n).contains(&f) {
            f = f.clamp(0.0, l.force_max_n);
            c.range = true;
        }
        self.last = Some((f, 0.0));
        (f, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> CommandLimits {
        CommandLimits {
            cw_height_min_m: 5.0,
            cw_height_max_m: 5.6,
            velocity_max_mps: 1.0,
            acceleration_max_mps2: 100.0,
            force_max_n: 400.0,
            force_rate_max_n_per_s: 1e5,
        }
    }

    #[test]
    fn wild_position_commands_stay_inside_every_limit() {
        let dt = 5e-4;
        let mut lim = CommandLimiter::new(limits(), dt);
        lim.reset(5.3);
        let mut state = 12345u64;
        let (mut y0, mut v0) = (5.3, 0.0);
        for k in 0..100_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let wanted = match k % 7 {
                0 => f64::NAN,
                1 => f64::INFINITY,
                2 => -1e9,
                _ => 4.0 + (state % 10_000) as f64 * 2e-4,
            };
            let (y, v, _) = lim.position(wanted);
            assert!((5.0..=5.6).contains(&y), "{y}");
            assert!(v.abs() <= 1.0 + 1e-12, "{v}");
            assert!(((y - y0) / dt).abs() <= 1.0 + 1e-9);
            // Acceleration holds except when the stroke end forces a stop.
            if y > 5.0 && y < 5.6 && y0 > 5.0 && y0 < 5.6 {
                assert!((v - v0).abs() <= 100.0 * dt + 1e-9, "{} {}", v, v0);
            }
            (y0, v0) = (y, v);
        }
    }

    #[test]
    fn commands_inside_the_limits_pass_unchanged() {
        let mut lim = CommandLimiter::new(limits(), 5e-4);
        lim.reset(5.3);
        for k in 0..1000 {
            let w = 5.29 + 0.01 * (k as f64 * 5e-4 * 2.0 * std::f64::consts::PI).cos();
            let (y, _, c) = lim.position(w);
            assert!(!c.any());
            assert!((y - w).abs() < 1e-12);
        }
    }

    #[test]
    fn a_step_beyond_the_acceleration_limit_is_reached_without_overshoot() {
        // 10 mm at once, 100 m/s², 5 kHz: about 20 ms of bang-bang; the earlier limiter (steer
        // toward e/dt) overshot by millimetres and rang.
        let dt = 2e-4;
        let mut lim = CommandLimiter::new(limits(), dt);
        lim.reset(5.3);
        let target = 5.31;
        let (mut y0, mut v0) = (5.3, 0.0);
        let mut reached = None;
        for k in 0..1000 {
            let (y, v, _) = lim.position(target);
            assert!(
                (v - v0).abs() <= 100.0 * dt + 1e-9,
                "cycle {k}: acceleration"
            );
            assert!(
                y <= target + 2.0 * 100.0 * dt * dt,
                "cycle {k}: overshoot {}",
                y - target
            );
            if reached.is_none() && (y - target).abs() < 1e-9 {
                reached = Some(k);
            }
            (y0, v0) = (y, v);
        }
        let k = reached.expect("reaches the step");
        // The time-optimal answer is 2·√(d/a) = 20 ms = 100 cycles.
        assert!((95..=110).contains(&k), "reached after {k} cycles");
        assert!(
            (y0 - target).abs() < 1e-12 && v0.abs() < 1e-9,
            "stays there at rest"
        );
    }

    #[test]
    fn a_signal_that_needs_more_acceleration_is_followed_without_growing() {
        // A 20 Hz, 1 mm sine needs 15.8 m/s² peak; with a 10 m/s² limit the command must stay
        // a bounded, smaller copy, not a growing oscillation.
        let dt = 2e-4;
        let l = CommandLimits {
            acceleration_max_mps2: 10.0,
            ..limits()
        };
        let mut lim = CommandLimiter::new(l, dt);
        lim.reset(5.3);
        let w = 2.0 * std::f64::consts::PI * 20.0;
        let (mut peak_early, mut peak_late): (f64, f64) = (0.0, 0.0);
        for k in 0..20_000 {
            let wanted = 5.3 + 1e-3 * (w * k as f64 * dt).sin();
            let (y, _, _) = lim.position(wanted);
            let deviation = (y - 5.3).abs();
            match k {
                5_000..10_000 => peak_early = peak_early.max(deviation),
                15_000..20_000 => peak_late = peak_late.max(deviation),
                _ => {}
            }
        }
        // Not growing: the second window's peak is the first's.
        assert!(
            peak_late <= peak_early * 1.001,
            "grows: {peak_early} then {peak_late}"
        );
        // Followed as closely as the limit allows: bang-bang at ±a over each half period T/2
        // swings a·T²/32 = 0.781 mm either side (more than the 0.63 mm of a sine at a, less
        // than the wanted 1 mm).
        let bang_bang_m = 10.0 * 0.05_f64.powi(2) / 32.0;
        assert!(
            (peak_late - bang_bang_m).abs() < 0.01 * bang_bang_m,
            "command amplitude {peak_late}, bang-bang {bang_bang_m}"
        );
    }

    #[test]
    fn force_commands_are_clipped_to_range_and_rate() {
        let mut lim = CommandLimiter::new(limits(), 5e-4);
        lim.reset(100.0);
        let (f, c) = lim.force(1e6);
        assert_eq!((f, c.rate), (150.0, true));
        for _ in 0..100 {
            let (f, _) = lim.force(1e6);
            assert!(f <= 400.0);
        }
        let (f, _) = lim.force(f64::NAN);
        assert_eq!(f, 400.0);
        lim.reset(10.0);
        assert_eq!(lim.force(-50.0).0, 0.0);
    }
}
