//! Service names under the per-run prefix `mannhil/<run_id>/` and the QoS of
//! each service.
//!
//! | service                 | pattern      | QoS                                              |
//! |-------------------------|--------------|--------------------------------------------------|
//! | `…/state`, `…/control`  | pub/sub      | ring of [`STEP_BUFFER`], safe overflow, no history, 1 publisher, ≤2 subscribers |
//! | `…/hello`, `…/hello_ack`| pub/sub      | history 1, so a late subscriber still gets it    |
//! | `…/state_event`, `…/control_event` | event | 1 notifier, ≤2 listeners (event wait mode only) |

use core::fmt;
use std::str::FromStr;

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::{ServiceName, ZeroCopySend, ipc};
use iceoryx2::service::port_factory::{event, publish_subscribe};

use super::error::OpenError;
use super::wire::StepHeader;

/// Root of every mannhil service name.
pub const SERVICE_PREFIX: &str = "mannhil";
/// Subscriber ring size of the `state` and `control` services; with safe
/// overflow the oldest sample is dropped when a slow reader falls behind.
pub const STEP_BUFFER: usize = 4;
/// Subscribers allowed on `state`/`control`: the peer plus one observer.
pub const MAX_STEP_SUBSCRIBERS: usize = 2;

/// The id of one run; every service of the run lives under it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RunId(pub u64);

impl RunId {
    /// A fresh id from the monotonic and real-time clocks and the process id.
    pub fn generate() -> Self {
        let wall = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let mut z = wall ^ crate::clock::now_ns().rotate_left(32) ^ u64::from(std::process::id());
        // splitmix64 finaliser, so ids generated close together differ in every digit.
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        Self(z ^ (z >> 31))
    }

    /// The id in [`RUN_ID_ENV`] (set by `mannhil run --plant-cmd` for the
    /// plant it starts); `None` when unset or not hex.
    pub fn from_env() -> Option<Self> {
        std::env::var(RUN_ID_ENV).ok()?.parse().ok()
    }
}

/// The environment variable that hands a spawned plant its run id.
pub const RUN_ID_ENV: &str = "MANNHIL_RUN_ID";

/// Rendered as 16 lower-case hex digits.
impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

/// Parses the hex rendering (with or without leading zeros or `0x`).
impl FromStr for RunId {
    type Err = std::num::ParseIntError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        u64::from_str_radix(s.trim_start_matches("0x"), 16).map(Self)
    }
}

/// The full names of all services of one run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceNames {
    /// `mannhil/<run_id>/state`
    pub state: String,
    /// `mannhil/<run_id>/control`
    pub control: String,
    /// `mannhil/<run_id>/hello`
    pub hello: String,
    /// `mannhil/<run_id>/hello_ack`
    pub hello_ack: String,
    /// `mannhil/<run_id>/state_event`
    pub state_event: String,
    /// `mannhil/<run_id>/control_event`
    pub control_event: String,
}

impl ServiceNames {
    /// The names of the services of `run_id`.
    pub fn new(run_id: RunId) -> Self {
        let name = |leaf: &str| format!("{SERVICE_PREFIX}/{run_id}/{leaf}");
        Self {
            state: name("state"),
            control: name("control"),
            hello: name("hello"),
            hello_ack: name("hello_ack"),
            state_event: name("state_event"),
            control_event: name("control_event"),
        }
    }
}

/// The bounds every message type of a service meets.
pub(crate) trait Wire: core::fmt::Debug + Copy + ZeroCopySend + 'static {}

impl<T: core::fmt::Debug + Copy + ZeroCopySend + 'static> Wire for T {}

/// A step service (`state` or `control`) carrying `T` under a [`StepHeader`].
pub(crate) type StepService<T> = publish_subscribe::PortFactory<ipc::Service, T, StepHeader>;
/// Publisher of a step service.
pub(crate) type StepPublisher<T> = Publisher<ipc::Service, T, StepHeader>;
/// A step sample loaned ahead of its message, still uninitialised.
pub(crate) type StepLoan<T> = iceoryx2::sample_mut_uninit::SampleMutUninit<
    ipc::Service,
    core::mem::MaybeUninit<T>,
    StepHeader,
>;
/// Subscriber of a step service.
pub(crate) type StepSubscriber<T> = Subscriber<ipc::Service, T, StepHeader>;
/// A handshake service (`hello` or `hello_ack`) carrying `T`.
pub(crate) type HelloService<T> = publish_subscribe::PortFactory<ipc::Service, T, ()>;
/// An event service.
pub(crate) type EventService = event::PortFactory<ipc::Service>;
/// Notifier of an event service.
pub(crate) type EventNotifier = Notifier<ipc::Service>;
/// Listener of an event service.
pub(crate) type EventListener = Listener<ipc::Service>;

fn service_name(name: &str) -> Result<ServiceName, OpenError> {
    ServiceName::new(name).map_err(|source| OpenError::Name {
        name: name.to_owned(),
        source,
    })
}

/// Opens or creates the step service `name` with the step QoS.
pub(crate) fn open_step<T>(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<StepService<T>, OpenError>
where
    T: Wire,
{
    node.service_builder(&service_name(name)?)
        .publish_subscribe::<T>()
        .user_header::<StepHeader>()
        .subscriber_max_buffer_size(STEP_BUFFER)
        .enable_safe_overflow(true)
        .history_size(0)
        .max_publishers(1)
        .max_subscribers(MAX_STEP_SUBSCRIBERS)
        .open_or_create()
        .map_err(|source| OpenError::Service {
            name: name.to_owned(),
            source,
        })
}

/// Opens or creates the handshake service `name` (history 1).
pub(crate) fn open_hello<T>(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<HelloService<T>, OpenError>
where
    T: Wire,
{
    node.service_builder(&service_name(name)?)
        .publish_subscribe::<T>()
        .subscriber_max_buffer_size(1)
        .enable_safe_overflow(true)
        .history_size(1)
        .max_publishers(1)
        .max_subscribers(MAX_STEP_SUBSCRIBERS)
        .open_or_create()
        .map_err(|source| OpenError::Service {
            name: name.to_owned(),
            source,
        })
}

/// Opens or creates the event service `name`.
pub(crate) fn open_event(node: &Node<ipc::Service>, name: &str) -> Result<EventService, OpenError> {
    node.service_builder(&service_name(name)?)
        .event()
        .max_notifiers(1)
        .max_listeners(MAX_STEP_SUBSCRIBERS)
        .open_or_create()
        .map_err(|source| OpenError::Event {
            name: name.to_owned(),
            source,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_per_run_and_hex() {
        let names = ServiceNames::new(RunId(0xab));
        assert_eq!(names.state, "mannhil/00000000000000ab/state");
        assert_eq!(
            names.control_event,
            "mannhil/00000000000000ab/control_event"
        );
        assert_eq!("00000000000000ab".parse::<RunId>().unwrap(), RunId(0xab));
        assert_eq!("0xab".parse::<RunId>().unwrap(), RunId(0xab));
        assert_ne!(RunId::generate(), RunId::generate());
    }
}
