//! Operator control over ROS 2: the services `<ns>/start` and `<ns>/stop` (standard
//! `std_srvs/srv/Trigger`) and the latched topic `<ns>/state`
//! (`catenary_msgs/msg/EmulatorState`), served by the node's DDS thread on an
//! [`OperatorPanel`]. The loop only touches the panel's atomics.
//!
//! A call is answered once the loop has acted on it (at the end of the cycle that took it):
//! `success` says whether it took effect, `message` the state it left the loop in. A loop
//! that does not answer within [`ANSWER_TIMEOUT`] gets the request withdrawn and the call
//! answered `success = false`. Calls arriving while one is in flight wait their turn.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use ros2_client::dds::rustdds::mio1::{Interest, Registry, Token};
use ros2_client::{Message, Publisher, RmwRequestId, Server};
use serde::{Deserialize, Serialize};

use super::worker::Pump;
use crate::control::{OperatorPanel, OperatorRequest, PanelBusy, Ticket};

/// How long a call waits for the loop's answer before it is refused.
pub const ANSWER_TIMEOUT: Duration = Duration::from_secs(1);

/// Base names of the services (under the node's namespace).
pub const START_SERVICE: &str = "start";
/// See [`START_SERVICE`].
pub const STOP_SERVICE: &str = "stop";
/// Base name of the state topic.
pub const STATE_TOPIC: &str = "state";

/// `std_srvs/srv/Trigger` request (an empty message: CDR gives it one byte).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct TriggerRequest {
    /// Placeholder member, as `rosidl` generates for an empty message.
    pub structure_needs_at_least_one_member: u8,
}
impl Message for TriggerRequest {}

/// `std_srvs/srv/Trigger` response.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// Whether the request took effect.
    pub success: bool,
    /// What happened, for a person.
    pub message: String,
}
impl Message for TriggerResponse {}

/// `catenary_msgs/msg/EmulatorState`: published on every change, latched.
///
/// ```text
/// uint64 cycle        # loop cycle of the change
/// string state        # e.g. configured, armed, running, safe, fault, stopped
/// string reason       # e.g. none, stale, end_of_run, operator
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EmulatorStateMsg {
    /// Loop cycle of the report.
    pub cycle: u64,
    /// State name.
    pub state: String,
    /// Reason name.
    pub reason: String,
}
impl Message for EmulatorStateMsg {}

/// ROS type name of [`EmulatorStateMsg`] in `catenary_msgs`.
pub const STATE_TYPE: &str = "EmulatorState";

struct InFlight {
    server: usize,
    id: RmwRequestId,
    request: OperatorRequest,
    ticket: Ticket,
    since: Instant,
}

/// The DDS thread's half: takes calls, submits them to the panel, answers, publishes state.
pub(super) struct OperatorPump {
    pub panel: OperatorPanel,
    /// `[start, stop]`.
    pub servers: [Server<TriggerRequest, TriggerResponse>; 2],
    pub state: Publisher<EmulatorStateMsg>,
    queue: VecDeque<(usize, RmwRequestId)>,
    in_flight: Option<InFlight>,
    published: Option<(u8, u8)>,
}

const REQUESTS: [OperatorRequest; 2] = [OperatorRequest::Start, OperatorRequest::Stop];

impl OperatorPump {
    pub(super) fn new(
        panel: OperatorPanel,
        servers: [Server<TriggerRequest, TriggerResponse>; 2],
        state: Publisher<EmulatorStateMsg>,
    ) -> Self {
        Self {
            panel,
            servers,
            state,
            queue: VecDeque::new(),
            in_flight: None,
            published: None,
        }
    }

    fn respond(&self, server: usize, id: RmwRequestId, success: bool, message: String) {
        // A client that went away cannot be answered; nothing else to do.
        let _ = self.servers[server].send_response(id, TriggerResponse { success, message });
    }

    fn state_text(&self) -> String {
        let s = self.panel.status();
        if !s.reported {
            return "the emulator has not started cycling".to_owned();
        }
        format!(
            "state {}, reason {}, cycle {}",
            s.state.1, s.reason.1, s.cycle
        )
    }

    fn settle_in_flight(&mut self) {
        let Some(f) = &self.in_flight else { return };
        let what = f.request.name();
        let (success, message) = match self.panel.answer_of(f.ticket) {
            Some(true) => (true, format!("{what}: done; {}", self.state_text())),
            Some(false) => (false, format!("{what}: refused; {}", self.state_text())),
            None if f.since.elapsed() < ANSWER_TIMEOUT => return,
            None => {
                let withdrawn = self.panel.withdraw(f.ticket);
                if !withdrawn && f.since.elapsed() < 2 * ANSWER_TIMEOUT {
                    // Taken but not yet answered: give the loop a little longer.
                    return;
                }
                (
                    false,
                    format!(
                        "{what}: the emulator did not answer within {} s; {}",
                        ANSWER_TIMEOUT.as_secs_f64(),
                        self.state_text()
                    ),
                )
            }
        };
        let (server, id) = (f.server, f.id);
        self.in_flight = None;
        self.respond(server, id, success, message);
    }

    fn publish_state(&mut self) {
        let s = self.panel.status();
        if !s.reported || self.published == Some((s.state.0, s.reason.0)) {
            return;
        }
        let msg = EmulatorStateMsg {
            cycle: s.cycle,
            state: s.state.1.to_owned(),
            reason: s.reason.1.to_owned(),
        };
        if self.state.publish(msg).is_ok() {
            self.published = Some((s.state.0, s.reason.0));
        }
    }
}

impl Pump for OperatorPump {
    fn register(&mut self, registry: &Registry, token: Token) -> std::io::Result<()> {
        for s in &mut self.servers {
            registry.register(s, token, Interest::READABLE)?;
        }
        Ok(())
    }

    fn pump(&mut self) {
        for (i, server) in self.servers.iter().enumerate() {
            // Undecodable requests cannot be answered (no request id): skipped.
            while let Ok(Some((id, _req))) = server.receive_request() {
                self.queue.push_back((i, id));
            }
        }
        self.settle_in_flight();
        let next = if self.in_flight.is_none() {
            self.queue.pop_front()
        } else {
            None
        };
        if let Some((server, id)) = next {
            let request = REQUESTS[server];
            match self.panel.submit(request) {
                Ok(ticket) => {
                    self.in_flight = Some(InFlight {
                        server,
                        id,
                        request,
                        ticket,
                        since: Instant::now(),
                    });
                }
                Err(PanelBusy) => self.respond(
                    server,
                    id,
                    false,
                    format!("{}: another request is pending", request.name()),
                ),
            }
        }
        self.publish_state();
    }

    fn busy(&self) -> bool {
        self.in_flight.is_some() || !self.queue.is_empty()
    }
}
