//! The step link over Zenoh: one publisher, one subscriber, the sequence
//! numbering and the peer's liveliness, as the iceoryx2 link has them.

use core::marker::PhantomData;
use core::time::Duration;
use std::time::Instant;

use zenoh::handlers::{FifoChannel, FifoChannelHandler};
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::{Sample, SampleKind};
use zenoh::{Session, Wait};

use super::declare_error;
use crate::clock::now_ns;
use crate::transport::decode::{Plain, from_bytes};
use crate::transport::error::{OpenError, ReceiveError, SendError};
use crate::transport::link::{Published, stamp_header};
use crate::transport::peer::PeerStatus;
use crate::transport::wire::{PROTOCOL_VERSION, StepHeader};

/// Messages a subscriber holds before Zenoh drops the newest (the loop
/// takes one per period; a deeper queue only hides a stalled reader).
const QUEUE: usize = 16;

const HEADER: usize = size_of::<StepHeader>();

/// The key names of one direction and of the two liveliness tokens.
pub(crate) struct ZDirection<'a> {
    /// `state` or `control`.
    pub(crate) leaf: &'static str,
    /// Its full key, `mannhil/<run_id>/<leaf>`.
    pub(crate) key: &'a str,
}

/// A bidirectional step link over Zenoh sending `Out` and receiving `In`.
pub(crate) struct ZLink<Out: Plain, In: Plain> {
    run_id: u64,
    next_seq: u64,
    out_leaf: &'static str,
    in_leaf: &'static str,
    publisher: Publisher<'static>,
    subscriber: Subscriber<FifoChannelHandler<Sample>>,
    peer: Subscriber<FifoChannelHandler<Sample>>,
    peer_status: PeerStatus,
    /// Header then message, written in place before each put.
    buf: Vec<u8>,
    _token: LivelinessToken,
    _session: Session,
    _types: PhantomData<(Out, In)>,
}

impl<Out: Plain + Default, In: Plain> ZLink<Out, In> {
    /// Declares both directions on `session` and this side's liveliness
    /// token `own_token`, and watches the peer's `peer_token`.
    pub(crate) fn open(
        session: Session,
        run_id: u64,
        out: ZDirection<'_>,
        inbound: ZDirection<'_>,
        (own_token, peer_token): (&str, &str),
    ) -> Result<Self, OpenError> {
        let publisher = session
            .declare_publisher(out.key.to_owned())
            .congestion_control(CongestionControl::Drop)
            .priority(Priority::RealTime)
            .express(true)
            .wait()
            .map_err(declare_error(format!(
                "declaring the publisher of {}",
                out.key
            )))?;
        let subscriber = session
            .declare_subscriber(inbound.key.to_owned())
            .with(FifoChannel::new(QUEUE))
            .wait()
            .map_err(declare_error(format!(
                "declaring the subscriber of {}",
                inbound.key
            )))?;
        let token = session
            .liveliness()
            .declare_token(own_token.to_owned())
            .wait()
            .map_err(declare_error(format!("declaring the token {own_token}")))?;
        let peer = session
            .liveliness()
            .declare_subscriber(peer_token.to_owned())
            .history(true)
            .with(FifoChannel::new(QUEUE))
            .wait()
            .map_err(declare_error(format!("watching the token {peer_token}")))?;
        Ok(Self {
            run_id,
            next_seq: 0,
            out_leaf: out.leaf,
            in_leaf: inbound.leaf,
            publisher,
            subscriber,
            peer,
            peer_status: PeerStatus::NotSeen,
            buf: vec![0; HEADER + size_of::<Out>()],
            _token: token,
            _session: session,
            _types: PhantomData,
        })
    }

    /// As the iceoryx2 link's `publish`: `fill` writes header and message,
    /// the link stamps version, run id, seq and `publish_ns`, then puts the
    /// bytes (Zenoh copies them into its own buffer).
    pub(crate) fn publish(
        &mut self,
        fill: impl FnOnce(&mut StepHeader, &mut Out),
        stamp: impl FnOnce(&mut Out, u64),
    ) -> Result<Published, SendError> {
        let seq = self.next_seq;
        let mut header = StepHeader::default();
        let mut msg = Out::default();
        fill(&mut header, &mut msg);
        let publish_ns = stamp_header(&mut header, self.run_id, seq);
        stamp(&mut msg, publish_ns);
        write_plain(&mut self.buf[..HEADER], &header);
        write_plain(&mut self.buf[HEADER..], &msg);
        self.publisher
            .put(self.buf.as_slice())
            .wait()
            .map_err(|e| SendError::Zenoh {
                service: self.out_leaf,
                message: e.to_string(),
            })?;
        self.next_seq += 1;
        Ok(Published { seq, publish_ns })
    }

    /// The oldest pending message, if any, decoded and checked.
    pub(crate) fn try_receive(&mut self) -> Result<Option<(StepHeader, In)>, ReceiveError> {
        match self.subscriber.try_recv() {
            Ok(Some(sample)) => self.decode(&sample).map(Some),
            Ok(None) => Ok(None),
            Err(e) => Err(self.receive_error(e)),
        }
    }

    /// Blocks on Zenoh's channel until a message comes or the
    /// `CLOCK_MONOTONIC` time `deadline_ns` passes (`None`).
    pub(crate) fn wait(
        &mut self,
        deadline_ns: u64,
    ) -> Result<Option<(StepHeader, In)>, ReceiveError> {
        let now = now_ns();
        if now >= deadline_ns {
            return self.try_receive();
        }
        let until = Instant::now() + Duration::from_nanos(deadline_ns - now);
        match self.subscriber.recv_deadline(until) {
            Ok(Some(sample)) => self.decode(&sample).map(Some),
            Ok(None) => Ok(None),
            Err(e) => Err(self.receive_error(e)),
        }
    }

