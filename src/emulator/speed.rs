//! [`SpeedProfile`]: the train speed over time, piecewise linear between points (km/h at the
//! edge of the config, m/s inside), constant before the first and after the last point.

/// One point of a speed profile, as written in a config.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedPoint {
    /// Time since the start of running \[s\].
    pub time_s: f64,
    /// Train speed [km/h].
    pub speed_kmh: f64,
}

/// A validated speed profile.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    time_s: Vec<f64>,
    speed_mps: Vec<f64>,
    cursor: usize,
}

impl SpeedProfile {
    /// A constant speed [m/s].
    pub fn constant(speed_mps: f64) -> Self {
        Self {
            time_s: vec![0.0],
            speed_mps: vec![speed_mps],
            cursor: 0,
        }
    }

    /// From config points: at least one, times strictly increasing, speeds finite and ≥ 0.
    ///
    /// # Errors
    /// Which point is wrong and why.
    pub fn from_points(points: &[SpeedPoint]) -> Result<Self, String> {
        if points.is_empty() {
            return Err("speed_profile: expected at least one point".into());
        }
        for (i, p) in points.iter().enumerate() {
            if !(p.speed_kmh.is_finite() && p.speed_kmh >= 0.0 && p.time_s.is_finite()) {
                return Err(format!(
                    "speed_profile[{i}]: time_s = {}, speed_kmh = {}: expected finite, speed ≥ 0",
                    p.time_s, p.speed_kmh
                ));
            }
            if i > 0 && p.time_s <= points[i - 1].time_s {
                return Err(format!(
                    "speed_profile[{i}].time_s = {}: expected greater than the previous point's {}",
                    p.time_s,
                    points[i - 1].time_s
                ));
            }
        }
        Ok(Self {
            time_s: points.iter().map(|p| p.time_s).collect(),
            speed_mps: points.iter().map(|p| p.speed_kmh / 3.6).collect(),
            cursor: 0,
        })
    }

    /// Speed at the start [m/s].
    pub fn initial_mps(&self) -> f64 {
        self.speed_mps[0]
    }

    /// Largest speed of the profile [m/s].
    pub fn max_mps(&self) -> f64 {
        self.speed_mps.iter().copied().fold(0.0, f64::max)
    }

    /// Distance travelled after `t_s` seconds \[m\] (exact for the piecewise-linear profile).
    pub fn distance_m(&self, t_s: f64) -> f64 {
        let mut d = 0.0;
        let mut t_prev = 0.0f64.min(self.time_s[0]);
        let mut v_prev = self.speed_mps[0];
        for (&t, &v) in self.time_s.iter().zip(&self.speed_mps) {
            if t_s <= t {
                let vt = v_prev + (v - v_prev) * ((t_s - t_prev) / (t - t_prev).max(1e-300));
                return d + 0.5 * (v_prev + vt) * (t_s - t_prev).max(0.0);
            }
            d += 0.5 * (v_prev + v) * (t - t_prev).max(0.0);
            t_prev = t;
            v_prev = v;
        }
        d + v_prev * (t_s - t_prev)
    }

    /// Speed at `t_s` [m/s]. Calls with non-decreasing times are O(1) (a cursor).
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn speed_mps(&mut self, t_s: f64) -> f64 {
        let n = self.time_s.len();
        if t_s <= self.time_s[0] {
            self.cursor = 0;
            return self.speed_mps[0];
        }
        if self.cursor >= n || self.time_s[self.cursor] > t_s {
            self.cursor = 0;
        }
        while self.cursor + 1 < n && self.time_s[self.cursor + 1] <= t_s {
            self.cursor += 1;
        }
        let i = self.cursor;
        if i + 1 >= n {
            return self.speed_mps[n - 1];
        }
        let f = (t_s - self.time_s[i]) / (self.time_s[i + 1] - self.time_s[i]);
        self.speed_mps[i] + f * (self.speed_mps[i + 1] - self.speed_mps[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_holds_the_ends() {
        let mut p = SpeedProfile::from_points(&[
            SpeedPoint {
                time_s: 1.0,
                speed_kmh: 36.0,
            },
            SpeedPoint {
                time_s: 3.0,
                speed_kmh: 108.0,
            },
        ])
        .unwrap();
        assert_eq!(p.speed_mps(0.0), 10.0);
        assert!((p.speed_mps(2.0) - 20.0).abs() < 1e-12);
        assert_eq!(p.speed_mps(5.0), 30.0);
        assert!((p.speed_mps(1.5) - 15.0).abs() < 1e-12);
        assert!((p.distance_m(3.0) - (10.0 + 40.0)).abs() < 1e-9);
        assert!((p.distance_m(4.0) - 80.0).abs() < 1e-9);
    }

    #[test]
    fn rejects_bad_points_naming_them() {
        let e = SpeedProfile::from_points(&[
            SpeedPoint {
                time_s: 1.0,
                speed_kmh: 36.0,
            },
            SpeedPoint {
                time_s: 1.0,
                speed_kmh: 50.0,
            },
        ])
        .unwrap_err();
        assert!(e.contains("speed_profile[1].time_s"), "{e}");
        assert!(SpeedProfile::from_points(&[]).is_err());
        let e = SpeedProfile::from_points(&[SpeedPoint {
            time_s: 0.0,
            speed_kmh: -1.0,
        }])
        .unwrap_err();
        assert!(e.contains("speed_profile[0]"), "{e}");
    }
}
