/* The small co-simulation core the test FMUs share: a model (b747.c or
 * pendulum.c) gives its dimensions, parameters and derivative; core.c holds
 * the state and integrates one communication step with classic RK4 and
 * `substeps` sub-steps, input and command held (zero-order hold). fmi2_cs.c
 * and fmi3_cs.c wrap it in the two FMI APIs.
 *
 * Value references (the same in both FMI versions):
 *   0 time; 1..nx the states x; 10..10+nu-1 the inputs u; 19 the command s;
 *   20 the true uncertainty f (output); 30+i the real parameters;
 *   40 substeps, 41 fail_at_step, 42 warn_at_step (integers; -1 = never).
 * Model Exchange (fmi2_me.c, fmi3_me.c) adds 50..50+nx-1 the derivatives,
 * 43 terminate_at_s (real; the FMU asks to terminate at that time, -1 = never),
 * 44 reset_at_x1 (real; when x[1] rises above it, a state event resets x[0]
 * to 0) and 60 its event indicator z = reset_at_x1 - x[1].
 * Built with -DLOCKED_STATES, setting a state returns an error (as many
 * FMUs' computed states do). Written for the mannhil tests, independently of mannhil's plant crate. */
#ifndef MANNHIL_TEST_MODEL_H
#define MANNHIL_TEST_MODEL_H

#include <stddef.h>

#define MAX_X 8
#define MAX_U 4
#define MAX_P 8

#define VR_TIME 0
#define VR_X0 1
#define VR_U0 10
#define VR_S 19
#define VR_F 20
#define VR_P0 30
#define VR_SUBSTEPS 40
#define VR_FAIL_AT 41
#define VR_WARN_AT 42
#define VR_TERMINATE_AT 43
#define VR_RESET_AT 44
#define VR_Z 60
#define VR_DX0 50

typedef struct {
    int nx, nu, np;
    const double *p_default;
    /* dx = f(x, u, s) in uncertainty phase `phase`. */
    void (*deriv)(const double *p, int phase, const double *x, const double *u, double s,
                  double *dx);
    /* The true matched uncertainty f_t(x) in phase `phase`. */
    double (*uncertainty)(const double *p, int phase, const double *x);
    /* The phase in force during the period that starts at t_k (period h). */
    int (*phase)(double t_k, double h);
    /* The times the phase changes (Model Exchange: time events), ascending. */
    int n_changes;
    const double *change_t;
} ModelDef;

extern const ModelDef MODEL;

typedef struct {
    double x[MAX_X], u[MAX_U], s, f, p[MAX_P];
    double t, h_last;
    int substeps, fail_at_step, warn_at_step;
    long steps;
    double k[4][MAX_X], stage[MAX_X];
} Core;

void core_init(Core *c);
/* 0 on success, -1 for an unknown value reference (or a locked state). */
int core_get_real(const Core *c, unsigned vr, double *v);
int core_set_real(Core *c, unsigned vr, double v);
int core_get_int(const Core *c, unsigned vr, int *v);
int core_set_int(Core *c, unsigned vr, int v);
/* Recomputes the outputs at the current time (after initialisation). */
void core_update_outputs(Core *c);
/* Integrates [t, t + h]: 0 OK, 1 warning, 3 error; `msg` says why. */
int core_step(Core *c, double t, double h, char *msg, size_t n);

#endif
