//! The protocol clauses a plant must satisfy (docs/protocol.md), each run on
//! a fresh session against a controller that misbehaves on purpose.

use std::time::Duration;

use super::session::{Params, Session};
use crate::transport::wire::{EndCode, PREV_MISSED, PREV_ON_TIME, StateMsg};

/// Where and what to run.
pub struct Target<'a> {
    /// The plant command.
    pub cmd: &'a str,
    /// The core to pin it to.
    pub core: usize,
    /// Where the sessions' logs go.
    pub dir: &'a std::path::Path,
}

/// What a clause found: `Ok(detail)` or `Err(why it failed)`.
pub type Finding = Result<String, String>;

/// Every clause, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clause {
    /// A valid v2 offer for the run id it was given.
    Offer,
    /// A refused plant sends no state and exits non-zero.
    Refusal,
    /// A lockstep run: consecutive seqs and ticks, finite values, END at `steps`.
    Lockstep,
    /// Two lockstep runs with the same controls give the same states, bit for bit.
    Determinism,
    /// In lockstep the plant waits for a slow control without a miss.
    LockstepWaits,
    /// A controller END stops the plant, which answers with its own END.
    ControllerEnd,
    /// A late control is a miss and is discarded when it comes.
    LateControl,
    /// Without controls a realtime plant keeps its clock and counts misses.
    MissingControls,
    /// A vanished controller ends a lockstep plant.
    DeathLockstep,
    /// A vanished controller ends a realtime plant.
    DeathRealtime,
    /// A control with a NaN input ends the run as a protocol violation.
    BadControl,
}

impl Clause {
    /// Every clause.
    pub const ALL: [Clause; 11] = [
        Clause::Offer,
        Clause::Refusal,
        Clause::Lockstep,
        Clause::Determinism,
        Clause::LockstepWaits,
        Clause::ControllerEnd,
        Clause::LateControl,
        Clause::MissingControls,
        Clause::DeathLockstep,
        Clause::DeathRealtime,
        Clause::BadControl,
    ];

    /// Its name in the report.
    pub fn name(self) -> &'static str {
        match self {
            Clause::Offer => "handshake.offer",
            Clause::Refusal => "handshake.refusal",
            Clause::Lockstep => "lockstep.run",
            Clause::Determinism => "lockstep.determinism",
            Clause::LockstepWaits => "lockstep.waits",
            Clause::ControllerEnd => "end.from_controller",
            Clause::LateControl => "realtime.late_control",
            Clause::MissingControls => "realtime.missing_controls",
            Clause::DeathLockstep => "liveness.lockstep",
            Clause::DeathRealtime => "liveness.realtime",
            Clause::BadControl => "values.bad_control",
        }
    }

    /// Runs the clause against `target`.
    pub fn check(self, target: &Target<'_>) -> Finding {
        let start = |name: &str| Session::start(target.cmd, target.core, target.dir, name);
        let mut s = start(self.name())?;
        match self {
            Clause::Offer => offer(&mut s),
            Clause::Refusal => refusal(&mut s),
            Clause::Lockstep => lockstep(&mut s, LOCKSTEP_STEPS).map(|states| {
                format!(
                    "{} states and END, values finite, seq and tick consecutive",
                    states.len()
                )
            }),
            Clause::Determinism => {
                let first = lockstep(&mut s, LOCKSTEP_STEPS)?;
                let second = lockstep(&mut start("lockstep.determinism-2")?, LOCKSTEP_STEPS)?;
                same_bits(&first, &second)
            }
            Clause::LockstepWaits => waits(&mut s),
            Clause::ControllerEnd => controller_end(&mut s),
            Clause::LateControl => late_control(&mut s),
            Clause::MissingControls => missing_controls(&mut s),
            Clause::DeathLockstep => death(&mut s, Params::lockstep(100_000)),
            Clause::DeathRealtime => death(&mut s, Params::realtime(RATE_HZ, 100_000)),
            Clause::BadControl => bad_control(&mut s),
        }
    }
}

/// Ticks of the lockstep clauses.
const LOCKSTEP_STEPS: u64 = 500;
/// The realtime clauses' rate: one a Python plant keeps on a busy host.
const RATE_HZ: f64 = 200.0;
/// How long any single expected message may take.
const PATIENCE: Duration = Duration::from_secs(5);

