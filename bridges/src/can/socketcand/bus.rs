//! [`SocketcandBus`]: one TCP connection carrying the frames of every
//! channel, served by a set-up-time I/O thread; the cycle talks to it only
//! through lock-free queues.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::os::fd::AsRawFd;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, Weak};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_queue::ArrayQueue;

use super::line::{self, Element, MAX_LINE_LEN};
use super::wake::{Wake, wait};
use crate::can::backend::{BusCounters, CanBackend, TxFull, monotonic_ns};
use crate::can::frame::CanFrame;
use crate::can::layout::{self, MAX_CHANNELS};
use crate::link::LinkError;

/// Which end of the link a bus serves (decides the identifiers it receives
/// and the protocol role: the emulator end listens, the rig end connects).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// Receives measurements and rig heartbeats; listens (socketcand server).
    Emulator,
    /// Receives commands and emulator heartbeats; connects (client).
    Rig,
}

impl End {
    fn receives(self, base: u32) -> bool {
        match self {
            Self::Emulator => [
                layout::ID_MEASUREMENT_A,
                layout::ID_MEASUREMENT_B,
                layout::ID_MEASUREMENT_FD,
                layout::ID_HEARTBEAT_RIG,
            ]
            .contains(&base),
            Self::Rig => [
                layout::ID_COMMAND,
                layout::ID_COMMAND_FD,
                layout::ID_HEARTBEAT_EMULATOR,
            ]
            .contains(&base),
        }
    }
}

/// Frames each channel's queues hold (each direction).
pub const QUEUE_FRAMES: usize = 1024;

/// Output bytes buffered before the I/O thread stops taking frames from
/// the transmit queues (then `send` sees back-pressure).
const MAX_PENDING_OUTPUT: usize = 32 * 1024;

/// How long `open` waits for frames in flight before discarding them.
pub const SETTLE: Duration = Duration::from_millis(20);

/// Timeout of the handshake steps.
const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(5);

#[derive(Debug)]
struct Chan {
    tx: ArrayQueue<CanFrame>,
    rx: ArrayQueue<(CanFrame, u64)>,
    receiving: AtomicBool,
}

#[derive(Debug, Default)]
struct Counters {
    malformed_lines: AtomicU64,
    unknown_ids: AtomicU64,
    rx_overruns: AtomicU64,
    tx_unconnected: AtomicU64,
    connections: AtomicU64,
    failed_handshakes: AtomicU64,
}

#[derive(Debug)]
struct Shared {
    end: End,
    chans: Vec<Chan>,
    counters: Counters,
    stop: AtomicBool,
    connected: AtomicBool,
    wake: Wake,
    /// The last failed handshake: the peer's address and why (server end; written by the
    /// I/O thread, read at set-up time).
    last_failed_handshake: Mutex<Option<String>>,
}

impl Shared {
    fn bump(c: &AtomicU64) {
        c.fetch_add(1, Ordering::Relaxed);
    }

    fn route(&self, frame: CanFrame) {
        let now = monotonic_ns();
        let ch = (frame.id % MAX_CHANNELS) as usize;
        let base = frame.id - ch as u32;
        match self.chans.get(ch) {
            Some(c) if !frame.extended && self.end.receives(base) => {
                if c.receiving.load(Ordering::Acquire) && c.rx.push((frame, now)).is_err() {
                    Self::bump(&self.counters.rx_overruns);
                }
            }
            _ => Self::bump(&self.counters.unknown_ids),
        }
    }

    /// Takes everything from the transmit queues (nobody to send to).
    fn discard_tx(&self) {
        for c in &self.chans {
            while c.tx.pop().is_some() {
                Self::bump(&self.counters.tx_unconnected);
            }
        }
    }
}

/// Stops and joins the I/O thread when the bus and all its ports are gone.
#[derive(Debug)]
struct Guard {
    shared: Arc<Shared>,
    thread: Mutex<Option<JoinHandle<()>>>,
}

