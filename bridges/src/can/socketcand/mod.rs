//! The socketcand backend: CAN frames as ASCII over TCP (socketcand's raw
//! mode), so python-can's `socketcand` interface, or another catenary
//! process, can be the peer without a CAN interface.
//!
//! The emulator end listens (it plays the socketcand daemon); the rig end
//! connects. See `docs/transports/can.md`.

mod bus;
pub mod line;
mod wake;

pub use bus::{End, QUEUE_FRAMES, SETTLE, SocketcandBus, SocketcandPort, parse_stream};
