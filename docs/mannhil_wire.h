/*
 * mannhil_wire.h: the payloads of the mannhil wire protocol, version 2, for a
 * C or C++ plant (docs/protocol.md explains every field and the protocol
 * around them).
 *
 * These structs mirror harness/sdk/src/transport/wire.rs field for field; the
 * test harness/sdk/tests/wire_header.rs compiles this header and compares
 * every size, offset and constant with the Rust side, so the two cannot
 * drift. All integers are native-endian, all times CLOCK_MONOTONIC
 * nanoseconds (one host), and no struct has implicit padding.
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
/* Capacity of every input-sized array (u, u_ad, f, u_applied, limits). */
#define MANNHIL_MAX_INPUT 4
/* Capacity of the extra signals a plant sends with each state. */
#define MANNHIL_MAX_EXTRA 8
/* Bytes of one extra signal's name, of the plant id, of an END text. */
#define MANNHIL_EXTRA_NAME_LEN 24
#define MANNHIL_PLANT_ID_LEN 64
#define MANNHIL_END_TEXT_LEN 96
/* Protocol version; the controller refuses any other. */
#define MANNHIL_PROTOCOL_VERSION 2u
/* mannhil_step_header_t.flags bit 0: the sender ends the run with this message. */
#define MANNHIL_FLAG_END 1u
/* Clock modes (mannhil_hello_t.clock_mode may also be CLOCK_ANY). */
#define MANNHIL_CLOCK_LOCKSTEP 0u
#define MANNHIL_CLOCK_REALTIME 1u
#define MANNHIL_CLOCK_ANY 2u
/* mannhil_hello_t.flags bits. */
#define MANNHIL_HELLO_HAS_LIMITS 1u
#define MANNHIL_HELLO_HAS_TRIM 2u
/* mannhil_state_t.prev_status values. */
#define MANNHIL_PREV_NONE 0u
#define MANNHIL_PREV_ON_TIME 1u
#define MANNHIL_PREV_MISSED 2u
/* mannhil_state_t.wake_gap_us: bits 0-29 the gap in us (saturating at
 * MANNHIL_WAKE_GAP_US_MAX), bits 30-31 its kind (MANNHIL_WAKE_GAP_KIND_*). */
#define MANNHIL_WAKE_GAP_US_MAX 0x3FFFFFFFu
#define MANNHIL_WAKE_GAP_KIND_SHIFT 30
/* Kinds: untold (the plant does not say, or it blocked by itself), no context
 * switch (the hypervisor), an involuntary switch (another task ran), a
 * voluntary switch in a busy-poll wait (stopped). max_gap_ns carries the same
 * kinds in bits 62-63 (MANNHIL_WAIT_GAP_NS_MAX, MANNHIL_WAIT_GAP_KIND_SHIFT). */
#define MANNHIL_WAKE_GAP_KIND_UNTOLD 0u
#define MANNHIL_WAKE_GAP_KIND_HYPERVISOR 1u
#define MANNHIL_WAKE_GAP_KIND_PREEMPTED 2u
#define MANNHIL_WAKE_GAP_KIND_BLOCKED 3u
#define MANNHIL_WAIT_GAP_NS_MAX 0x3FFFFFFFFFFFFFFFull
#define MANNHIL_WAIT_GAP_KIND_SHIFT 62
/* end_code of an END state or control. */
#define MANNHIL_END_NONE 0u
#define MANNHIL_END_COMPLETE 1u
#define MANNHIL_END_INTERRUPTED 2u
#define MANNHIL_END_DIVERGED 3u
#define MANNHIL_END_PROTOCOL_VIOLATION 4u
#define MANNHIL_END_FAILED 5u
#define MANNHIL_END_PEER_GONE 6u
/* The iceoryx2 version put into mannhil_hello_t.iceoryx2_version. */
#define MANNHIL_ICEORYX2_VERSION "0.10.0"

/* Service names: MANNHIL_SERVICE_PREFIX "/" <run id as 16 lower-case hex digits> "/" leaf. */
#define MANNHIL_SERVICE_PREFIX "mannhil"
#define MANNHIL_SERVICE_NAME_FORMAT "mannhil/%016llx/%s"
/* The environment variable `mannhil run --plant-cmd` hands the run id in. */
#define MANNHIL_RUN_ID_ENV "MANNHIL_RUN_ID"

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

/* Payload of `state`, plant -> controller: 432 bytes, align 8. */
typedef struct mannhil_state {
    double t;                           /* t_k = k h, s */
    uint32_t n;                         /* valid entries of x (the handshake's n) */
    uint32_t m;                         /* valid entries of f, u_applied */
    double x[MANNHIL_MAX_STATE];        /* the plant's outputs */
    double f[MANNHIL_MAX_INPUT];        /* true matched uncertainty (logging), 0 if unknown */
    double u_applied[MANNHIL_MAX_INPUT];/* input applied over the last period (deviation) */
    double extra[MANNHIL_MAX_EXTRA];    /* the extra signals named in the hello */
    uint64_t wake_ns;                   /* when the plant woke for this tick */
    uint64_t prev_control_receive_ns;   /* when the previous control arrived, 0 if it missed */
    uint64_t max_gap_ns;                /* longest pause in the waits since the last control */
    uint64_t misses;                    /* cumulative deadline misses */
    uint64_t late_discarded;            /* cumulative late controls discarded */
    uint64_t controls_lost;             /* cumulative gaps in the control seq */
    uint32_t prev_status;               /* MANNHIL_PREV_* */
    uint32_t wake_gap_us;               /* longest time not running while waking, us, | kind << 30 */
    uint32_t end_code;                  /* MANNHIL_END_* on an END state, else 0 */
    uint32_t prev_step_ns;              /* the plant's longest step since the last state, ns; 0 = not measured */
    uint8_t end_text[MANNHIL_END_TEXT_LEN]; /* why, on an END state; UTF-8, NUL padded */
} mannhil_state_t;

