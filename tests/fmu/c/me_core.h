/* The Model Exchange side of the test FMUs, shared by fmi2_me.c and
 * fmi3_me.c: the model's state x, inputs and parameters live in a Core
 * (core.c); the importer integrates x. The uncertainty's phase is a discrete
 * state, switched in Event Mode at the model's change times (time events),
 * so a fixed-step importer that stops at them is exact. One event indicator,
 * z = reset_at_x1 - x[1], makes a state event: when x[1] rises above
 * reset_at_x1, Event Mode resets x[0] to 0 (valuesOfContinuousStatesChanged). */
#ifndef MANNHIL_TEST_ME_CORE_H
#define MANNHIL_TEST_ME_CORE_H

#include <stddef.h>

#include "model.h"

typedef struct {
    Core core;
    int phase;
    double terminate_at, reset_at;
    /* Whether x[1] > reset_at at the last event (-1 before the first). */
    int above;
    long completed;
} MeCore;

typedef struct {
    int terminate, values_changed;
    int next_defined;
    double next_time;
} MeEvent;

void me_init(MeCore *m);
/* 0 on success, -1 for an unknown value reference (or a locked state). */
int me_get_real(const MeCore *m, unsigned vr, double *v);
int me_set_real(MeCore *m, unsigned vr, double v);
/* The event indicator z[0]. */
double me_indicator(const MeCore *m);
/* Event Mode at the current time: switches the phase, resets x[0] when x[1]
 * rose above reset_at, asks to terminate at terminate_at. */
void me_update(MeCore *m, MeEvent *e, char *msg, size_t n);
/* completedIntegratorStep: 0 OK, 1 warning, 3 error (fail_at_step, warn_at_step). */
int me_completed(MeCore *m, char *msg, size_t n);

#endif
