//! What both endpoints open the same way: the session (an iceoryx2 node or
//! a Zenoh session), the handshake pair and the step link, with the
//! directions swapped by side.

use super::any::{AnyHandshake, AnyLink, Transport};
use super::decode::Plain;
use super::error::OpenError;
use super::handshake::Handshake;
use super::link::{Direction, Link, WaitMode};
use super::services::{RunId, ServiceNames, Wire};

/// Which end of a run is opening its services.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// Publishes `state` and `hello`; receives `control` and `hello_ack`.
    Plant,
    /// Publishes `control` and `hello_ack`; receives `state` and `hello`.
    Controller,
}

/// An endpoint's services: the handshake pair and the step link.
pub(crate) type Opened<HOut, HIn, Out, In> = (AnyHandshake<HOut, HIn>, AnyLink<Out, In>);

/// The names one side opens its services under, the directions swapped by
/// side.
struct SideNames<'a> {
    /// The iceoryx2 node's name.
    node: &'static str,
    /// The handshake service it publishes: leaf and full name.
    hello_out: (&'static str, &'a str),
    /// The handshake service it receives: leaf and full name.
    hello_in: (&'static str, &'a str),
    /// The step direction it publishes.
    out: Direction<'a>,
    /// The step direction it receives.
    inbound: Direction<'a>,
}

impl<'a> SideNames<'a> {
    /// The names of `side` among the run's `names`.
    fn new(names: &'a ServiceNames, side: Side) -> Self {
        let state = Direction {
            leaf: "state",
            event_leaf: "state_event",
            step: &names.state,
            event: &names.state_event,
        };
        let control = Direction {
            leaf: "control",
            event_leaf: "control_event",
            step: &names.control,
            event: &names.control_event,
        };
        let hello = ("hello", names.hello.as_str());
        let hello_ack = ("hello_ack", names.hello_ack.as_str());
        let (node, (hello_out, hello_in), (out, inbound)) = match side {
            Side::Plant => ("mannhil-plant", (hello, hello_ack), (state, control)),
            Side::Controller => ("mannhil-controller", (hello_ack, hello), (control, state)),
        };
        SideNames {
            node,
            hello_out,
            hello_in,
            out,
            inbound,
        }
    }
}

/// Opens (or creates) all services of `run_id` for `side` on `transport`.
pub(crate) fn open_side<HOut, HIn, Out, In>(
    side: Side,
    run_id: RunId,
    mode: WaitMode,
    transport: &Transport,
) -> Result<Opened<HOut, HIn, Out, In>, OpenError>
where
    HOut: Wire + Plain,
    HIn: Wire + Plain,
    Out: Wire + Plain + Default,
    In: Wire + Plain,
{
    let names = ServiceNames::new(run_id);
    let side_names = SideNames::new(&names, side);
    match transport {
        Transport::Iceoryx2 => open_ipc(side_names, run_id, mode),
        #[cfg(feature = "zenoh")]
        Transport::Zenoh(settings) => open_zenoh(side_names, &names, side, run_id, settings),
    }
}

/// Opens the services of one side over iceoryx2, on a node of its own.
fn open_ipc<HOut, HIn, Out, In>(
    names: SideNames<'_>,
    run_id: RunId,
    mode: WaitMode,
) -> Result<Opened<HOut, HIn, Out, In>, OpenError>
where
    HOut: Wire + Plain,
    HIn: Wire + Plain,
    Out: Wire + Plain + Default,
    In: Wire + Plain,
{
    let node = super::node::create_node(names.node)?;
    let handshake = Handshake::open(&node, names.hello_out, names.hello_in)?;
    let link = Link::open(node, run_id.0, mode, names.out, names.inbound)?;
    Ok((AnyHandshake::Ipc(handshake), AnyLink::Ipc(link)))
}

/// Opens the services of `side` over Zenoh, on a session of its own with
/// `settings`; `run_names` names its liveliness tokens.
#[cfg(feature = "zenoh")]
fn open_zenoh<HOut, HIn, Out, In>(
    names: SideNames<'_>,
    run_names: &ServiceNames,
    side: Side,
    run_id: RunId,
    settings: &super::zenoh::ZenohSettings,
) -> Result<Opened<HOut, HIn, Out, In>, OpenError>
where
    HOut: Wire + Plain,
    HIn: Wire + Plain,
    Out: Wire + Plain + Default,
    In: Wire + Plain,
{
    use super::zenoh::{ZHandshake, ZLink, link::ZDirection, open_session};
    let session = open_session(settings)?;
    let handshake = ZHandshake::open(&session, names.hello_out, names.hello_in)?;
    let tokens = (run_names.alive(side), run_names.alive(side.peer()));
    let link = ZLink::open(
        session,
        run_id.0,
        ZDirection {
            leaf: names.out.leaf,
            key: names.out.step,
        },
        ZDirection {
            leaf: names.inbound.leaf,
            key: names.inbound.step,
        },
        (&tokens.0, &tokens.1),
    )?;
    Ok((AnyHandshake::Zenoh(handshake), AnyLink::Zenoh(link)))
}

#[cfg(feature = "zenoh")]
impl Side {
    /// The other end.
    pub(crate) fn peer(self) -> Side {
        match self {
            Side::Plant => Side::Controller,
            Side::Controller => Side::Plant,
        }
    }

    /// `plant` or `controller`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Side::Plant => "plant",
            Side::Controller => "controller",
        }
    }
}

#[cfg(feature = "zenoh")]
impl ServiceNames {
    /// The liveliness token of `side` over Zenoh, `mannhil/<run_id>/alive/<side>`.
    pub(crate) fn alive(&self, side: Side) -> String {
        let prefix = self.state.trim_end_matches("state");
        format!("{prefix}alive/{}", side.name())
    }
}
