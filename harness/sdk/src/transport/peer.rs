//! Telling whether the peer process is still there, and removing what dead
//! processes left behind.

use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};

use iceoryx2::identifiers::UniqueNodeId;
use iceoryx2::node::{Node, NodeState, NodeView};
use iceoryx2::prelude::{CallbackProgression, Config, ipc};
use iceoryx2::service::port_factory::PortFactory;

use super::error::CleanupError;
use super::services::{StepService, Wire};

/// What is known about the peer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeerStatus {
    /// The peer has not opened its publisher yet.
    NotSeen,
    /// The peer's publisher exists and its process runs.
    Alive,
    /// The peer closed its publisher or its process ended (even if not yet reaped).
    Gone,
}

/// Watches the node that publishes on our inbound service.
///
/// The peer is found once, through the publisher list of the inbound service
/// and [`Node::state_of`]; afterwards a check is one shared-memory read of the
/// publisher count and one `poll` of a pidfd of the peer process, about a
/// microsecond, so it can run every millisecond.
#[derive(Debug)]
pub(crate) struct PeerWatch {
    own: UniqueNodeId,
    pidfd: Option<OwnedFd>,
    gone: bool,
}

impl PeerWatch {
    /// A watch for the peer of the node `own`.
    pub(crate) fn new(own: UniqueNodeId) -> Self {
        Self {
            own,
            pidfd: None,
            gone: false,
        }
    }

    /// The peer's status, judged from the inbound service `inbound`.
    pub(crate) fn status<T: Wire>(
        &mut self,
        inbound: &StepService<T>,
        config: &Config,
    ) -> PeerStatus {
        if self.gone {
            return PeerStatus::Gone;
        }
        let Some(pidfd) = &self.pidfd else {
            return self.resolve(inbound, config);
        };
        if inbound.dynamic_config().number_of_publishers() == 0 || exited(pidfd) {
            self.gone = true;
            return PeerStatus::Gone;
        }
        PeerStatus::Alive
    }

    fn resolve<T: Wire>(&mut self, inbound: &StepService<T>, config: &Config) -> PeerStatus {
        let mut peer = None;
        inbound.dynamic_config().list_publishers(|p| {
            if p.node_id != self.own {
                peer = Some(p.node_id);
                return CallbackProgression::Stop;
            }
            CallbackProgression::Continue
        });
        let Some(peer) = peer else {
            return PeerStatus::NotSeen;
        };
        match Node::<ipc::Service>::state_of(config, peer) {
            Ok(Some(NodeState::Alive(view))) => {
                let Some(pid) = view.details().as_ref().map(|d| d.process_id().value()) else {
                    return PeerStatus::NotSeen;
                };
                match pidfd_open(pid) {
                    Some(fd) => {
                        self.pidfd = Some(fd);
                        self.status(inbound, config)
                    }
                    None => {
                        self.gone = true;
                        PeerStatus::Gone
                    }
                }
            }
            Ok(Some(NodeState::Dead(_)) | None) => {
                self.gone = true;
                PeerStatus::Gone
            }
            Ok(Some(_)) | Err(_) => PeerStatus::NotSeen,
        }
    }
}

fn pidfd_open(pid: libc::pid_t) -> Option<OwnedFd> {
    // SAFETY: pidfd_open takes a pid and flags and returns a new fd or -1.
    let fd = unsafe { libc::syscall(libc::SYS_pidfd_open, pid, 0) };
    // SAFETY: a non-negative return is a fresh fd that nothing else owns.
    (fd >= 0).then(|| unsafe { OwnedFd::from_raw_fd(fd as i32) })
}

/// A pidfd polls readable once its process has exited.
fn exited(pidfd: &OwnedFd) -> bool {
    let mut pfd = libc::pollfd {
        fd: pidfd.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: `pfd` is one valid pollfd; timeout 0 never blocks.
    let ready = unsafe { libc::poll(&mut pfd, 1, 0) };
    ready > 0
}

/// What [`cleanup_dead_nodes`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct CleanupReport {
    /// Dead nodes whose resources were removed.
    pub cleaned: u64,
    /// Dead nodes that could not be removed (permissions, another cleaner, version).
    pub failed: u64,
}

/// Removes the stale resources of every dead iceoryx2 node on this host (e.g.
/// of a run that was SIGKILLed), so a new run opens its services cleanly. Call
/// it at startup, before opening an endpoint.
pub fn cleanup_dead_nodes() -> Result<CleanupReport, CleanupError> {
    let mut report = CleanupReport::default();
    Node::<ipc::Service>::list(Config::global_config(), |state| {
        if let NodeState::Dead(view) = state {
            match view.try_remove_stale_resources() {
                Ok(()) => report.cleaned += 1,
                Err(_) => report.failed += 1,
            }
        }
        CallbackProgression::Continue
    })
    .map_err(CleanupError::List)?;
    Ok(report)
}
