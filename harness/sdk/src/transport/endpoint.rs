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
    let (node_name, (hello_out, hello_in), (out, inbound)) = match side {
        Side::Plant => ("mannhil-plant", (hello, hello_ack), (state, control)),
        Side::Controller => ("mannhil-controller", (hello_ack, hello), (control, state)),
    };
    match transport {
        Transport::Iceoryx2 => {
            let node = super::node::create_node(node_name)?;
            let handshake = Handshake::open(&node, hello_out, hello_in)?;
            let link = Link::open(node, run_id.0, mode, out, inbound)?;
            Ok((AnyHandshake::Ipc(handshake), AnyLink::Ipc(link)))
        }
        #[cfg(feature = "zenoh")]
        Transport::Zenoh(settings) => {
            use super::zenoh::{ZHandshake, ZLink, link::ZDirection, open_session};
            let session = open_session(settings)?;
            let handshake = ZHandshake::open(&session, hello_out, hello_in)?;
            let tokens = (names.alive(side), names.alive(side.peer()));
            let link = ZLink::open(
                session,
                run_id.0,
                ZDirection {
                    leaf: out.leaf,
                    key: out.step,
                },
                ZDirection {
                    leaf: inbound.leaf,
                    key: inbound.step,
                },
                (&tokens.0, &tokens.1),
            )?;
            Ok((AnyHandshake::Zenoh(handshake), AnyLink::Zenoh(link)))
        }
    }
}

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

impl ServiceNames {
    /// The liveliness token of `side` over Zenoh, `mannhil/<run_id>/alive/<side>`.
    pub(crate) fn alive(&self, side: Side) -> String {
        let prefix = self.state.trim_end_matches("state");
        format!("{prefix}alive/{}", side.name())
    }
}