impl Drop for Guard {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        self.shared.wake.notify();
        if let Ok(mut t) = self.thread.lock() {
            if let Some(t) = t.take() {
                let _ = t.join();
            }
        }
    }
}

/// A live bus of this process: address asked for, end, the bus, its local
/// address.
type Registered = (String, End, Weak<Guard>, SocketAddr);

/// A socketcand connection shared by the channels of one end. The emulator
/// end listens ([`SocketcandBus::listen`]), the rig end connects
/// ([`SocketcandBus::connect`]); take one [`SocketcandPort`] per channel.
#[derive(Debug, Clone)]
pub struct SocketcandBus {
    guard: Arc<Guard>,
    local: SocketAddr,
}

fn new_shared(end: End, channels: u32) -> Result<Arc<Shared>, LinkError> {
    if channels == 0 || channels > MAX_CHANNELS {
        return Err(LinkError::InvalidConfig(format!(
            "socketcand: {channels} channels requested, 1 to {MAX_CHANNELS} supported"
        )));
    }
    let chans = (0..channels)
        .map(|_| Chan {
            tx: ArrayQueue::new(QUEUE_FRAMES),
            rx: ArrayQueue::new(QUEUE_FRAMES),
            receiving: AtomicBool::new(false),
        })
        .collect();
    Ok(Arc::new(Shared {
        end,
        chans,
        counters: Counters::default(),
        stop: AtomicBool::new(false),
        connected: AtomicBool::new(false),
        wake: Wake::new()?,
        last_failed_handshake: Mutex::new(None),
    }))
}

fn transport(message: String) -> LinkError {
    LinkError::Transport {
        transport: "socketcand",
        message,
    }
}

impl SocketcandBus {
    /// Listens on `addr` as a socketcand server for the emulator end with
    /// `channels` pantographs; serves one client at a time (python-can's
    /// `socketcand` interface, or [`SocketcandBus::connect`]), accepting a
    /// new one when it leaves.
    ///
    /// # Errors
    ///
    /// The address cannot be bound, or `channels` is out of range.
    pub fn listen(addr: &str, channels: u32) -> Result<Self, LinkError> {
        let shared = new_shared(End::Emulator, channels)?;
        let listener = TcpListener::bind(addr)
            .map_err(|e| transport(format!("cannot listen on {addr}: {e}")))?;
        listener.set_nonblocking(true)?;
        let local = listener.local_addr()?;
        let s = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("socketcand-server".into())
            .spawn(move || serve_listener(&s, &listener))?;
        Ok(Self {
            guard: Arc::new(Guard {
                shared,
                thread: Mutex::new(Some(thread)),
            }),
            local,
        })
    }

    /// Connects to a socketcand server at `addr` as the rig end, retrying
    /// for up to `timeout`, and completes the handshake (`open`, `rawmode`).
    ///
    /// # Errors
    ///
    /// No server answered in time, or the handshake failed.
    pub fn connect(addr: &str, channels: u32, timeout: Duration) -> Result<Self, LinkError> {
        let shared = new_shared(End::Rig, channels)?;
        let start = Instant::now();
        let stream = loop {
            match TcpStream::connect(addr) {
                Ok(s) => break s,
                Err(e) if start.elapsed() >= timeout => {
                    return Err(transport(format!(
                        "no socketcand server answered at {addr} within {timeout:?}: {e}"
                    )));
                }
                Err(_) => std::thread::sleep(Duration::from_millis(20)),
            }
        };
        let local = stream.local_addr()?;
        client_handshake(&stream).map_err(|e| transport(format!("handshake with {addr}: {e}")))?;
        shared.connected.store(true, Ordering::Release);
        Shared::bump(&shared.counters.connections);
        let s = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("socketcand-client".into())
            .spawn(move || {
                serve(&s, stream);
                s.connected.store(false, Ordering::Release);
            })?;
        Ok(Self {
            guard: Arc::new(Guard {
                shared,
                thread: Mutex::new(Some(thread)),
            }),
            local,
        })
    }

