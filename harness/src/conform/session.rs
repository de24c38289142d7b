//! One conformance session: the plant command started fresh on its own run,
//! facing a controller endpoint that this process drives by hand (so that it
//! can refuse, delay, end or vanish on purpose).

use std::path::Path;
use std::process::{Child, ExitStatus};
use std::time::{Duration, Instant};

use crate::clock::now_ns;
use crate::run::spawn_plant_command;
use crate::transport::wire::{CLOCK_LOCKSTEP, CLOCK_REALTIME, EndCode, FLAG_END, Hello, HelloAck};
use crate::transport::{
    ControllerEndpoint, RunId, StateMsg, StepHeader, Transport, cleanup_dead_nodes,
};

/// How long a plant may take to offer its run.
const OFFER_TIMEOUT: Duration = Duration::from_secs(15);

/// The run a session accepts the plant into.
#[derive(Debug, Clone, Copy)]
pub struct Params {
    /// Realtime or lockstep.
    pub realtime: bool,
    /// Ticks per second.
    pub rate_hz: f64,
    /// Ticks.
    pub steps: u64,
    /// Silence after which the plant should count the controller as gone.
    pub peer_timeout_ns: u64,
}

impl Params {
    /// A short lockstep run.
    pub fn lockstep(steps: u64) -> Params {
        Params {
            realtime: false,
            rate_hz: 1000.0,
            steps,
            peer_timeout_ns: 200_000_000,
        }
    }

    /// A short realtime run at `rate_hz`.
    pub fn realtime(rate_hz: f64, steps: u64) -> Params {
        Params {
            realtime: true,
            ..Params::lockstep(steps)
        }
        .with_rate(rate_hz)
    }

    fn with_rate(mut self, rate_hz: f64) -> Params {
        self.rate_hz = rate_hz;
        self
    }

    /// The period, ns.
    pub fn period_ns(&self) -> u64 {
        (1e9 / self.rate_hz).round() as u64
    }
}

/// A plant process and the controller endpoint facing it.
pub struct Session {
    plant: Child,
    endpoint: Option<ControllerEndpoint>,
    /// The plant's offer.
    pub hello: Hello,
}

impl Session {
    /// Starts `cmd` on a fresh run (pinned to `core`, output in
    /// `dir/<name>.log`) and waits for its offer.
    pub fn start(cmd: &str, core: usize, dir: &Path, name: &str) -> Result<Session, String> {
        let _ = cleanup_dead_nodes();
        let run_id = RunId::generate();
        let endpoint = ControllerEndpoint::builder(run_id)
            .open_or_create()
            .map_err(|e| format!("opening the controller's services: {e}"))?;
        let log = dir.join(format!("{name}.log"));
        let plant = spawn_plant_command(cmd, core, (run_id, &Transport::Iceoryx2), &log)
            .map_err(|e| format!("{e:#}"))?;
        let mut session = Session {
            plant,
            endpoint: Some(endpoint),
            hello: Hello::default(),
        };
        session.hello = session
            .endpoint()
            .wait_hello(OFFER_TIMEOUT)
            .map_err(|e| e.to_string())?
            .ok_or_else(|| format!("no offer within {OFFER_TIMEOUT:?}"))?;
        Ok(session)
    }

    fn endpoint(&mut self) -> &mut ControllerEndpoint {
        self.endpoint
            .as_mut()
            .expect("the endpoint is only dropped by vanish")
    }

    /// Accepts the offer into a run of `p`.
    pub fn accept(&mut self, p: Params) -> Result<(), String> {
        let ack = HelloAck {
            accepted: 1,
            clock_mode: if p.realtime {
                CLOCK_REALTIME
            } else {
                CLOCK_LOCKSTEP
            },
            rate_hz: p.rate_hz,
            period_ns: p.period_ns(),
            deadline_ns: p.period_ns(),
            steps: p.steps,
            peer_timeout_ns: p.peer_timeout_ns,
            n: self.hello.n,
            m: self.hello.m,
            ..HelloAck::default()
        };
        self.endpoint()
            .send_hello_ack(&ack)
            .map_err(|e| e.to_string())
    }

    /// Refuses the offer with `reason`.
    pub fn refuse(&mut self, reason: &str) -> Result<(), String> {
        self.endpoint()
            .send_hello_ack(&HelloAck::reject(reason))
            .map_err(|e| e.to_string())
    }

    /// The next state within `timeout`.
    pub fn state(&mut self, timeout: Duration) -> Option<(StepHeader, StateMsg)> {
        let deadline = now_ns() + timeout.as_nanos() as u64;
        self.endpoint().wait_state(deadline).ok().flatten()
    }

    /// Answers state `hdr` with input `u` on every channel and command `s`.
    pub fn answer(&mut self, hdr: &StepHeader, u: f64, s: f64) -> Result<(), String> {
        let (n, m) = (self.hello.n, self.hello.m);
        self.endpoint()
            .publish_control(|_, c| {
                c.state_seq = hdr.seq;
                c.state_publish_ns = hdr.publish_ns;
                (c.n, c.m, c.s) = (n, m, s);
                c.u[..m as usize].fill(u);
            })
            .map(drop)
            .map_err(|e| e.to_string())
    }

    /// Ends the run from the controller's side with `code`.
    pub fn end(&mut self, code: EndCode, text: &str) -> Result<(), String> {
        self.endpoint()
            .publish_control(|h, c| {
                h.flags = FLAG_END;
                c.set_end(code, text);
            })
            .map(drop)
            .map_err(|e| e.to_string())
    }

    /// The controller vanishes: its node and ports go away.
    pub fn vanish(&mut self) {
        self.endpoint = None;
    }

    /// Waits at most `limit` for the plant to exit.
    pub fn exit(&mut self, limit: Duration) -> Option<ExitStatus> {
        let started = Instant::now();
        while started.elapsed() < limit {
            if let Ok(Some(status)) = self.plant.try_wait() {
                return Some(status);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        None
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        // SAFETY: kill the process group we created and have not reaped.
        unsafe { libc::kill(-(self.plant.id() as i32), libc::SIGKILL) };
        let _ = self.plant.wait();
    }
}
