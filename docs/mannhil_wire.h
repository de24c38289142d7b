/*
 * mannhil_wire.h: the payloads of the mannhil wire protocol, for a C or C++
 * plant (docs/protocol.md explains every field and the protocol around them).
 *
 * These structs mirror harness/src/transport/wire.rs field for field; the test
 * harness/tests/wire_header.rs compiles this header and compares every size
 * and offset with the Rust types, so the two cannot drift. All integers are
 * native-endian, all times CLOCK_MONOTONIC nanoseconds (one host), and no
 * struct has implicit padding.
 *
 * With the iceoryx2 C/C++ bindings, declare each payload with the type name
 * below (the C++ binding reads `static constexpr const char* IOX2_TYPE_NAME`),
 * and the user header of `state`/`control` as mannhil_step_header_t.
 */
#ifndef MANNHIL_WIRE_H
#define MANNHIL_WIRE_H

#include <stddef.h>
#include <stdint.h>

/* Capacity of every state-sized array (x, x_ref). */
#define MANNHIL_MAX_STATE 16
/* Capacity of every input-sized array (u, u_ad, f). */
#define MANNHIL_MAX_INPUT 4
/* Protocol version; the controller refuses any other. */
#define MANNHIL_PROTOCOL_VERSION 1u
/* mannhil_step_header_t.flags bit 0: the sender ends the run with this message. */
#define MANNHIL_FLAG_END 1u
/* mannhil_hello_t.clock_mode values. */
#define MANNHIL_CLOCK_LOCKSTEP 0u
#define MANNHIL_CLOCK_REALTIME 1u
/* mannhil_state_t.prev_status values. */
#define MANNHIL_PREV_NONE 0u
#define MANNHIL_PREV_ON_TIME 1u
#define MANNHIL_PREV_MISSED 2u
/* The iceoryx2 version put into mannhil_hello_t.iceoryx2_version. */
#define MANNHIL_ICEORYX2_VERSION "0.10.0"

/* Service names: MANNHIL_SERVICE_PREFIX "/" <run id as 16 lower-case hex digits> "/" leaf. */
#define MANNHIL_SERVICE_PREFIX "mannhil"
#define MANNHIL_SERVICE_NAME_FORMAT "mannhil/%016llx/%s"

/* iceoryx2 type names; they must match exactly. */
#define MANNHIL_TYPE_NAME_STEP_HEADER "mannhil::StepHeader"
#define MANNHIL_TYPE_NAME_STATE "mannhil::StateMsg"
#define MANNHIL_TYPE_NAME_CONTROL "mannhil::ControlMsg"
#define MANNHIL_TYPE_NAME_HELLO "mannhil::Hello"
#define MANNHIL_TYPE_NAME_HELLO_ACK "mannhil::HelloAck"

/* User header of every `state` and `control` sample: 48 bytes, align 8. */
typedef struct mannhil_step_header {
    uint32_t protocol_version; /* always MANNHIL_PROTOCOL_VERSION */
    uint32_t flags;            /* MANNHIL_FLAG_END */
    uint64_t run_id;           /* the run this message belongs to */
    uint64_t seq;              /* per publisher, from 0, +1 per message */
    uint64_t tick;             /* the plant tick the message belongs to */
    uint64_t tick_time_ns;     /* scheduled CLOCK_MONOTONIC time of that tick */
    uint64_t publish_ns;       /* CLOCK_MONOTONIC just before sending */
} mannhil_step_header_t;

/* Payload of `state`, plant -> controller: 232 bytes, align 8. */
typedef struct mannhil_state {
    double t;                           /* simulation time k*h, s */
    double s;                           /* command signal */
    uint32_t n;                         /* valid entries of x */
    uint32_t m;                         /* valid entries of f */
    double x[MANNHIL_MAX_STATE];        /* plant state x_k */
    double f[MANNHIL_MAX_INPUT];        /* true matched uncertainty (logging only) */
    uint64_t wake_ns;                   /* when the plant woke for this tick */
    uint64_t prev_control_receive_ns;   /* when the previous control arrived, 0 if missed */
    uint64_t max_gap_ns;                /* longest pause in the waits since the last control */
    uint64_t misses;                    /* deadline misses so far (cumulative) */
    uint64_t late_discarded;            /* late controls discarded so far (cumulative) */
    uint32_t prev_status;               /* MANNHIL_PREV_* of the previous tick */
    uint32_t wake_gap_us;               /* longest pause while waking for this tick, us; 0 if unmeasured */
} mannhil_state_t;

/* Payload of `control`, controller -> plant: 272 bytes, align 8. */
typedef struct mannhil_control {
    uint64_t state_seq;           /* header seq of the state this answers */
    uint64_t state_publish_ns;    /* that state's publish_ns, echoed */
    uint64_t state_receive_ns;    /* when the controller received it */
    uint64_t control_publish_ns;  /* when this control was published */
    uint64_t prev_step_total_ns;  /* timings of the controller's previous step */
    uint64_t prev_mem_read_ns;
    uint64_t prev_forward_ns;
    uint64_t prev_mem_write_ns;
    uint64_t prev_nn_grad_ns;
    uint32_t m;                       /* valid entries of u, u_ad */
    uint32_t n;                       /* valid entries of x_ref */
    double u[MANNHIL_MAX_INPUT];      /* the control input to apply (ZOH) */
    double u_ad[MANNHIL_MAX_INPUT];   /* its adaptive part */
    double x_ref[MANNHIL_MAX_STATE];  /* reference-model state at the tick */
} mannhil_control_t;