    /// The live bus of this process for (`addr`, `end`), or a new one with
    /// all [`MAX_CHANNELS`] channels (listening for [`End::Emulator`],
    /// connecting within `timeout` for [`End::Rig`]). Lets per-channel
    /// constructors share one connection: the bus lives while any of its
    /// ports does.
    ///
    /// # Errors
    ///
    /// As [`SocketcandBus::listen`] and [`SocketcandBus::connect`].
    pub fn shared(addr: &str, end: End, timeout: Duration) -> Result<Self, LinkError> {
        static BUSES: Mutex<Vec<Registered>> = Mutex::new(Vec::new());
        let mut buses = BUSES
            .lock()
            .map_err(|_| transport("bus registry poisoned".into()))?;
        buses.retain(|(_, _, g, _)| g.strong_count() > 0);
        if let Some((_, _, g, local)) = buses.iter().find(|(a, e, _, _)| a == addr && *e == end) {
            if let Some(guard) = g.upgrade() {
                return Ok(Self {
                    guard,
                    local: *local,
                });
            }
        }
        let bus = match end {
            End::Emulator => Self::listen(addr, MAX_CHANNELS)?,
            End::Rig => Self::connect(addr, MAX_CHANNELS, timeout)?,
        };
        buses.push((addr.to_owned(), end, Arc::downgrade(&bus.guard), bus.local));
        Ok(bus)
    }

    /// The local address (the listening one for a server: useful with port 0).
    pub const fn local_addr(&self) -> SocketAddr {
        self.local
    }

    /// Whether a peer is connected and past the handshake.
    pub fn is_connected(&self) -> bool {
        self.guard.shared.connected.load(Ordering::Acquire)
    }

