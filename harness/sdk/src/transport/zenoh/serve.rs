//! Runs asked for over the network: a plant node that serves one run after
//! another (`mannhil plant-node --serve`) answers a [`ServeRequest`] — the
//! run id, rate, length and wait of the next run — on the key
//! [`SERVE_KEY`], then closes its desk and runs the plant under that run id
//! on the same endpoint; the asking side (`mannhil bench --plant-peer`)
//! then starts the controller of that run id (docs/protocol.md §8).
//!
//! The request is a Zenoh query, so the asker knows it was taken (an empty
//! reply) or refused (an error reply with the reason in words) before it
//! starts its controller. Only these four values cross: a remote asker
//! cannot set any other key of the node's config. A query without a
//! payload is a probe ([`probe`]): answered at once, nothing run.

use core::time::Duration;
use std::time::Instant;

use zenoh::handlers::{FifoChannel, FifoChannelHandler};
use zenoh::query::{Query, Queryable};
use zenoh::{Session, Wait};

use super::{ZenohSettings, declare_error, open_session};
use crate::transport::decode::{Plain, WireError, from_bytes};
use crate::transport::error::OpenError;
use crate::transport::wire::PROTOCOL_VERSION;

/// The key a serving node answers requests on.
pub const SERVE_KEY: &str = "mannhil/serve";

/// `ServeRequest::wait_mode` for busy-polling.
pub const SERVE_WAIT_POLL: u32 = 0;
/// `ServeRequest::wait_mode` for blocking waits.
pub const SERVE_WAIT_EVENT: u32 = 1;

/// The next run a serving node is asked to run (32 bytes).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub struct ServeRequest {
    /// Always [`PROTOCOL_VERSION`].
    pub protocol_version: u32,
    /// [`SERVE_WAIT_POLL`] or [`SERVE_WAIT_EVENT`].
    pub wait_mode: u32,
    /// The run id the controller will use.
    pub run_id: u64,
    /// The tick rate, Hz.
    pub rate_hz: f64,
    /// The run's length, s.
    pub duration_s: f64,
}

// SAFETY: #[repr(C)] of u32, u32, u64, f64, f64: no padding (the size test
// below checks it).
unsafe impl Plain for ServeRequest {
    const NAME: &'static str = "ServeRequest";
}

impl ServeRequest {
    /// The request's bytes as they travel.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = vec![0; size_of::<Self>()];
        super::link::write_plain(&mut out, self);
        out
    }
}

/// Why a request was not taken.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The asking session could not be opened.
    #[error(transparent)]
    Open(#[from] OpenError),
    /// No serving node answered within the wait.
    #[error("no plant node serving on {endpoints:?} answered within {waited:?}")]
    Unreachable {
        /// The endpoints asked.
        endpoints: Vec<String>,
        /// How long it was asked.
        waited: Duration,
    },
    /// The node refused the run.
    #[error("the plant node refused the run: {0}")]
    Refused(String),
}

/// Asks the node at `settings`' `connect` endpoints to serve `request`,
/// again every 100 ms until it answers or `within` passes (the node takes
/// requests only between runs).
pub fn request_run(
    settings: &ZenohSettings,
    request: &ServeRequest,
    within: Duration,
) -> Result<(), ServeError> {
    ask(settings, &request.to_bytes(), within)
}

/// Whether a node serves at `settings`' `connect` endpoints, asked as
/// [`request_run`] asks, with an empty payload.
pub fn probe(settings: &ZenohSettings, within: Duration) -> Result<(), ServeError> {
    ask(settings, &[], within)
}