/// The deterministic input of tick `k`.
fn input(k: u64) -> f64 {
    0.001 * (k as f64 * 0.01).sin()
}

fn offer(s: &mut Session) -> Finding {
    let h = s.hello;
    h.check()
        .map_err(|e| format!("the offer is invalid: {e}"))?;
    s.refuse("conformance: the offer alone is checked")?;
    Ok(format!(
        "n = {}, m = {}, clock {}, rate {}, id {:?}, {} extra signals",
        h.n,
        h.m,
        h.clock_mode,
        h.rate_hz,
        h.plant_id_str(),
        h.n_extra
    ))
}

fn refusal(s: &mut Session) -> Finding {
    s.refuse("conformance: refused on purpose")?;
    if let Some((hdr, _)) = s.state(Duration::from_millis(500)) {
        return Err(format!("a refused plant sent a state (tick {})", hdr.tick));
    }
    match s.exit(PATIENCE) {
        Some(status) if !status.success() => Ok(format!("no state, then {status}")),
        Some(status) => Err(format!("a refused plant exited with {status}")),
        None => Err(format!("a refused plant still runs after {PATIENCE:?}")),
    }
}

/// Runs `steps` lockstep ticks answering each state; the states' `x`.
fn lockstep(s: &mut Session, steps: u64) -> Result<Vec<StateMsg>, String> {
    s.accept(Params::lockstep(steps))?;
    let (n, m) = (s.hello.n, s.hello.m);
    let mut states = Vec::new();
    loop {
        let (hdr, msg) = s
            .state(PATIENCE)
            .ok_or(format!("no state {} within {PATIENCE:?}", states.len()))?;
        let k = states.len() as u64;
        if hdr.is_end() {
            let code = EndCode::from_wire(msg.end_code);
            if hdr.tick != steps || code != Some(EndCode::Complete) {
                return Err(format!(
                    "END at tick {} with {code:?}, expected tick {steps}, complete",
                    hdr.tick
                ));
            }
            break;
        }
        if hdr.seq != k || hdr.tick != k {
            return Err(format!(
                "state {k} has seq {} and tick {}",
                hdr.seq, hdr.tick
            ));
        }
        msg.check(n, m, s.hello.n_extra)
            .map_err(|e| format!("state {k}: {e}"))?;
        s.answer(&hdr, input(k), 0.01)?;
        states.push(msg);
    }
    match s.exit(PATIENCE) {
        Some(status) if status.success() => Ok(states),
        other => Err(format!(
            "after a complete run the plant exited with {other:?}"
        )),
    }
}

fn same_bits(a: &[StateMsg], b: &[StateMsg]) -> Finding {
    let n = a.first().map_or(0, |m| m.n as usize);
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        let bits = |m: &StateMsg| m.x[..n].iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        if bits(x) != bits(y) || x.t.to_bits() != y.t.to_bits() {
            return Err(format!(
                "state {k} differs: {:?} vs {:?}",
                &x.x[..n],
                &y.x[..n]
            ));
        }
    }
    Ok(format!("{} states bit-identical over two runs", a.len()))
}

fn waits(s: &mut Session) -> Finding {
    s.accept(Params::lockstep(20))?;
    for k in 0..20u64 {
        let (hdr, msg) = s.state(PATIENCE).ok_or(format!("no state {k}"))?;
        if k == 11 && (msg.prev_status != PREV_ON_TIME || msg.misses != 0) {
            return Err(format!(
                "after a 300 ms control: prev_status {}, misses {}",
                msg.prev_status, msg.misses
            ));
        }
        if k == 10 {
            std::thread::sleep(Duration::from_millis(300));
            if let Some((h, _)) = s.state(Duration::ZERO) {
                return Err(format!(
                    "state {} came before the control of tick 10",
                    h.tick
                ));
            }
        }
        s.answer(&hdr, input(k), 0.0)?;
    }
    Ok("waited 300 ms for a control, no miss, nothing sent meanwhile".into())
}

