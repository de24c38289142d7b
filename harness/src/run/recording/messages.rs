//! The messages of `recording.mcap`'s three topics as ROS 2 messages: a
//! `ros2msg` schema (the `.msg` text) per topic and the message in plain
//! little-endian CDR (message encoding `cdr`), which Foxglove, PlotJuggler
//! and the `mcap` CLI decode. The CDR comes from `cdr-encoding` (RustDDS's
//! serde serializer) into one buffer reused by every message: nothing is
//! allocated per message.

use byteorder::LittleEndian;
use serde::Serialize;
use serde::ser::{SerializeStruct, Serializer};

use super::record::TickRecord;
use super::rows::{TICK_FIELDS, TickTiming};
use crate::run::controller::monitor::MissEvent;

/// One topic: its name and its schema's name and `.msg` text.
pub struct Topic {
    /// The MCAP channel's topic, e.g. `/ticks`.
    pub name: &'static str,
    /// The ROS 2 type name, e.g. `mannhil/msg/Tick`.
    pub schema_name: &'static str,
    /// The `.msg` definition.
    pub schema: String,
}

/// `/trajectory`: one step; the arrays hold n states and m inputs.
const TRAJECTORY_MSG: &str = "uint64 tick\nfloat64 t\nfloat64[] x\nfloat64[] x_ref\nfloat64 s\n\
     float64[] u\nfloat64[] u_ad\nfloat64 f\n";

/// `/misses`: one settled miss, `cause` and the `stall` that explains it as
/// their names (`stall` empty: none does).
const MISS_MSG: &str = "uint64 tick\nstring cause\nstring stall\nuint64 late_ns\n\
     uint64 wake_late_ns\nuint64 state_ns\nuint64 compute_ns\nuint64 max_gap_ns\n";

/// The three topics, in channel order: `/trajectory`, `/ticks`, `/misses`.
pub fn topics() -> [Topic; 3] {
    let mut ticks = String::from("uint64 tick\n");
    for (name, _) in TICK_FIELDS {
        ticks.push_str(&format!("uint32 {name}\n"));
    }
    [
        (
            "/trajectory",
            "mannhil/msg/Trajectory",
            TRAJECTORY_MSG.into(),
        ),
        ("/ticks", "mannhil/msg/Tick", ticks),
        ("/misses", "mannhil/msg/Miss", MISS_MSG.into()),
    ]
    .map(|(name, schema_name, schema)| Topic {
        name,
        schema_name,
        schema,
    })
}

/// A `/trajectory` message, borrowing the record's valid entries.
#[derive(Serialize)]
pub struct TrajectoryMsg<'a> {
    tick: u64,
    t: f64,
    x: &'a [f64],
    x_ref: &'a [f64],
    s: f64,
    u: &'a [f64],
    u_ad: &'a [f64],
    f: f64,
}

impl<'a> TrajectoryMsg<'a> {
    /// The step that `rec` holds.
    pub fn of(rec: &'a TickRecord) -> TrajectoryMsg<'a> {
        let (n, m) = (rec.n as usize, rec.m as usize);
        TrajectoryMsg {
            tick: rec.tick,
            t: rec.t,
            x: &rec.x[..n],
            x_ref: &rec.x_ref[..n],
            s: rec.s,
            u: &rec.u[..m],
            u_ad: &rec.u_ad[..m],
            f: rec.f,
        }
    }
}

/// A `/ticks` message: `tick`, then [`TICK_FIELDS`].
pub struct TickMsg<'a>(pub &'a TickTiming);

impl Serialize for TickMsg<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut msg = serializer.serialize_struct("Tick", 1 + TICK_FIELDS.len())?;
        msg.serialize_field("tick", &self.0.tick)?;
        for (name, value) in TICK_FIELDS {
            msg.serialize_field(name, &value(self.0))?;
        }
        msg.end()
    }
}

/// A `/misses` message.
#[derive(Serialize)]
pub struct MissMsg {
    tick: u64,
    cause: &'static str,
    stall: &'static str,
    late_ns: u64,
    wake_late_ns: u64,
    state_ns: u64,
    compute_ns: u64,
    max_gap_ns: u64,
}

impl MissMsg {
    /// The message of miss `e`.
    pub fn of(e: &MissEvent) -> MissMsg {
        MissMsg {
            tick: e.tick,
            cause: e.cause.name(),
            stall: e.stall.map_or("", |k| k.name()),
            late_ns: e.late_ns,
            wake_late_ns: e.wake_late_ns,
            state_ns: e.state_ns,
            compute_ns: e.compute_ns,
            max_gap_ns: e.max_gap_ns,
        }
    }
}

/// The encapsulation header of plain CDR, little-endian (`CDR_LE`).
const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// The buffer every message is encoded into, kept from one to the next.
pub struct CdrBuffer(Vec<u8>);

impl CdrBuffer {
    /// A buffer that holds the largest message without growing.
    pub fn new() -> CdrBuffer {
        CdrBuffer(Vec::with_capacity(size_of::<TickRecord>() + 64))
    }

