//! Fuzzing the wire decoding and the handshake on stable Rust (proptest):
//! arbitrary bytes and arbitrary field values never panic, and every invalid
//! message is rejected naming its field. Each property runs a fixed budget of
//! [`CASES`] cases (CI runs them as they are) and prints its count.

use harness::config::{ClockMode, RunSection};
use harness::run::{Expected, RunTiming, check_hello};
use harness::transport::RunId;
use harness::transport::decode::{Plain, from_bytes};
use harness::transport::wire::{
    CLOCK_ANY, ControlMsg, Hello, HelloAck, MAX_INPUT, MAX_STATE, PROTOCOL_VERSION, StateMsg,
    StepHeader,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Cases per property: the fixed budget CI runs.
const CASES: u32 = 2000;

fn runner() -> TestRunner {
    TestRunner::new(Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    })
}

/// Runs `test` over `strategy` for [`CASES`] cases and prints the count.
fn fuzz<S: Strategy>(
    name: &str,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) {
    let mut runner = runner();
    runner
        .run(&strategy, test)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    println!("fuzz {name}: {CASES} cases passed");
}

fn bytes_of<T: Plain>(value: &T) -> Vec<u8> {
    // SAFETY: Plain types have no padding, so every byte is initialised.
    unsafe { std::slice::from_raw_parts((value as *const T).cast::<u8>(), size_of::<T>()) }.to_vec()
}

fn decode_any<T: Plain>(bytes: &[u8]) -> Result<(), TestCaseError> {
    match from_bytes::<T>(bytes) {
        Ok(_) => prop_assert_eq!(bytes.len(), size_of::<T>()),
        Err(e) => {
            prop_assert_ne!(bytes.len(), size_of::<T>());
            prop_assert_eq!(e.field, "(length)");
        }
    }
    Ok(())
}

#[test]
fn arbitrary_bytes_never_panic_and_only_the_exact_length_decodes() {
    fuzz(
        "bytes",
        proptest::collection::vec(any::<u8>(), 0..400),
        |bytes| {
            decode_any::<StepHeader>(&bytes)?;
            decode_any::<StateMsg>(&bytes)?;
            decode_any::<ControlMsg>(&bytes)?;
            decode_any::<Hello>(&bytes)?;
            decode_any::<HelloAck>(&bytes)?;
            if let Ok(h) = from_bytes::<Hello>(&bytes) {
                let _ = h.check();
                let _ = check_hello(&h, &expected());
            }
            if let Ok(s) = from_bytes::<StateMsg>(&bytes) {
                let _ = s.check(4, 1, 2);
            }
            if let Ok(c) = from_bytes::<ControlMsg>(&bytes) {
                let _ = c.check(4, 1);
            }
            if let Ok(a) = from_bytes::<HelloAck>(&bytes) {
                let _ = a.check();
            }
            Ok(())
        },
    );
}

fn valid_hello() -> Hello {
    let mut hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        n: 4,
        m: 1,
        clock_mode: 1,
        rate_hz: 1000.0,
        run_id: 0xabc,
        ..Hello::default()
    };
    hello.set_iceoryx2_version();
    hello
}

/// The run `valid_hello` matches: 1 kHz realtime, run 0xabc, n = 4, m = 1.
fn expected() -> Expected {
    let run = RunSection {
        rate_hz: 1000.0,
        clock: ClockMode::Realtime,
        ..RunSection::default()
    };
    Expected {
        run_id: RunId(0xabc),
        n: 4,
        m: 1,
        timing: RunTiming::resolve(&run).unwrap(),
        plant_id: None,
    }
}

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(-0.0),
        Just(1000.0),
    ]
}

fn hello_fields() -> impl Strategy<Value = Hello> {
    (
        prop_oneof![Just(PROTOCOL_VERSION), any::<u32>()],
        prop_oneof![Just(4u32), 0u32..=20, any::<u32>()],
        prop_oneof![Just(1u32), 0u32..=6, any::<u32>()],
        prop_oneof![Just(1u32), Just(2u32), any::<u32>()],
        prop_oneof![float(), Just(0.0)],
        prop_oneof![Just(0xabcu64), any::<u64>()],
        any::<bool>(),
    )
        .prop_map(
            |(protocol_version, n, m, clock_mode, rate_hz, run_id, same_version)| {
                let mut hello = Hello {
                    protocol_version,
                    n,
                    m,
                    clock_mode,
                    rate_hz,
                    run_id,
                    ..valid_hello()
                };
                if !same_version {
                    hello.iceoryx2_version[0] ^= 0x7f;
                }
                hello
            },
        )
}

