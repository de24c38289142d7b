//! The hello / hello-ack exchange over Zenoh. Zenoh keeps no history for a
//! subscriber that comes later, so a side waiting for its answer sends its
//! own message again every [`RESEND`] until the answer comes.

use core::marker::PhantomData;
use core::time::Duration;
use std::time::Instant;

use zenoh::handlers::{FifoChannel, FifoChannelHandler};
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;
use zenoh::{Session, Wait};

use super::declare_error;
use super::link::write_plain;
use crate::transport::decode::{Plain, from_bytes};
use crate::transport::error::{OpenError, ReceiveError, SendError};

/// How often an unanswered message goes out again.
const RESEND: Duration = Duration::from_millis(50);

/// Sends `Out` on one key and receives `In` on the other.
pub(crate) struct ZHandshake<Out: Plain, In: Plain> {
    out_leaf: &'static str,
    in_leaf: &'static str,
    publisher: Publisher<'static>,
    subscriber: Subscriber<FifoChannelHandler<Sample>>,
    /// The last message sent, sent again while waiting.
    last: std::cell::RefCell<Option<Vec<u8>>>,
    _types: PhantomData<(Out, In)>,
}

impl<Out: Plain, In: Plain> ZHandshake<Out, In> {
    /// Declares the publisher of `out` and the subscriber of `inbound` (leaf, key).
    pub(crate) fn open(
        session: &Session,
        (out_leaf, out): (&'static str, &str),
        (in_leaf, inbound): (&'static str, &str),
    ) -> Result<Self, OpenError> {
        let publisher = session
            .declare_publisher(out.to_owned())
            .congestion_control(CongestionControl::Block)
            .wait()
            .map_err(declare_error(format!("declaring the publisher of {out}")))?;
        let subscriber = session
            .declare_subscriber(inbound.to_owned())
            .with(FifoChannel::new(64))
            .wait()
            .map_err(declare_error(format!(
                "declaring the subscriber of {inbound}"
            )))?;
        Ok(Self {
            out_leaf,
            in_leaf,
            publisher,
            subscriber,
            last: std::cell::RefCell::new(None),
            _types: PhantomData,
        })
    }

    /// Sends `msg`, and keeps it to send again while [`wait`](Self::wait)ing.
    pub(crate) fn send(&self, msg: Out) -> Result<(), SendError> {
        let mut bytes = vec![0; size_of::<Out>()];
        write_plain(&mut bytes, &msg);
        self.put(&bytes)?;
        *self.last.borrow_mut() = Some(bytes);
        Ok(())
    }

    fn put(&self, bytes: &[u8]) -> Result<(), SendError> {
        self.publisher
            .put(bytes)
            .wait()
            .map_err(|e| SendError::Zenoh {
                service: self.out_leaf,
                message: e.to_string(),
            })
    }

    /// Waits up to `timeout` for the peer's message, sending ours again
    /// every [`RESEND`] for a peer that subscribed after it went out.
    pub(crate) fn wait(&self, timeout: Duration) -> Result<Option<In>, ReceiveError> {
        let deadline = Instant::now() + timeout;
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Ok(None);
            }
            let until = deadline.min(now + RESEND);
            match self.subscriber.recv_deadline(until) {
                Ok(Some(sample)) => {
                    return from_bytes(&sample.payload().to_bytes())
                        .map(Some)
                        .map_err(|source| ReceiveError::Malformed {
                            service: self.in_leaf,
                            source,
                        });
                }
                Ok(None) => {}
                Err(e) => {
                    return Err(ReceiveError::Zenoh {
                        service: self.in_leaf,
                        message: e.to_string(),
                    });
                }
            }
            if let Some(bytes) = self.last.borrow().as_deref() {
                self.put(bytes).map_err(|e| ReceiveError::Zenoh {
                    service: self.out_leaf,
                    message: e.to_string(),
                })?;
            }
        }
    }
}