/* Payload of `control`, controller -> plant: 392 bytes, align 8. */
typedef struct mannhil_control {
    uint64_t state_seq;           /* header seq of the state answered */
    uint64_t state_publish_ns;    /* that state's publish_ns, echoed */
    uint64_t state_receive_ns;    /* when the controller received it */
    uint64_t control_publish_ns;  /* when this control was published */
    uint64_t prev_step_total_ns;  /* previous step: total */
    uint64_t prev_mem_read_ns;    /* ... memory read */
    uint64_t prev_forward_ns;     /* ... forward pass */
    uint64_t prev_mem_write_ns;   /* ... memory write */
    uint64_t prev_nn_grad_ns;     /* ... weight update */
    uint32_t m;                   /* valid entries of u, u_ad */
    uint32_t n;                   /* valid entries of x_ref */
    double s;                     /* the command s(t_k), held like u */
    double u[MANNHIL_MAX_INPUT];  /* THE CONTROL INPUT TO APPLY (deviation from trim) */
    double u_ad[MANNHIL_MAX_INPUT];   /* its adaptive part (information) */
    double x_ref[MANNHIL_MAX_STATE];  /* reference-model state (information) */
    uint64_t states_lost;         /* cumulative gaps in the state seq */
    uint32_t end_code;            /* MANNHIL_END_* on an END control, else 0 */
    uint32_t reserved;            /* 0 */
    uint8_t end_text[MANNHIL_END_TEXT_LEN]; /* why, on an END control */
} mannhil_control_t;

/* Payload of `hello`, plant -> controller (no user header): 408 bytes, align 8. */
typedef struct mannhil_hello {
    uint32_t protocol_version;     /* MANNHIL_PROTOCOL_VERSION */
    uint32_t n;                    /* outputs per state */
    uint32_t m;                    /* inputs */
    uint32_t clock_mode;           /* MANNHIL_CLOCK_*, ANY = the controller's */
    double rate_hz;                /* the rate the plant needs, 0 = any */
    uint64_t run_id;               /* the run id */
    uint8_t iceoryx2_version[16];  /* "0.10.0", NUL padded */
    uint32_t flags;                /* MANNHIL_HELLO_HAS_* */
    uint32_t n_extra;              /* valid extra_names */
    double u_trim[MANNHIL_MAX_INPUT];  /* operating-point input (information) */
    double u_min[MANNHIL_MAX_INPUT];   /* input limits, deviations from trim */
    double u_max[MANNHIL_MAX_INPUT];
    uint8_t plant_id[MANNHIL_PLANT_ID_LEN];  /* what the plant is (plant.id) */
    uint8_t extra_names[MANNHIL_MAX_EXTRA][MANNHIL_EXTRA_NAME_LEN];
} mannhil_hello_t;

/* Payload of `hello_ack`, controller -> plant (no user header): 184 bytes, align 8. */
typedef struct mannhil_hello_ack {
    uint32_t accepted;        /* 1 accepted, 0 refused */
    uint32_t clock_mode;      /* the run's clock: LOCKSTEP or REALTIME */
    double rate_hz;           /* the run's rate */
    uint64_t period_ns;       /* round(1e9 / rate_hz) */
    uint64_t deadline_ns;     /* a control later than tick + this is a miss */
    uint64_t steps;           /* ticks in the run */
    uint64_t peer_timeout_ns; /* silence after which a peer counts as gone */
    uint32_t n;               /* outputs expected per state */
    uint32_t m;               /* inputs sent per control */
    uint8_t reason[128];      /* why refused, UTF-8, NUL padded */
} mannhil_hello_ack_t;

#if defined(__cplusplus)
#define MANNHIL_STATIC_ASSERT static_assert
#define MANNHIL_ALIGNOF alignof
#else
#define MANNHIL_STATIC_ASSERT _Static_assert
#define MANNHIL_ALIGNOF _Alignof
#endif

MANNHIL_STATIC_ASSERT(sizeof(mannhil_step_header_t) == 48, "StepHeader size");
MANNHIL_STATIC_ASSERT(sizeof(mannhil_state_t) == 432, "StateMsg size");
MANNHIL_STATIC_ASSERT(sizeof(mannhil_control_t) == 392, "ControlMsg size");
MANNHIL_STATIC_ASSERT(sizeof(mannhil_hello_t) == 408, "Hello size");
MANNHIL_STATIC_ASSERT(sizeof(mannhil_hello_ack_t) == 184, "HelloAck size");
MANNHIL_STATIC_ASSERT(MANNHIL_ALIGNOF(mannhil_state_t) == 8, "StateMsg alignment");
MANNHIL_STATIC_ASSERT(MANNHIL_ALIGNOF(mannhil_hello_ack_t) == 8, "HelloAck alignment");

#endif /* MANNHIL_WIRE_H */