    /// The peer's status from its liveliness token: not seen until it
    /// appears, gone once it disappears (its process ended, its session
    /// closed, or its link's lease ran out).
    pub(crate) fn peer_status(&mut self) -> PeerStatus {
        while let Ok(Some(sample)) = self.peer.try_recv() {
            self.peer_status = match (self.peer_status, sample.kind()) {
                (PeerStatus::Gone, _) => PeerStatus::Gone,
                (_, SampleKind::Put) => PeerStatus::Alive,
                (_, SampleKind::Delete) => PeerStatus::Gone,
            };
        }
        self.peer_status
    }

    fn decode(&self, sample: &Sample) -> Result<(StepHeader, In), ReceiveError> {
        decode_step(self.in_leaf, &sample.payload().to_bytes())
    }

    fn receive_error(&self, e: zenoh::Error) -> ReceiveError {
        ReceiveError::Zenoh {
            service: self.in_leaf,
            message: e.to_string(),
        }
    }
}

/// How long closing the session may take. Closing towards a healthy peer
/// takes milliseconds; towards one behind a pulled cable Zenoh would wait
/// on its connectors for seconds, with nothing left to tell the peer.
const CLOSE_TIMEOUT: Duration = Duration::from_millis(250);

impl<Out: Plain, In: Plain> Drop for ZLink<Out, In> {
    /// Closes the session first, on a thread of its own and waiting at most
    /// [`CLOSE_TIMEOUT`] for it (Zenoh's own close timeout is not public),
    /// so that neither the close nor the undeclarations of the fields after
    /// it wait on a dead link.
    fn drop(&mut self) {
        let session = self._session.clone();
        let (closed, done) = std::sync::mpsc::channel();
        let closing = std::thread::Builder::new()
            .name("zenoh-close".into())
            .spawn(move || {
                let _ = session.close().wait();
                let _ = closed.send(());
            });
        if closing.is_ok() {
            let _ = done.recv_timeout(CLOSE_TIMEOUT);
        }
    }
}

/// A header and an `In` from one payload: the version first (so an older
/// peer is told as such), then the exact length of the message.
pub(crate) fn decode_step<In: Plain>(
    service: &'static str,
    bytes: &[u8],
) -> Result<(StepHeader, In), ReceiveError> {
    let malformed = |source| ReceiveError::Malformed { service, source };
    let header: StepHeader = from_bytes(&bytes[..HEADER.min(bytes.len())]).map_err(malformed)?;
    if header.protocol_version != PROTOCOL_VERSION {
        return Err(ReceiveError::ProtocolVersion {
            service,
            got: header.protocol_version,
            expected: PROTOCOL_VERSION,
        });
    }
    let msg = from_bytes(&bytes[HEADER..]).map_err(malformed)?;
    Ok((header, msg))
}

/// Copies `value`'s bytes into `out` (exactly `size_of::<T>()` long).
pub(crate) fn write_plain<T: Plain>(out: &mut [u8], value: &T) {
    assert_eq!(
        out.len(),
        size_of::<T>(),
        "write_plain: wrong buffer length"
    );
    // SAFETY: `T: Plain` is repr(C) without padding, so all its bytes are
    // initialised; `out` holds exactly that many bytes and does not overlap.
    unsafe {
        core::ptr::copy_nonoverlapping(
            (value as *const T).cast::<u8>(),
            out.as_mut_ptr(),
            size_of::<T>(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transport::wire::StateMsg;

    fn bytes_of(header: &StepHeader, msg: &StateMsg) -> Vec<u8> {
        let mut buf = vec![0; HEADER + size_of::<StateMsg>()];
        write_plain(&mut buf[..HEADER], header);
        write_plain(&mut buf[HEADER..], msg);
        buf
    }

    #[test]
    fn a_message_survives_the_bytes() {
        let header = StepHeader {
            protocol_version: PROTOCOL_VERSION,
            seq: 7,
            tick: 9,
            ..StepHeader::default()
        };
        let msg = StateMsg {
            t: 0.25,
            n: 3,
            ..StateMsg::default()
        };
        let (h, m): (StepHeader, StateMsg) =
            decode_step("state", &bytes_of(&header, &msg)).unwrap();
        assert_eq!((h.seq, h.tick, m.t, m.n), (7, 9, 0.25, 3));
    }

    #[test]
    fn another_version_and_a_short_message_are_refused_by_name() {
        let header = StepHeader {
            protocol_version: PROTOCOL_VERSION - 1,
            ..StepHeader::default()
        };
        let bytes = bytes_of(&header, &StateMsg::default());
        let e = decode_step::<StateMsg>("state", &bytes)
            .unwrap_err()
            .to_string();
        assert!(e.contains("protocol version"), "{e}");
        let header = StepHeader {
            protocol_version: PROTOCOL_VERSION,
            ..StepHeader::default()
        };
        let bytes = bytes_of(&header, &StateMsg::default());
        let e = decode_step::<StateMsg>("state", &bytes[..bytes.len() - 8])
            .unwrap_err()
            .to_string();
        assert!(e.contains("StateMsg") && e.contains("length"), "{e}");
        let e = decode_step::<StateMsg>("state", &bytes[..10])
            .unwrap_err()
            .to_string();
        assert!(e.contains("StepHeader"), "{e}");
    }
}