    /// Waits until a peer is connected (set-up time).
    ///
    /// # Errors
    ///
    /// None connected within `timeout`.
    pub fn wait_connected(&self, timeout: Duration) -> Result<(), LinkError> {
        let start = Instant::now();
        while !self.is_connected() {
            if start.elapsed() > timeout {
                return Err(transport(format!(
                    "no socketcand peer connected to {} within {timeout:?}",
                    self.local
                )));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(())
    }

    /// The port of `channel`.
    ///
    /// # Errors
    ///
    /// `channel` is not below the bus's channel count.
    pub fn port(&self, channel: u32) -> Result<SocketcandPort, LinkError> {
        if channel as usize >= self.guard.shared.chans.len() {
            return Err(LinkError::InvalidConfig(format!(
                "socketcand: channel {channel} not on a bus of {} channels",
                self.guard.shared.chans.len()
            )));
        }
        Ok(SocketcandPort {
            guard: Arc::clone(&self.guard),
            ch: channel as usize,
        })
    }

    /// Bus counters.
    pub fn counters(&self) -> BusCounters {
        counters(&self.guard.shared)
    }
}

fn counters(s: &Shared) -> BusCounters {
    let c = &s.counters;
    let r = |a: &AtomicU64| a.load(Ordering::Relaxed);
    BusCounters {
        malformed_lines: r(&c.malformed_lines),
        unknown_ids: r(&c.unknown_ids),
        rx_overruns: r(&c.rx_overruns),
        tx_unconnected: r(&c.tx_unconnected),
        connections: r(&c.connections),
        failed_handshakes: r(&c.failed_handshakes),
    }
}

/// The failed handshakes of a server's peers, counted, with the last one's address and cause.
fn peer_problem(s: &Shared) -> Option<String> {
    let failed = s.counters.failed_handshakes.load(Ordering::Relaxed);
    let last = s.last_failed_handshake.lock().ok()?.clone()?;
    Some(format!(
        "{failed} peer(s) connected but failed the socketcand handshake (the last, {last}); \
         a socketcand client must open a bus and ask for `< rawmode >`"
    ))
}

/// One channel of a [`SocketcandBus`], a [`CanBackend`].
#[derive(Debug)]
pub struct SocketcandPort {
    guard: Arc<Guard>,
    ch: usize,
}

impl SocketcandPort {
    fn chan(&self) -> &Chan {
        &self.guard.shared.chans[self.ch]
    }
}

impl CanBackend for SocketcandPort {
    fn try_send(&mut self, frame: &CanFrame) -> Result<(), TxFull> {
        self.chan().tx.push(*frame).map_err(|_| TxFull)?;
        self.guard.shared.wake.notify();
        Ok(())
    }

    fn try_recv(&mut self) -> Option<(CanFrame, u64)> {
        self.chan().rx.pop()
    }

    fn tx_free(&self) -> Option<usize> {
        let tx = &self.chan().tx;
        Some(tx.capacity() - tx.len())
    }

    fn set_receiving(&mut self, on: bool) {
        let c = self.chan();
        c.receiving.store(false, Ordering::Release);
        if on {
            std::thread::sleep(SETTLE);
        }
        while c.rx.pop().is_some() {}
        c.receiving.store(on, Ordering::Release);
    }

    fn counters(&self) -> BusCounters {
        counters(&self.guard.shared)
    }

    fn peer_problem(&self) -> Option<String> {
        peer_problem(&self.guard.shared)
    }
}

/// Longest piece of what a peer sent that a handshake error quotes \[bytes\].
const QUOTED_BYTES: usize = 40;

/// `what` as printable text for a message, shortened to [`QUOTED_BYTES`].
fn quoted(what: &[u8]) -> String {
    let shown = &what[..what.len().min(QUOTED_BYTES)];
    let text: String = shown.escape_ascii().to_string();
    if what.len() > QUOTED_BYTES {
        format!("`{text}`…")
    } else {
        format!("`{text}`")
    }
}

/// Reads one `< … >` element, blocking (handshake only). `want` (e.g. `< hi >`) names what
/// the handshake expects, for the error: a peer that sends something else than the
/// socketcand protocol, closes the connection or stays silent is told apart, with what it
/// sent.
fn read_element(mut s: &TcpStream, want: &str) -> std::io::Result<Element> {
    let mut buf = Vec::with_capacity(64);
    // Bytes before the element's `<` (none from a socketcand peer).
    let mut before: Vec<u8> = Vec::new();
    let mut byte = [0u8; 1];
    let failed = |kind: ErrorKind, why: String| std::io::Error::new(kind, why);
    loop {
        match s.read(&mut byte) {
            Ok(0) => {
                let sent = [&before[..], &buf[..]].concat();
                return Err(failed(
                    ErrorKind::UnexpectedEof,
                    if sent.is_empty() {
                        format!(
                            "expected {want}, but the peer closed the connection without a word"
                        )
                    } else {
                        format!(
                            "expected {want}, but the peer sent {} and closed the connection \
                             (it does not speak the socketcand protocol?)",
                            quoted(&sent)
                        )
                    },
                ));
            }
            Ok(_) => {}
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                let sent = [&before[..], &buf[..]].concat();
                return Err(failed(
                    ErrorKind::TimedOut,
                    if sent.is_empty() {
                        format!(
                            "expected {want}, but the peer sent nothing within {} s (does it \
                             speak the socketcand protocol?)",
                            HANDSHAKE_TIMEOUT.as_secs()
                        )
                    } else {
                        format!(
                            "expected {want}, but within {} s the peer sent only {} (it does not \
                             speak the socketcand protocol?)",
                            HANDSHAKE_TIMEOUT.as_secs(),
                            quoted(&sent)
                        )
                    },
                ));
            }
            Err(e) => return Err(e),
        }
        if buf.is_empty() && byte[0] != b'<' {
            if before.len() < QUOTED_BYTES + 1 {
                before.push(byte[0]);
            } else {
                return Err(failed(
                    ErrorKind::InvalidData,
                    format!(
                        "expected {want}, but the peer sent {}: it does not speak the socketcand \
                         protocol",
                        quoted(&before)
                    ),
                ));
            }
            continue;
        }
        buf.push(byte[0]);
        if byte[0] == b'>' {
            return line::parse(&buf).map_err(|e| {
                failed(
                    ErrorKind::InvalidData,
                    format!("expected {want}, got {} ({e})", quoted(&buf)),
                )
            });
        }
        if buf.len() > MAX_LINE_LEN {
            return Err(failed(
                ErrorKind::InvalidData,
                format!(
                    "expected {want}, got an element longer than {MAX_LINE_LEN} bytes, starting {}",
                    quoted(&buf)
                ),
            ));
        }
    }
}

fn expect(s: &TcpStream, want: Element, what: &str) -> std::io::Result<()> {
    let got = read_element(s, what)?;
    if got == want {
        Ok(())
    } else {
        Err(std::io::Error::new(
            ErrorKind::InvalidData,
            format!("expected {what}, got {}", element_text(&got)),
        ))
    }
}

/// How an element reads on the wire, for a message.
fn element_text(e: &Element) -> &'static str {
    match e {
        Element::Hi => "`< hi >`",
        Element::Ok => "`< ok >`",
        Element::Error => "`< error … >` (the server refused the request)",
        Element::Open => "`< open … >`",
        Element::Rawmode => "`< rawmode >`",
        Element::Send(_) => "a `< send … >` frame",
        Element::Frame(_) => "a `< frame … >` frame",
    }
}