#[test]
fn the_handshake_accepts_exactly_the_matching_offer_and_names_the_field() {
    let (valid, run) = (valid_hello(), expected());
    let expected = &valid;
    fuzz("handshake", hello_fields(), |hello| {
        let verdict = check_hello(&hello, &run);
        let differs: Vec<&str> = [
            (
                "iceoryx2_version",
                hello.iceoryx2_version != expected.iceoryx2_version,
            ),
            (
                "protocol_version",
                hello.protocol_version != expected.protocol_version,
            ),
            ("run_id", hello.run_id != expected.run_id),
            ("n", hello.n != expected.n),
            ("m", hello.m != expected.m),
            (
                "clock_mode",
                hello.clock_mode != expected.clock_mode && hello.clock_mode != CLOCK_ANY,
            ),
            (
                "rate_hz",
                !(hello.rate_hz == 0.0 || hello.rate_hz == expected.rate_hz),
            ),
        ]
        .into_iter()
        .filter(|(_, d)| *d)
        .map(|(f, _)| f)
        .collect();
        match verdict {
            Ok(()) => prop_assert!(
                differs.is_empty(),
                "accepted an offer differing in {differs:?}"
            ),
            Err(why) => {
                prop_assert!(!differs.is_empty(), "refused the matching offer: {why}");
                prop_assert!(
                    differs.iter().any(|f| why.to_string().contains(f)),
                    "{why:?} names none of {differs:?}"
                );
            }
        }
        Ok(())
    });
}

fn state_fields() -> impl Strategy<Value = StateMsg> {
    (
        prop_oneof![Just(4u32), any::<u32>()],
        prop_oneof![Just(1u32), any::<u32>()],
        proptest::collection::vec(float(), MAX_STATE),
        float(),
        prop_oneof![0u32..=2, any::<u32>()],
        prop_oneof![Just(0u32), any::<u32>()],
    )
        .prop_map(|(n, m, x, t, prev_status, pad)| {
            let mut msg = StateMsg {
                n,
                m,
                t,
                prev_status,
                wake_gap_us: pad,
                ..StateMsg::default()
            };
            msg.x.copy_from_slice(&x);
            msg
        })
}

#[test]
fn a_state_is_accepted_only_when_every_field_is_valid() {
    fuzz("state", state_fields(), |msg| {
        let bytes = bytes_of(&msg);
        let decoded: StateMsg = from_bytes(&bytes).unwrap();
        match decoded.check(4, 1, 0) {
            Ok(()) => {
                prop_assert!(msg.n == 4 && msg.m == 1 && msg.t.is_finite());
                prop_assert!(msg.x[..4].iter().all(|v| v.is_finite()));
                prop_assert!(msg.prev_status <= 2, "any wake_gap_us is valid");
            }
            Err(e) => {
                let bad = match e.field {
                    "n" => msg.n != 4,
                    "m" => msg.m != 1,
                    "t" => !msg.t.is_finite(),
                    "x" => msg.x[..4].iter().any(|v| !v.is_finite()),
                    "prev_status" => msg.prev_status > 2,
                    other => return Err(TestCaseError::fail(format!("unexpected field {other}"))),
                };
                prop_assert!(bad, "{e} names a field that is fine");
                let prefix = format!("StateMsg.{}", e.field);
                prop_assert!(e.to_string().starts_with(&prefix), "{}", e);
            }
        }
        Ok(())
    });
}

#[test]
fn a_header_and_a_control_name_their_bad_field() {
    let strategy = (
        any::<u32>(),
        any::<u32>(),
        any::<u64>(),
        proptest::collection::vec(float(), MAX_INPUT),
        any::<u32>(),
    );
    fuzz(
        "header+control",
        strategy,
        |(version, flags, run_id, u, m)| {
            let header = StepHeader {
                protocol_version: version,
                flags,
                run_id,
                ..StepHeader::default()
            };
            if let Err(e) = header.check(7) {
                prop_assert!(
                    ["protocol_version", "run_id", "flags"].contains(&e.field),
                    "{e}"
                );
            } else {
                prop_assert!(version == PROTOCOL_VERSION && run_id == 7 && flags <= 1);
            }
            let mut control = ControlMsg {
                m: m % 8,
                n: 4,
                ..ControlMsg::default()
            };
            control.u.copy_from_slice(&u);
            match control.check(4, 1) {
                Ok(()) => prop_assert!(control.m == 1 && control.u[0].is_finite()),
                Err(e) => prop_assert!(
                    (e.field == "m" && control.m != 1)
                        || (e.field == "u" && !control.u[0].is_finite()),
                    "{e}"
                ),
            }
            Ok(())
        },
    );
}