fn ask(settings: &ZenohSettings, payload: &[u8], within: Duration) -> Result<(), ServeError> {
    let session = open_session(settings)?;
    let started = Instant::now();
    let answer = loop {
        if let Some(answer) = ask_once(&session, payload)? {
            break answer;
        }
        if started.elapsed() >= within {
            break Err(ServeError::Unreachable {
                endpoints: settings.connect.clone(),
                waited: within,
            });
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let _ = session.close().wait();
    answer
}

/// One query; `None` when no node answered.
fn ask_once(
    session: &Session,
    payload: &[u8],
) -> Result<Option<Result<(), ServeError>>, ServeError> {
    let replies = session
        .get(SERVE_KEY)
        .payload(payload.to_vec())
        .timeout(Duration::from_millis(500))
        .wait()
        .map_err(declare_error(format!("querying {SERVE_KEY}")))?;
    Ok(replies.recv().ok().map(|reply| match reply.result() {
        Ok(_) => Ok(()),
        Err(refused) => Err(ServeError::Refused(
            String::from_utf8_lossy(&refused.payload().to_bytes()).into_owned(),
        )),
    }))
}

/// A node's desk: the session listening on the node's endpoints and the
/// queryable that takes requests, open only between runs.
pub struct ServeDesk {
    session: Session,
    queryable: Queryable<FifoChannelHandler<Query>>,
}

/// A request taken from the desk, to accept or refuse.
pub struct PendingRun {
    query: Query,
    /// The request, or why its bytes are not one.
    pub request: Result<ServeRequest, WireError>,
}

impl ServeDesk {
    /// Opens the desk on `settings`' endpoints, trying again for up to
    /// `within` while the last run's session still holds them.
    pub fn open(settings: &ZenohSettings, within: Duration) -> Result<ServeDesk, OpenError> {
        let started = Instant::now();
        let session = loop {
            match open_session(settings) {
                Ok(session) => break session,
                Err(e) if started.elapsed() >= within => return Err(e),
                Err(_) => std::thread::sleep(Duration::from_millis(100)),
            }
        };
        let queryable = session
            .declare_queryable(SERVE_KEY)
            .with(FifoChannel::new(8))
            .wait()
            .map_err(declare_error(format!(
                "declaring the queryable {SERVE_KEY}"
            )))?;
        Ok(ServeDesk { session, queryable })
    }

    /// The next request, waiting at most `timeout`; probes are answered
    /// on the way.
    pub fn next(&self, timeout: Duration) -> Option<PendingRun> {
        let until = Instant::now() + timeout;
        loop {
            let query = self.queryable.recv_deadline(until).ok().flatten()?;
            let bytes = query.payload().map(|p| p.to_bytes().into_owned());
            let bytes = bytes.unwrap_or_default();
            if bytes.is_empty() {
                let _ = query.reply(SERVE_KEY, Vec::<u8>::new()).wait();
                continue;
            }
            let request = from_bytes::<ServeRequest>(&bytes);
            return Some(PendingRun { query, request });
        }
    }

    /// Closes the desk's session, freeing its endpoints for the run.
    pub fn close(self) {
        drop(self.queryable);
        let _ = self.session.close().wait();
    }
}

impl PendingRun {
    /// Tells the asker the run is taken.
    pub fn accept(self) -> Result<(), OpenError> {
        self.query
            .reply(SERVE_KEY, Vec::<u8>::new())
            .wait()
            .map_err(declare_error("answering a serve request"))
    }

    /// Tells the asker why the run is refused.
    pub fn refuse(self, reason: &str) -> Result<(), OpenError> {
        self.query
            .reply_err(reason.as_bytes().to_vec())
            .wait()
            .map_err(declare_error("refusing a serve request"))
    }
}

/// Checks a request's version; the error is the refusal's reason.
pub fn check_request(request: &ServeRequest) -> Result<(), String> {
    if request.protocol_version != PROTOCOL_VERSION {
        return Err(format!(
            "protocol_version {} (this node speaks {PROTOCOL_VERSION})",
            request.protocol_version
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_is_32_bytes_and_survives_the_wire() {
        assert_eq!(size_of::<ServeRequest>(), 32);
        let request = ServeRequest {
            protocol_version: PROTOCOL_VERSION,
            wait_mode: SERVE_WAIT_EVENT,
            run_id: 0x1234_5678_9abc,
            rate_hz: 1000.0,
            duration_s: 2.5,
        };
        let back: ServeRequest = from_bytes(&request.to_bytes()).unwrap();
        assert_eq!(back, request);
        assert!(from_bytes::<ServeRequest>(&request.to_bytes()[..31]).is_err());
    }

    #[test]
    fn a_request_of_another_protocol_version_is_refused_naming_it() {
        let request = ServeRequest {
            protocol_version: PROTOCOL_VERSION + 1,
            ..ServeRequest::default()
        };
        let why = check_request(&request).unwrap_err();
        assert!(why.contains("protocol_version"), "{why}");
        assert!(
            check_request(&ServeRequest {
                protocol_version: PROTOCOL_VERSION,
                ..request
            })
            .is_ok()
        );
    }

    fn loopback_port() -> u16 {
        std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free loopback port")
            .port()
    }

    #[test]
    fn a_desk_on_loopback_takes_one_request_and_refuses_the_next_with_its_reason() {
        let endpoint = format!("tcp/127.0.0.1:{}", loopback_port());
        let node = ZenohSettings {
            listen: vec![endpoint.clone()],
            ..ZenohSettings::default()
        };
        let asker = ZenohSettings {
            connect: vec![endpoint],
            ..ZenohSettings::default()
        };
        let desk = ServeDesk::open(&node, Duration::from_secs(5)).unwrap();
        let request = ServeRequest {
            protocol_version: PROTOCOL_VERSION,
            wait_mode: SERVE_WAIT_POLL,
            run_id: 42,
            rate_hz: 500.0,
            duration_s: 1.0,
        };
        let asking = std::thread::spawn(move || {
            probe(&asker, Duration::from_secs(10)).expect("the probe is answered");
            let first = request_run(&asker, &request, Duration::from_secs(10));
            let second = request_run(&asker, &request, Duration::from_secs(10));
            (first, second)
        });
        let taken = desk
            .next(Duration::from_secs(10))
            .expect("the first request");
        assert_eq!(taken.request.as_ref().unwrap(), &request);
        taken.accept().unwrap();
        let refused = desk
            .next(Duration::from_secs(10))
            .expect("the second request");
        refused.refuse("rate_hz 500 is too slow here").unwrap();
        let (first, second) = asking.join().unwrap();
        assert!(first.is_ok(), "{first:?}");
        match second {
            Err(ServeError::Refused(why)) => assert!(why.contains("rate_hz 500"), "{why}"),
            other => panic!("expected a refusal, got {other:?}"),
        }
        desk.close();
    }

    #[test]
    fn nobody_serving_is_reported_after_the_wait() {
        let endpoint = format!("tcp/127.0.0.1:{}", loopback_port());
        let asker = ZenohSettings {
            connect: vec![endpoint.clone()],
            ..ZenohSettings::default()
        };
        let started = Instant::now();
        let answer = probe(&asker, Duration::from_millis(600));
        match answer {
            Err(ServeError::Unreachable { endpoints, .. }) => assert_eq!(endpoints, [endpoint]),
            other => panic!("expected unreachable, got {other:?}"),
        }
        assert!(started.elapsed() < Duration::from_secs(10));
    }
}
