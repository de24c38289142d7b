//! docs/mannhil_wire.h cannot drift from the Rust wire types: a tiny C
//! program compiled against the header prints the size, alignment and every
//! field's offset and size, and the iceoryx2 type names and constants it
//! defines; each must equal what Rust says about `mannhil_sdk::transport::wire`.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

use iceoryx2::prelude::ZeroCopySend;
use mannhil_sdk::transport::wire::{
    CLOCK_ANY, CLOCK_LOCKSTEP, CLOCK_REALTIME, ControlMsg, END_TEXT_LEN, EXTRA_NAME_LEN, EndCode,
    FLAG_END, HELLO_HAS_LIMITS, HELLO_HAS_TRIM, Hello, HelloAck, ICEORYX2_VERSION, MAX_EXTRA,
    MAX_INPUT, MAX_STATE, PLANT_ID_LEN, PREV_MISSED, PREV_NONE, PREV_ON_TIME, PROTOCOL_VERSION,
    StateMsg, StepHeader, WAIT_GAP_KIND_SHIFT, WAIT_GAP_NS_MAX, WAKE_GAP_KIND_SHIFT,
    WAKE_GAP_US_MAX, kind_code,
};
use mannhil_sdk::usage::PauseKind;

/// One line per fact, `key value`, from both languages.
type Facts = BTreeMap<String, String>;

/// `(rust type, C type, [fields])` of every payload and header.
macro_rules! layouts {
    ($( $rust:ident => $c:literal { $($field:ident),* $(,)? } )*) => {
        /// The C statements printing every fact of every struct.
        fn c_statements() -> String {
            let mut s = String::new();
            $(
                s.push_str(&format!(
                    "printf(\"{r}.size %zu\\n\", sizeof({c}));\n\
                     printf(\"{r}.align %zu\\n\", (size_t)_Alignof({c}));\n",
                    r = stringify!($rust), c = $c));
                $(
                    s.push_str(&format!(
                        "printf(\"{r}.{f}.offset %zu\\n\", offsetof({c}, {f}));\n\
                         printf(\"{r}.{f}.size %zu\\n\", sizeof((({c}*)0)->{f}));\n",
                        r = stringify!($rust), c = $c, f = stringify!($field)));
                )*
            )*
            s
        }

        /// The same facts from the Rust types.
        fn rust_facts() -> Facts {
            let mut facts = Facts::new();
            $(
                let name = stringify!($rust);
                facts.insert(format!("{name}.size"), size_of::<$rust>().to_string());
                facts.insert(format!("{name}.align"), align_of::<$rust>().to_string());
                let value = $rust::default();
                let mut covered = 0;
                $(
                    facts.insert(
                        format!("{name}.{}.offset", stringify!($field)),
                        core::mem::offset_of!($rust, $field).to_string(),
                    );
                    let size = size_of_val(&value.$field);
                    covered += size;
                    facts.insert(format!("{name}.{}.size", stringify!($field)), size.to_string());
                )*
                assert_eq!(
                    covered,
                    size_of::<$rust>(),
                    "{name}: the fields listed in this test must cover the struct (no padding, none forgotten)"
                );
            )*
            facts
        }
    };
}

layouts! {
    StepHeader => "mannhil_step_header_t" {
        protocol_version, flags, run_id, seq, tick, tick_time_ns, publish_ns,
    }
    StateMsg => "mannhil_state_t" {
        t, n, m, x, f, u_applied, extra, wake_ns, prev_control_receive_ns, max_gap_ns,
        misses, late_discarded, controls_lost, prev_status, wake_gap_us, end_code,
        prev_step_ns, end_text,
    }
    ControlMsg => "mannhil_control_t" {
        state_seq, state_publish_ns, state_receive_ns, control_publish_ns,
        prev_step_total_ns, prev_mem_read_ns, prev_forward_ns, prev_mem_write_ns,
        prev_nn_grad_ns, m, n, s, u, u_ad, x_ref, states_lost, end_code, reserved,
        end_text,
    }
    Hello => "mannhil_hello_t" {
        protocol_version, n, m, clock_mode, rate_hz, run_id, iceoryx2_version, flags,
        n_extra, u_trim, u_min, u_max, plant_id, extra_names,
    }
    HelloAck => "mannhil_hello_ack_t" {
        accepted, clock_mode, rate_hz, period_ns, deadline_ns, steps, peer_timeout_ns, n,
        m, reason,
    }
}

