//! What both endpoints open the same way: the node, the handshake pair and
//! the step link, with the directions swapped by side.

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
pub(crate) type Opened<HOut, HIn, Out, In> = (Handshake<HOut, HIn>, Link<Out, In>);

/// Creates `side`'s node and opens (or creates) all services of `run_id`.
pub(crate) fn open_side<HOut, HIn, Out, In>(
    side: Side,
    run_id: RunId,
    mode: WaitMode,
) -> Result<Opened<HOut, HIn, Out, In>, OpenError>
where
    HOut: Wire,
    HIn: Wire,
    Out: Wire + Default,
    In: Wire,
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
    let node = super::node::create_node(node_name)?;
    let handshake = Handshake::open(&node, hello_out, hello_in)?;
    let link = Link::open(node, run_id.0, mode, out, inbound)?;
    Ok((handshake, link))
}