fn client_handshake(stream: &TcpStream) -> std::io::Result<()> {
    stream.set_read_timeout(Some(HANDSHAKE_TIMEOUT))?;
    let mut w = stream;
    expect(stream, Element::Hi, "`< hi >` (the socketcand greeting)")?;
    w.write_all(b"< open can0 >")?;
    expect(stream, Element::Ok, "`< ok >` to `< open can0 >`")?;
    w.write_all(b"< rawmode >")?;
    expect(stream, Element::Ok, "`< ok >` to `< rawmode >`")?;
    stream.set_read_timeout(None)
}

fn server_handshake(stream: &TcpStream) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_read_timeout(Some(HANDSHAKE_TIMEOUT))?;
    let mut w = stream;
    w.write_all(b"< hi >")?;
    expect(stream, Element::Open, "`< open BUS >`")?;
    w.write_all(b"< ok >")?;
    expect(stream, Element::Rawmode, "`< rawmode >`")?;
    w.write_all(b"< ok >")?;
    stream.set_read_timeout(None)?;
    // python-can reads each handshake answer with one recv(): let the last
    // "< ok >" travel alone before frames follow it.
    std::thread::sleep(SETTLE);
    Ok(())
}

fn serve_listener(shared: &Shared, listener: &TcpListener) {
    while !shared.stop.load(Ordering::Acquire) {
        match listener.accept() {
            Ok((stream, peer)) => {
                if let Err(e) = server_handshake(&stream) {
                    Shared::bump(&shared.counters.failed_handshakes);
                    if let Ok(mut last) = shared.last_failed_handshake.lock() {
                        *last = Some(format!("{peer}: {e}"));
                    }
                    continue;
                }
                shared.discard_tx();
                shared.connected.store(true, Ordering::Release);
                Shared::bump(&shared.counters.connections);
                serve(shared, stream);
                shared.connected.store(false, Ordering::Release);
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                shared.discard_tx();
                wait(listener.as_raw_fd(), false, &shared.wake, 10);
            }
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
}

/// Moves frames between the queues and the connection until it closes or
/// the bus stops.
fn serve(shared: &Shared, mut stream: TcpStream) {
    if stream.set_nonblocking(true).is_err() {
        return;
    }
    let _ = stream.set_nodelay(true);
    let fd = stream.as_raw_fd();
    let mut out: Vec<u8> = Vec::with_capacity(2 * MAX_PENDING_OUTPUT);
    let mut inp: Vec<u8> = Vec::with_capacity(4 * MAX_LINE_LEN);
    let mut chunk = [0u8; 8192];
    let server = shared.end == End::Emulator;
    while !shared.stop.load(Ordering::Acquire) {
        let mut busy = false;
        for c in &shared.chans {
            while out.len() < MAX_PENDING_OUTPUT {
                let Some(f) = c.tx.pop() else { break };
                if server {
                    line::format_frame(&mut out, &f, unix_us());
                } else {
                    line::format_send(&mut out, &f);
                }
            }
        }
        if !out.is_empty() {
            match stream.write(&out) {
                Ok(n) => {
                    out.drain(..n);
                    busy |= n > 0;
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => {}
                Err(_) => return,
            }
        }
        match stream.read(&mut chunk) {
            Ok(0) => return,
            Ok(n) => {
                quick_ack(fd);
                inp.extend_from_slice(&chunk[..n]);
                process(shared, &mut inp);
                busy = true;
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {}
            Err(_) => return,
        }
        if !busy {
            wait(fd, !out.is_empty(), &shared.wake, 10);
        }
    }
}

/// Acknowledges at once (Linux resets the flag, so after every read): a
/// peer without TCP_NODELAY that writes the two halves of a message as two
/// segments would otherwise wait for our delayed ACK (40 ms) before it
/// sends the second (Nagle).
fn quick_ack(fd: std::os::fd::RawFd) {
    let one: libc::c_int = 1;
    // SAFETY: valid socket descriptor and option value of the right size.
    unsafe {
        libc::setsockopt(
            fd,
            libc::IPPROTO_TCP,
            libc::TCP_QUICKACK,
            (&raw const one).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    };
}

fn unix_us() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_micros() as u64)
}

/// Parses and routes every complete element in `inp`, keeping a partial
/// one; garbage and bad elements are counted.
fn process(shared: &Shared, inp: &mut Vec<u8>) {
    let server = shared.end == End::Emulator;
    let mut pos = 0;
    loop {
        let rest = &inp[pos..];
        let Some(start) = rest.iter().position(|&c| c == b'<') else {
            if rest.iter().any(|c| !c.is_ascii_whitespace()) {
                Shared::bump(&shared.counters.malformed_lines);
            }
            pos = inp.len();
            break;
        };
        if rest[..start].iter().any(|c| !c.is_ascii_whitespace()) {
            Shared::bump(&shared.counters.malformed_lines);
        }
        let rest = &rest[start..];
        let Some(end) = rest.iter().position(|&c| c == b'>') else {
            if rest.len() > MAX_LINE_LEN {
                Shared::bump(&shared.counters.malformed_lines);
                pos = inp.len();
            } else {
                pos += start;
            }
            break;
        };
        match line::parse(&rest[..=end]) {
            Ok(Element::Send(f)) if server => shared.route(f),
            Ok(Element::Frame(f)) if !server => shared.route(f),
            Ok(Element::Ok) => {}
            _ => Shared::bump(&shared.counters.malformed_lines),
        }
        pos += start + end + 1;
    }
    inp.drain(..pos);
}

/// Splits `inp` into elements like the I/O thread does and parses them:
/// returns (frames parsed, elements rejected). For tests and fuzzing.
pub fn parse_stream(inp: &[u8], server: bool) -> (u64, u64) {
    let shared = match new_shared(if server { End::Emulator } else { End::Rig }, 1) {
        Ok(s) => s,
        Err(_) => return (0, 0),
    };
    shared.chans[0].receiving.store(true, Ordering::Release);
    let mut buf = inp.to_vec();
    process(&shared, &mut buf);
    let c = counters(&shared);
    (
        shared.chans[0].rx.len() as u64 + c.unknown_ids + c.rx_overruns,
        c.malformed_lines,
    )
}
