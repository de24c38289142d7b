//! The iceoryx2 node every endpoint owns.

use iceoryx2::node::Node;
use iceoryx2::prelude::{NodeBuilder, NodeName, SignalHandlingMode, ipc};

use super::error::OpenError;

/// Creates a node named `name`. iceoryx2's own signal handling is disabled:
/// the harness decides what SIGINT/SIGTERM do.
pub(crate) fn create_node(name: &str) -> Result<Node<ipc::Service>, OpenError> {
    let name = NodeName::new(name).map_err(|_| OpenError::NodeName(name.to_owned()))?;
    NodeBuilder::new()
        .name(&name)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(OpenError::Node)
}
