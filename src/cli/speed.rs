//! Speeds given on the command line in km/h: checked in the units the user typed, so that an
//! error names the option (`--speed-kmh 2000`) and not the SI value the physics takes.

use anyhow::{Result, bail};
use catenary::display::Sig;
use catenary::model::kmh_to_mps;

/// The speed of `option` (e.g. `--speed-kmh`) in m/s, after checking that it is finite and
/// positive.
///
/// # Errors
/// The value is not finite or not above 0 km/h; the message names `option` and the value.
pub fn checked_mps(option: &str, speed_kmh: f64) -> Result<f64> {
    if !(speed_kmh.is_finite() && speed_kmh > 0.0) {
        bail!("{option} {}: expected a speed above 0 km/h", Sig(speed_kmh));
    }
    Ok(kmh_to_mps(speed_kmh))
}

/// Refuses a speed of `option` that is not below the contact wire's wave speed (in km/h and
/// m/s); `why` says who needs it so.
///
/// # Errors
/// `speed_kmh` is at or above the wave speed.
pub fn below_wave_speed(
    option: &str,
    speed_kmh: f64,
    wave_speed_mps: f64,
    why: &str,
) -> Result<()> {
    if kmh_to_mps(speed_kmh) >= wave_speed_mps {
        bail!(
            "{option} {}: expected a speed below the contact wire's wave speed, {} km/h ({} m/s); \
             {why}",
            Sig(speed_kmh),
            Sig(wave_speed_mps * 3.6),
            Sig(wave_speed_mps)
        );
    }
    Ok(())
}