    /// `msg` in CDR after its encapsulation header. Alignment counts from the
    /// first byte after the header, as ROS 2 does: the serializer counts from
    /// where it starts writing.
    pub fn encode(&mut self, msg: &impl Serialize) -> anyhow::Result<&[u8]> {
        self.0.clear();
        self.0.extend_from_slice(&CDR_LE_HEADER);
        cdr_encoding::to_writer::<_, LittleEndian, _>(&mut self.0, msg)?;
        Ok(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::alloc_count::allocations_in;
    use crate::run::recording::rows::{MISSES_HEADER, ticks_header};
    use crate::run::{MissCause, MissEvent};

    fn u32_at(b: &[u8], at: usize) -> u32 {
        u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }

    fn u64_at(b: &[u8], at: usize) -> u64 {
        u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
    }

    fn f64_at(b: &[u8], at: usize) -> f64 {
        f64::from_le_bytes(b[at..at + 8].try_into().unwrap())
    }

    #[test]
    fn a_trajectory_is_plain_cdr_aligned_from_after_the_header() {
        let mut rec = TickRecord {
            tick: 7,
            n: 2,
            m: 1,
            t: 0.5,
            s: -1.0,
            f: f64::NAN,
            ..TickRecord::default()
        };
        rec.x[..2].copy_from_slice(&[1.0, 2.0]);
        rec.x_ref[..2].copy_from_slice(&[3.0, 4.0]);
        (rec.u[0], rec.u_ad[0]) = (5.0, 6.0);
        let mut buffer = CdrBuffer::new();
        let bytes = buffer.encode(&TrajectoryMsg::of(&rec)).unwrap();
        assert_eq!(bytes[..4], CDR_LE_HEADER);
        let b = &bytes[4..];
        // tick, t; then each sequence: a u32 count padded to 8, its values.
        assert_eq!((u64_at(b, 0), f64_at(b, 8)), (7, 0.5));
        assert_eq!((u32_at(b, 16), f64_at(b, 24), f64_at(b, 32)), (2, 1.0, 2.0));
        assert_eq!((u32_at(b, 40), f64_at(b, 48), f64_at(b, 56)), (2, 3.0, 4.0));
        assert_eq!(f64_at(b, 64), -1.0);
        assert_eq!((u32_at(b, 72), f64_at(b, 80)), (1, 5.0));
        assert_eq!((u32_at(b, 88), f64_at(b, 96)), (1, 6.0));
        assert!(
            f64_at(b, 104).is_nan(),
            "non-finite values kept as they are"
        );
        assert_eq!(b.len(), 112);
    }

    #[test]
    fn ticks_and_misses_follow_their_schemas_and_the_csv_columns() {
        let [_, ticks, misses] = topics();
        let names = |schema: &str| -> Vec<String> {
            schema
                .lines()
                .map(|l| l.split(' ').nth(1).unwrap().to_owned())
                .collect()
        };
        let ticks_columns: Vec<String> = ticks_header().split(',').map(String::from).collect();
        assert_eq!(names(&ticks.schema), ticks_columns);
        let miss_columns: Vec<String> = MISSES_HEADER.split(',').map(String::from).collect();
        assert_eq!(names(&misses.schema), miss_columns);
        let timing = TickTiming {
            tick: 9,
            round_trip: 18_000,
            signals: 44,
            ..TickTiming::default()
        };
        let mut buffer = CdrBuffer::new();
        let b = &buffer.encode(&TickMsg(&timing)).unwrap()[4..];
        assert_eq!(b.len(), 8 + 4 * TICK_FIELDS.len());
        assert_eq!((u64_at(b, 0), u32_at(b, 8)), (9, 18_000));
        assert_eq!(u32_at(b, b.len() - 4), 44);
        let miss = MissEvent {
            tick: 3,
            cause: MissCause::StateLate,
            stall: Some(mannhil_sdk::usage::PauseKind::Hypervisor),
            late_ns: 5,
            wake_late_ns: 0,
            state_ns: 0,
            compute_ns: 0,
            max_gap_ns: 8,
        };
        let b = &buffer.encode(&MissMsg::of(&miss)).unwrap()[4..];
        // tick; the cause and the stall as CDR strings (length with its
        // NUL, each aligned to 4); then the u64s, aligned to 8.
        assert_eq!((u64_at(b, 0), u32_at(b, 8)), (3, 11));
        assert_eq!(&b[12..23], b"state_late\0");
        assert_eq!(u32_at(b, 24), 11);
        assert_eq!(&b[28..39], b"hypervisor\0");
        assert_eq!((u64_at(b, 40), u64_at(b, 72)), (5, 8));
    }

    #[test]
    fn encoding_allocates_nothing() {
        let rec = TickRecord {
            n: 3,
            m: 1,
            ..TickRecord::default()
        };
        let mut buffer = CdrBuffer::new();
        let allocations = allocations_in(|| {
            for _ in 0..1000 {
                buffer.encode(&TrajectoryMsg::of(&rec)).unwrap();
                buffer.encode(&TickMsg(&rec.timing)).unwrap();
            }
        });
        assert_eq!(allocations, 0);
    }
}
