//! Waiting for the children without waking on the loop's cores: one pidfd
//! per child, polled with a time-out, so the parent sleeps until a child
//! exits, a signal comes or its next duty is due. Polling every 10 ms, the
//! parent preempted a busy-polling loop 100 times a second.

use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::time::Duration;

/// A pidfd for each child (none where `pidfd_open` is refused).
pub struct ExitWatch {
    fds: Vec<Option<OwnedFd>>,
}

impl ExitWatch {
    /// Watches the processes `pids`.
    pub fn of(pids: &[u32]) -> ExitWatch {
        let open = |pid: u32| {
            // SAFETY: pidfd_open takes a pid and flags; it returns a new fd or -1.
            let fd = unsafe { libc::syscall(libc::SYS_pidfd_open, pid as libc::pid_t, 0) };
            // SAFETY: a non-negative return is a fresh fd nothing else owns.
            (fd >= 0).then(|| unsafe { OwnedFd::from_raw_fd(fd as i32) })
        };
        ExitWatch {
            fds: pids.iter().map(|&p| open(p)).collect(),
        }
    }

    /// Sleeps until one of the children whose `running` is true exits, a
    /// signal interrupts the wait, or `timeout` passes. Without a pidfd for
    /// each of them it sleeps 10 ms at most.
    pub fn wait(&self, running: &[bool], timeout: Duration) {
        let mut fds: Vec<libc::pollfd> = Vec::with_capacity(self.fds.len());
        for (fd, _) in self.fds.iter().zip(running).filter(|(_, r)| **r) {
            match fd {
                Some(fd) => fds.push(libc::pollfd {
                    fd: fd.as_raw_fd(),
                    events: libc::POLLIN,
                    revents: 0,
                }),
                None => return std::thread::sleep(timeout.min(Duration::from_millis(10))),
            }
        }
        let ms = timeout.as_millis().min(i32::MAX as u128) as i32;
        // SAFETY: `fds` holds valid pollfds; a signal ends the wait early (EINTR).
        unsafe { libc::poll(fds.as_mut_ptr(), fds.len() as libc::nfds_t, ms) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    #[test]
    fn the_wait_ends_when_a_child_exits_not_at_its_time_out() {
        let mut child = std::process::Command::new("sleep")
            .arg("0.2")
            .spawn()
            .unwrap();
        let watch = ExitWatch::of(&[child.id()]);
        let started = Instant::now();
        watch.wait(&[true], Duration::from_secs(30));
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "it woke on the exit"
        );
        assert!(child.try_wait().unwrap().is_some(), "the child has exited");
        let started = Instant::now();
        watch.wait(&[false], Duration::from_millis(50));
        assert!(
            started.elapsed() >= Duration::from_millis(40),
            "an exited child is no longer watched"
        );
    }
}
