//! Bus-load check: can this loop rate fit on the bus?
//!
//! Worst-case frame lengths with bit stuffing (standard 11-bit IDs):
//!
//! * classic: `8·n + 44` bits of which `34 + 8·n` are stuffable, worst
//!   case one stuff bit per 4 after the first: `⌊(34 + 8n − 1)/4⌋`, plus a
//!   3-bit interframe space (ISO 11898-1; Davis et al. 2007 give
//!   `55 + 10n` bits for 8 bytes: 135 bits);
//! * CAN FD (BRS set): at the nominal rate SOF, ID 11, RRS, IDE, FDF, res,
//!   BRS (17 bits, worst-case stuffing +4) and CRC delimiter, ACK, ACK
//!   delimiter, EOF 7, IFS 3 (13 bits): 34 bits; at the data rate ESI,
//!   DLC 4 and the data (`5 + 8·n` bits, worst-case dynamic stuffing
//!   `⌊(5 + 8n)/4⌋`), the stuff count 4, the CRC (17 bits up to 16 data
//!   bytes, 21 above) and its fixed stuff bits `1 + ⌊(4 + CRC)/4⌋`.

use super::layout::Profile;

/// Warn at or above this load.
pub const WARN_LOAD: f64 = 0.5;
/// Refuse at or above this load.
pub const REFUSE_LOAD: f64 = 0.8;

/// Worst-case length of a classic frame with `n` data bytes, bits
/// (interframe space included).
pub const fn classic_frame_bits(n: usize) -> usize {
    let stuffable = 34 + 8 * n;
    44 + 8 * n + (stuffable - 1) / 4 + 3
}

/// Worst-case bits of one CAN FD frame of `n` data bytes: (at the nominal
/// rate, at the data rate).
pub const fn fd_frame_bits(n: usize) -> (usize, usize) {
    let crc = if n > 16 { 21 } else { 17 };
    let field = 5 + 8 * n;
    (34, field + field / 4 + 4 + crc + 1 + (4 + crc) / 4)
}

/// Worst-case duration of one CAN FD frame of `n` data bytes, seconds.
pub fn fd_frame_s(n: usize, nominal_bps: f64, data_bps: f64) -> f64 {
    let (nominal, data) = fd_frame_bits(n);
    nominal as f64 / nominal_bps + data as f64 / data_bps
}

/// Bus configuration for the check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BusConfig {
    /// Classic or FD frames.
    pub profile: Profile,
    /// Nominal (arbitration) bit rate, bit/s.
    pub bitrate_bps: f64,
    /// FD data-phase bit rate, bit/s (ignored for classic).
    pub data_bitrate_bps: f64,
}

/// Result of the check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BusLoad {
    /// Fraction of the bus time used, worst case.
    pub load: f64,
    /// Bus time of one cycle (all channels, both directions), seconds.
    pub cycle_s: f64,
}

/// Bus time of one cycle of one channel: a command and a measurement
/// (heartbeats excluded: they are sent at a low rate).
pub fn channel_cycle_s(cfg: &BusConfig) -> f64 {
    match cfg.profile {
        Profile::Classic => 3.0 * classic_frame_bits(8) as f64 / cfg.bitrate_bps,
        Profile::Fd => {
            fd_frame_s(16, cfg.bitrate_bps, cfg.data_bitrate_bps)
                + fd_frame_s(24, cfg.bitrate_bps, cfg.data_bitrate_bps)
        }
    }
}

/// Worst-case load of `channels` pantographs at `rate_hz`.
pub fn bus_load(cfg: &BusConfig, channels: u32, rate_hz: f64) -> BusLoad {
    let cycle_s = channel_cycle_s(cfg) * f64::from(channels);
    BusLoad {
        load: cycle_s * rate_hz,
        cycle_s,
    }
}

/// Checks the load: `Ok(None)` below [`WARN_LOAD`], `Ok(Some(warning))`
/// below [`REFUSE_LOAD`], `Err` above.
///
/// # Errors
///
/// A message naming the rate, the bitrate and the load when the load is at
/// or above [`REFUSE_LOAD`] (or the configuration is not positive).
pub fn check_bus_load(
    cfg: &BusConfig,
    channels: u32,
    rate_hz: f64,
) -> Result<Option<String>, String> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !positive(cfg.bitrate_bps)
        || !positive(rate_hz)
        || (cfg.profile == Profile::Fd && !positive(cfg.data_bitrate_bps))
    {
        return Err(format!(
            "CAN bus-load check: bitrate {} bit/s, data bitrate {} bit/s and loop rate {rate_hz} Hz must be positive",
            cfg.bitrate_bps, cfg.data_bitrate_bps
        ));
    }
    let l = bus_load(cfg, channels, rate_hz);
    let what = match cfg.profile {
        Profile::Classic => format!("classic CAN at {} kbit/s", cfg.bitrate_bps / 1e3),
        Profile::Fd => format!(
            "CAN FD at {} kbit/s / {} kbit/s data",
            cfg.bitrate_bps / 1e3,
            cfg.data_bitrate_bps / 1e3
        ),
    };
    let text = format!(
        "{channels} pantograph(s) at {rate_hz} Hz on {what}: worst-case bus load {:.1} %",
        l.load * 100.0
    );
    if l.load >= REFUSE_LOAD {
        Err(format!(
            "{text}, above the {:.0} % limit; lower the loop rate or raise the bitrate",
            REFUSE_LOAD * 100.0
        ))
    } else if l.load >= WARN_LOAD {
        Ok(Some(format!(
            "{text}, above {:.0} %: little margin for other traffic and retransmissions",
            WARN_LOAD * 100.0
        )))
    } else {
        Ok(None)
    }
}