/* Payload of `hello`, plant -> controller (no user header): 48 bytes, align 8. */
typedef struct mannhil_hello {
    uint32_t protocol_version;     /* MANNHIL_PROTOCOL_VERSION */
    uint32_t n;                    /* state dimension */
    uint32_t m;                    /* input dimension */
    uint32_t clock_mode;           /* MANNHIL_CLOCK_* */
    double rate_hz;                /* tick rate */
    uint64_t run_id;               /* the run id */
    uint8_t iceoryx2_version[16];  /* "0.10.0", NUL padded */
} mannhil_hello_t;

/* Payload of `hello_ack`, controller -> plant (no user header): 124 bytes, align 4. */
typedef struct mannhil_hello_ack {
    uint32_t accepted;    /* 1 accepted, 0 refused */
    uint8_t reason[120];  /* why refused, UTF-8, NUL padded */
} mannhil_hello_ack_t;

#if defined(__cplusplus)
#define MANNHIL_STATIC_ASSERT static_assert
#define MANNHIL_ALIGNOF alignof
#else
#define MANNHIL_STATIC_ASSERT _Static_assert
#define MANNHIL_ALIGNOF _Alignof
#endif

MANNHIL_STATIC_ASSERT(sizeof(mannhil_step_header_t) == 48, "StepHeader size");
MANNHIL_STATIC_ASSERT(MANNHIL_ALIGNOF(mannhil_step_header_t) == 8, "StepHeader alignment");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_step_header_t, protocol_version) == 0, "StepHeader.protocol_version");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_step_header_t, flags) == 4, "StepHeader.flags");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_step_header_t, run_id) == 8, "StepHeader.run_id");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_step_header_t, seq) == 16, "StepHeader.seq");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_step_header_t, tick) == 24, "StepHeader.tick");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_step_header_t, tick_time_ns) == 32, "StepHeader.tick_time_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_step_header_t, publish_ns) == 40, "StepHeader.publish_ns");

MANNHIL_STATIC_ASSERT(sizeof(mannhil_state_t) == 232, "StateMsg size");
MANNHIL_STATIC_ASSERT(MANNHIL_ALIGNOF(mannhil_state_t) == 8, "StateMsg alignment");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, t) == 0, "StateMsg.t");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, s) == 8, "StateMsg.s");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, n) == 16, "StateMsg.n");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, m) == 20, "StateMsg.m");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, x) == 24, "StateMsg.x");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, f) == 152, "StateMsg.f");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, wake_ns) == 184, "StateMsg.wake_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, prev_control_receive_ns) == 192, "StateMsg.prev_control_receive_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, max_gap_ns) == 200, "StateMsg.max_gap_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, misses) == 208, "StateMsg.misses");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, late_discarded) == 216, "StateMsg.late_discarded");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, prev_status) == 224, "StateMsg.prev_status");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_state_t, wake_gap_us) == 228, "StateMsg.wake_gap_us");

MANNHIL_STATIC_ASSERT(sizeof(mannhil_control_t) == 272, "ControlMsg size");
MANNHIL_STATIC_ASSERT(MANNHIL_ALIGNOF(mannhil_control_t) == 8, "ControlMsg alignment");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, state_seq) == 0, "ControlMsg.state_seq");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, state_publish_ns) == 8, "ControlMsg.state_publish_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, state_receive_ns) == 16, "ControlMsg.state_receive_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, control_publish_ns) == 24, "ControlMsg.control_publish_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, prev_step_total_ns) == 32, "ControlMsg.prev_step_total_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, prev_mem_read_ns) == 40, "ControlMsg.prev_mem_read_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, prev_forward_ns) == 48, "ControlMsg.prev_forward_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, prev_mem_write_ns) == 56, "ControlMsg.prev_mem_write_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, prev_nn_grad_ns) == 64, "ControlMsg.prev_nn_grad_ns");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, m) == 72, "ControlMsg.m");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, n) == 76, "ControlMsg.n");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, u) == 80, "ControlMsg.u");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, u_ad) == 112, "ControlMsg.u_ad");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_control_t, x_ref) == 144, "ControlMsg.x_ref");

MANNHIL_STATIC_ASSERT(sizeof(mannhil_hello_t) == 48, "Hello size");
MANNHIL_STATIC_ASSERT(MANNHIL_ALIGNOF(mannhil_hello_t) == 8, "Hello alignment");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_t, protocol_version) == 0, "Hello.protocol_version");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_t, n) == 4, "Hello.n");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_t, m) == 8, "Hello.m");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_t, clock_mode) == 12, "Hello.clock_mode");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_t, rate_hz) == 16, "Hello.rate_hz");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_t, run_id) == 24, "Hello.run_id");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_t, iceoryx2_version) == 32, "Hello.iceoryx2_version");

MANNHIL_STATIC_ASSERT(sizeof(mannhil_hello_ack_t) == 124, "HelloAck size");
MANNHIL_STATIC_ASSERT(MANNHIL_ALIGNOF(mannhil_hello_ack_t) == 4, "HelloAck alignment");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_ack_t, accepted) == 0, "HelloAck.accepted");
MANNHIL_STATIC_ASSERT(offsetof(mannhil_hello_ack_t, reason) == 4, "HelloAck.reason");

#endif /* MANNHIL_WIRE_H */
