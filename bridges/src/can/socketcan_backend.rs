//! [`SocketCanBackend`]: a Linux SocketCAN raw socket (`can:IFACE[,fd]`).

use socketcan::{
    CanAnyFrame, CanDataFrame, CanFdFrame, CanFdSocket, CanFilter, CanFrame as ScFrame, CanSocket,
    EmbeddedFrame, ExtendedId, Id, Socket, SocketOptions, StandardId,
};

use super::backend::{BusCounters, CanBackend, TxFull, monotonic_ns};
use super::frame::CanFrame;
use crate::link::LinkError;

#[derive(Debug)]
enum Sock {
    Classic(CanSocket),
    Fd(CanFdSocket),
}

/// One non-blocking SocketCAN socket, filtered to one channel's incoming
/// identifiers. The kernel queues frames; a full transmit queue (`ENOBUFS`
/// or `EAGAIN`) is back-pressure.
#[derive(Debug)]
pub struct SocketCanBackend {
    sock: Sock,
    receiving: bool,
    counters: BusCounters,
}

fn id_of(f: &CanFrame) -> Option<Id> {
    if f.extended {
        ExtendedId::new(f.id).map(Id::Extended)
    } else {
        StandardId::new(f.id as u16).map(Id::Standard)
    }
}

fn from_parts(id: Id, fd: bool, data: &[u8]) -> Option<CanFrame> {
    let (raw, ext) = match id {
        Id::Standard(s) => (u32::from(s.as_raw()), false),
        Id::Extended(e) => (e.as_raw(), true),
    };
    CanFrame::new(raw, ext, fd, data)
}

impl SocketCanBackend {
    /// Opens `iface` (an FD socket when `fd`), non-blocking, receiving only
    /// the standard identifiers `ids`.
    ///
    /// # Errors
    ///
    /// The interface does not exist or SocketCAN is not available.
    pub fn open(iface: &str, fd: bool, ids: &[u32]) -> Result<Self, LinkError> {
        let err = |e: std::io::Error| LinkError::Transport {
            transport: "can",
            message: format!("cannot open SocketCAN interface {iface}: {e}"),
        };
        let filters: Vec<CanFilter> = ids.iter().map(|&id| CanFilter::new(id, 0x7FF)).collect();
        let sock = if fd {
            let s = CanFdSocket::open(iface).map_err(err)?;
            s.set_nonblocking(true).map_err(err)?;
            s.set_filters(&filters).map_err(err)?;
            Sock::Fd(s)
        } else {
            let s = CanSocket::open(iface).map_err(err)?;
            s.set_nonblocking(true).map_err(err)?;
            s.set_filters(&filters).map_err(err)?;
            Sock::Classic(s)
        };
        Ok(Self {
            sock,
            receiving: false,
            counters: BusCounters::default(),
        })
    }

    fn read(&mut self) -> Option<CanFrame> {
        match &self.sock {
            Sock::Classic(s) => match s.read_frame().ok()? {
                ScFrame::Data(d) => from_parts(d.id(), false, d.data()),
                _ => None,
            },
            Sock::Fd(s) => match s.read_frame().ok()? {
                CanAnyFrame::Normal(d) => from_parts(d.id(), false, d.data()),
                CanAnyFrame::Fd(d) => from_parts(d.id(), true, d.data()),
                _ => None,
            },
        }
    }
}

impl CanBackend for SocketCanBackend {
    fn try_send(&mut self, frame: &CanFrame) -> Result<(), TxFull> {
        let id = id_of(frame).ok_or(TxFull)?;
        let ok = match (&self.sock, frame.fd) {
            (Sock::Fd(s), true) => {
                CanFdFrame::new(id, frame.data()).is_some_and(|f| s.write_frame(&f).is_ok())
            }
            (Sock::Fd(s), false) => {
                CanDataFrame::new(id, frame.data()).is_some_and(|f| s.write_frame(&f).is_ok())
            }
            (Sock::Classic(s), false) => {
                CanDataFrame::new(id, frame.data()).is_some_and(|f| s.write_frame(&f).is_ok())
            }
            (Sock::Classic(_), true) => false,
        };
        if ok { Ok(()) } else { Err(TxFull) }
    }

    fn try_recv(&mut self) -> Option<(CanFrame, u64)> {
        // A closed link drains and drops what the kernel queued.
        loop {
            let f = self.read()?;
            if self.receiving {
                return Some((f, monotonic_ns()));
            }
        }
    }

    fn tx_free(&self) -> Option<usize> {
        None
    }

    fn set_receiving(&mut self, on: bool) {
        self.receiving = false;
        while self.read().is_some() {}
        self.receiving = on;
    }

    fn counters(&self) -> BusCounters {
        self.counters
    }
}