/// The type names and constants the header defines, as the C program prints them.
const C_CONSTANTS: &str = r#"
printf("type_name.StepHeader %s\n", MANNHIL_TYPE_NAME_STEP_HEADER);
printf("type_name.StateMsg %s\n", MANNHIL_TYPE_NAME_STATE);
printf("type_name.ControlMsg %s\n", MANNHIL_TYPE_NAME_CONTROL);
printf("type_name.Hello %s\n", MANNHIL_TYPE_NAME_HELLO);
printf("type_name.HelloAck %s\n", MANNHIL_TYPE_NAME_HELLO_ACK);
printf("MAX_STATE %d\n", MANNHIL_MAX_STATE);
printf("MAX_INPUT %d\n", MANNHIL_MAX_INPUT);
printf("PROTOCOL_VERSION %u\n", MANNHIL_PROTOCOL_VERSION);
printf("FLAG_END %u\n", MANNHIL_FLAG_END);
printf("CLOCK_LOCKSTEP %u\n", MANNHIL_CLOCK_LOCKSTEP);
printf("CLOCK_REALTIME %u\n", MANNHIL_CLOCK_REALTIME);
printf("CLOCK_ANY %u\n", MANNHIL_CLOCK_ANY);
printf("HELLO_HAS_LIMITS %u\n", MANNHIL_HELLO_HAS_LIMITS);
printf("HELLO_HAS_TRIM %u\n", MANNHIL_HELLO_HAS_TRIM);
printf("MAX_EXTRA %d\n", MANNHIL_MAX_EXTRA);
printf("EXTRA_NAME_LEN %d\n", MANNHIL_EXTRA_NAME_LEN);
printf("PLANT_ID_LEN %d\n", MANNHIL_PLANT_ID_LEN);
printf("END_TEXT_LEN %d\n", MANNHIL_END_TEXT_LEN);
printf("END_NONE %u\n", MANNHIL_END_NONE);
printf("END_COMPLETE %u\n", MANNHIL_END_COMPLETE);
printf("END_INTERRUPTED %u\n", MANNHIL_END_INTERRUPTED);
printf("END_DIVERGED %u\n", MANNHIL_END_DIVERGED);
printf("END_PROTOCOL_VIOLATION %u\n", MANNHIL_END_PROTOCOL_VIOLATION);
printf("END_FAILED %u\n", MANNHIL_END_FAILED);
printf("END_PEER_GONE %u\n", MANNHIL_END_PEER_GONE);
printf("RUN_ID_ENV %s\n", MANNHIL_RUN_ID_ENV);
printf("PREV_NONE %u\n", MANNHIL_PREV_NONE);
printf("PREV_ON_TIME %u\n", MANNHIL_PREV_ON_TIME);
printf("PREV_MISSED %u\n", MANNHIL_PREV_MISSED);
printf("WAKE_GAP_US_MAX %u\n", MANNHIL_WAKE_GAP_US_MAX);
printf("WAKE_GAP_KIND_SHIFT %d\n", MANNHIL_WAKE_GAP_KIND_SHIFT);
printf("WAIT_GAP_NS_MAX %llu\n", MANNHIL_WAIT_GAP_NS_MAX);
printf("WAIT_GAP_KIND_SHIFT %d\n", MANNHIL_WAIT_GAP_KIND_SHIFT);
printf("KIND_HYPERVISOR %u\n", MANNHIL_WAKE_GAP_KIND_HYPERVISOR);
printf("KIND_PREEMPTED %u\n", MANNHIL_WAKE_GAP_KIND_PREEMPTED);
printf("KIND_BLOCKED %u\n", MANNHIL_WAKE_GAP_KIND_BLOCKED);
printf("KIND_UNTOLD %u\n", MANNHIL_WAKE_GAP_KIND_UNTOLD);
printf("ICEORYX2_VERSION %s\n", MANNHIL_ICEORYX2_VERSION);
printf("service.state ");
printf(MANNHIL_SERVICE_NAME_FORMAT, 0xabULL, "state");
printf("\n");
"#;