fn controller_end(s: &mut Session) -> Finding {
    s.accept(Params::lockstep(1000))?;
    for k in 0..20 {
        let (hdr, _) = s.state(PATIENCE).ok_or(format!("no state {k}"))?;
        if k < 19 {
            s.answer(&hdr, input(k), 0.0)?;
        }
    }
    s.end(
        EndCode::Diverged,
        "conformance: the controller ends the run",
    )?;
    let (hdr, msg) = s
        .state(Duration::from_secs(2))
        .ok_or("no END state within 2 s of the controller's END")?;
    if !hdr.is_end() {
        return Err(format!(
            "after the controller's END the plant sent state {} without FLAG_END",
            hdr.tick
        ));
    }
    let status = s
        .exit(Duration::from_secs(2))
        .ok_or("the plant still runs 2 s after the END")?;
    Ok(format!(
        "END at tick {} ({}), then {status}",
        hdr.tick,
        EndCode::from_wire(msg.end_code).map_or("?", EndCode::name)
    ))
}

fn late_control(s: &mut Session) -> Finding {
    s.accept(Params::realtime(RATE_HZ, 60))?;
    let period = Duration::from_secs_f64(1.0 / RATE_HZ);
    let mut saw_missed = false;
    loop {
        let (hdr, msg) = s.state(PATIENCE).ok_or("no state")?;
        if hdr.is_end() {
            return match (saw_missed, msg.late_discarded) {
                (true, d) if d >= 1 => Ok(format!("misses {}, late discarded {d}", msg.misses)),
                _ => Err(format!(
                    "a late control: prev_status missed seen {saw_missed}, late_discarded {}",
                    msg.late_discarded
                )),
            };
        }
        saw_missed |= hdr.tick > 20 && msg.prev_status == PREV_MISSED;
        if hdr.tick == 20 {
            std::thread::sleep(period * 3 / 2);
        }
        s.answer(&hdr, input(hdr.tick), 0.0)?;
    }
}

fn missing_controls(s: &mut Session) -> Finding {
    s.accept(Params::realtime(RATE_HZ, 60))?;
    let mut last = 0;
    loop {
        let (hdr, msg) = s
            .state(PATIENCE)
            .ok_or(format!("the plant stopped after tick {last}"))?;
        if hdr.is_end() {
            return if msg.misses >= 20 {
                Ok(format!(
                    "kept ticking through 20 silent ticks, misses {}",
                    msg.misses
                ))
            } else {
                Err(format!(
                    "20 ticks without a control but misses = {}",
                    msg.misses
                ))
            };
        }
        last = hdr.tick;
        if !(10..30).contains(&hdr.tick) {
            s.answer(&hdr, input(hdr.tick), 0.0)?;
        }
    }
}

fn death(s: &mut Session, p: Params) -> Finding {
    s.accept(p)?;
    for k in 0..10 {
        let (hdr, _) = s.state(PATIENCE).ok_or(format!("no state {k}"))?;
        s.answer(&hdr, input(k), 0.0)?;
    }
    s.vanish();
    let limit = Duration::from_nanos(p.peer_timeout_ns) + Duration::from_secs(3);
    match s.exit(limit) {
        Some(status) if !status.success() => Ok(format!("{status} after the controller vanished")),
        Some(status) => Err(format!("exited {status} as if the run had completed")),
        None => Err(format!(
            "still runs {limit:?} after the controller vanished"
        )),
    }
}

fn bad_control(s: &mut Session) -> Finding {
    s.accept(Params::lockstep(100))?;
    for k in 0..6 {
        let (hdr, _) = s.state(PATIENCE).ok_or(format!("no state {k}"))?;
        s.answer(&hdr, if k == 5 { f64::NAN } else { input(k) }, 0.0)?;
    }
    let end = s.state(Duration::from_secs(2));
    let status = s
        .exit(Duration::from_secs(2))
        .ok_or("the plant still runs 2 s after a NaN control")?;
    match end {
        Some((hdr, msg)) if hdr.is_end() && msg.end_code == EndCode::ProtocolViolation as u32 => {
            Ok(format!(
                "END protocol_violation: {:?}, then {status}",
                msg.end_text_str()
            ))
        }
        _ if !status.success() => Ok(format!("{status} (no END protocol_violation sent)")),
        _ => Err(format!("accepted a NaN control and exited {status}")),
    }
}