fn rust_constants() -> Facts {
    // SAFETY: `type_name` is only unsafe to implement; calling it is sound.
    let names = unsafe {
        [
            ("StepHeader", StepHeader::type_name()),
            ("StateMsg", StateMsg::type_name()),
            ("ControlMsg", ControlMsg::type_name()),
            ("Hello", Hello::type_name()),
            ("HelloAck", HelloAck::type_name()),
        ]
    };
    let mut facts: Facts = names
        .into_iter()
        .map(|(k, v)| (format!("type_name.{k}"), v.to_string()))
        .collect();
    for (k, v) in [
        ("MAX_STATE", MAX_STATE.to_string()),
        ("MAX_INPUT", MAX_INPUT.to_string()),
        ("PROTOCOL_VERSION", PROTOCOL_VERSION.to_string()),
        ("FLAG_END", FLAG_END.to_string()),
        ("CLOCK_LOCKSTEP", CLOCK_LOCKSTEP.to_string()),
        ("CLOCK_REALTIME", CLOCK_REALTIME.to_string()),
        ("CLOCK_ANY", CLOCK_ANY.to_string()),
        ("HELLO_HAS_LIMITS", HELLO_HAS_LIMITS.to_string()),
        ("HELLO_HAS_TRIM", HELLO_HAS_TRIM.to_string()),
        ("MAX_EXTRA", MAX_EXTRA.to_string()),
        ("EXTRA_NAME_LEN", EXTRA_NAME_LEN.to_string()),
        ("PLANT_ID_LEN", PLANT_ID_LEN.to_string()),
        ("END_TEXT_LEN", END_TEXT_LEN.to_string()),
        (
            "RUN_ID_ENV",
            mannhil_sdk::transport::services::RUN_ID_ENV.to_string(),
        ),
        ("PREV_NONE", PREV_NONE.to_string()),
        ("PREV_ON_TIME", PREV_ON_TIME.to_string()),
        ("PREV_MISSED", PREV_MISSED.to_string()),
        ("WAKE_GAP_US_MAX", WAKE_GAP_US_MAX.to_string()),
        ("WAKE_GAP_KIND_SHIFT", WAKE_GAP_KIND_SHIFT.to_string()),
        ("WAIT_GAP_NS_MAX", WAIT_GAP_NS_MAX.to_string()),
        ("WAIT_GAP_KIND_SHIFT", WAIT_GAP_KIND_SHIFT.to_string()),
        ("ICEORYX2_VERSION", ICEORYX2_VERSION.to_string()),
        (
            "service.state",
            mannhil_sdk::transport::ServiceNames::new(mannhil_sdk::transport::RunId(0xab)).state,
        ),
    ] {
        facts.insert(k.to_string(), v);
    }
    for &kind in PauseKind::ALL {
        let key = format!("KIND_{}", kind.name().to_uppercase());
        facts.insert(key, kind_code(kind).to_string());
    }
    for code in EndCode::ALL {
        let key = format!("END_{}", code.name().to_uppercase());
        facts.insert(key, (code as u32).to_string());
    }
    facts
}

fn header() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/mannhil_wire.h")
}

/// Compiles and runs the C program; its output parsed as facts.
fn c_facts() -> Facts {
    let dir = tempfile::tempdir().unwrap();
    let source = dir.path().join("layout.c");
    let program = format!(
        "#include <stdio.h>\n#include \"{}\"\nint main(void) {{\n{}{}return 0;\n}}\n",
        header().display(),
        c_statements(),
        C_CONSTANTS
    );
    std::fs::write(&source, program).unwrap();
    let binary = dir.path().join("layout");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let compiled = Command::new(&cc)
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-o"])
        .arg(&binary)
        .arg(&source)
        .output()
        .unwrap_or_else(|e| panic!("running the C compiler `{cc}` failed: {e}"));
    assert!(
        compiled.status.success(),
        "docs/mannhil_wire.h does not compile (its static_asserts guard every offset):\n{}",
        String::from_utf8_lossy(&compiled.stderr)
    );
    let output = Command::new(&binary).output().unwrap();
    assert!(output.status.success());
    String::from_utf8(output.stdout)
        .unwrap()
        .lines()
        .map(|line| {
            let (k, v) = line.split_once(' ').expect("`key value` lines");
            (k.to_string(), v.to_string())
        })
        .collect()
}

fn assert_same(c: &Facts, rust: &Facts) {
    let mut diffs = Vec::new();
    for (key, value) in rust {
        match c.get(key) {
            Some(v) if v == value => {}
            Some(v) => diffs.push(format!("{key}: header says {v}, Rust says {value}")),
            None => diffs.push(format!("{key}: missing from the header's output")),
        }
    }
    assert!(
        diffs.is_empty(),
        "docs/mannhil_wire.h drifted from harness/src/transport/wire.rs:\n  {}",
        diffs.join("\n  ")
    );
}

#[test]
fn the_c_header_has_the_rust_layout_of_every_field() {
    let c = c_facts();
    assert_same(&c, &rust_facts());
    assert_same(&c, &rust_constants());
}

#[test]
fn the_c_header_also_compiles_as_cpp() {
    let dir = tempfile::tempdir().unwrap();
    let source = dir.path().join("layout.cpp");
    std::fs::write(
        &source,
        format!(
            "#include \"{}\"\nint main() {{ return 0; }}\n",
            header().display()
        ),
    )
    .unwrap();
    let Ok(cxx) = Command::new(std::env::var("CXX").unwrap_or_else(|_| "c++".into()))
        .args(["-std=c++11", "-Wall", "-Werror", "-fsyntax-only"])
        .arg(&source)
        .output()
    else {
        eprintln!("no C++ compiler here; the C check above still ran");
        return;
    };
    assert!(
        cxx.status.success(),
        "docs/mannhil_wire.h does not compile as C++:\n{}",
        String::from_utf8_lossy(&cxx.stderr)
    );
}
