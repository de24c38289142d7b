/* See model.h. */
#include <stdio.h>
#include <string.h>

#include "model.h"

void core_init(Core *c) {
    memset(c, 0, sizeof *c);
    for (int i = 0; i < MODEL.np; i++) c->p[i] = MODEL.p_default[i];
    c->substeps = 10;
    c->fail_at_step = -1;
    c->warn_at_step = -1;
}

int core_get_real(const Core *c, unsigned vr, double *v) {
    if (vr == VR_TIME) { *v = c->t; return 0; }
    if (vr >= VR_X0 && vr < VR_X0 + (unsigned)MODEL.nx) { *v = c->x[vr - VR_X0]; return 0; }
    if (vr >= VR_U0 && vr < VR_U0 + (unsigned)MODEL.nu) { *v = c->u[vr - VR_U0]; return 0; }
    if (vr == VR_S) { *v = c->s; return 0; }
    if (vr == VR_F) { *v = c->f; return 0; }
    if (vr >= VR_P0 && vr < VR_P0 + (unsigned)MODEL.np) { *v = c->p[vr - VR_P0]; return 0; }
    return -1;
}

int core_set_real(Core *c, unsigned vr, double v) {
#ifdef LOCKED_STATES
    /* Built for the linearize tests: the states are computed, never set. */
    if (vr >= VR_X0 && vr < VR_X0 + (unsigned)MODEL.nx) return -1;
#endif
    if (vr >= VR_X0 && vr < VR_X0 + (unsigned)MODEL.nx) { c->x[vr - VR_X0] = v; return 0; }
    if (vr >= VR_U0 && vr < VR_U0 + (unsigned)MODEL.nu) { c->u[vr - VR_U0] = v; return 0; }
    if (vr == VR_S) { c->s = v; return 0; }
    if (vr >= VR_P0 && vr < VR_P0 + (unsigned)MODEL.np) { c->p[vr - VR_P0] = v; return 0; }
    return -1;
}

int core_get_int(const Core *c, unsigned vr, int *v) {
    switch (vr) {
    case VR_SUBSTEPS: *v = c->substeps; return 0;
    case VR_FAIL_AT: *v = c->fail_at_step; return 0;
    case VR_WARN_AT: *v = c->warn_at_step; return 0;
    default: return -1;
    }
}

int core_set_int(Core *c, unsigned vr, int v) {
    switch (vr) {
    case VR_SUBSTEPS: if (v < 1) return -1; c->substeps = v; return 0;
    case VR_FAIL_AT: c->fail_at_step = v; return 0;
    case VR_WARN_AT: c->warn_at_step = v; return 0;
    default: return -1;
    }
}

void core_update_outputs(Core *c) {
    c->f = MODEL.uncertainty(c->p, MODEL.phase(c->t, c->h_last), c->x);
}

static void stage(Core *c, double coef, const double *k) {
    for (int i = 0; i < MODEL.nx; i++) c->stage[i] = c->x[i] + coef * k[i];
}

static void rk4(Core *c, int phase, double dt) {
    const double *u = c->u;
    MODEL.deriv(c->p, phase, c->x, u, c->s, c->k[0]);
    stage(c, 0.5 * dt, c->k[0]);
    MODEL.deriv(c->p, phase, c->stage, u, c->s, c->k[1]);
    stage(c, 0.5 * dt, c->k[1]);
    MODEL.deriv(c->p, phase, c->stage, u, c->s, c->k[2]);
    stage(c, dt, c->k[2]);
    MODEL.deriv(c->p, phase, c->stage, u, c->s, c->k[3]);
    for (int i = 0; i < MODEL.nx; i++)
        c->x[i] += dt / 6.0 * (c->k[0][i] + 2.0 * c->k[1][i] + 2.0 * c->k[2][i] + c->k[3][i]);
}

int core_step(Core *c, double t, double h, char *msg, size_t n) {
    long step = c->steps;
    if (c->fail_at_step >= 0 && step == c->fail_at_step) {
        snprintf(msg, n, "injected failure at step %ld (t = %g s, fail_at_step)", step, t);
        return 3;
    }
    int phase = MODEL.phase(t, h);
    double dt = h / c->substeps;
    for (int i = 0; i < c->substeps; i++) rk4(c, phase, dt);
    c->steps = step + 1;
    c->t = t + h;
    c->h_last = h;
    core_update_outputs(c);
    if (c->warn_at_step >= 0 && step == c->warn_at_step) {
        snprintf(msg, n, "injected warning at step %ld (warn_at_step)", step);
        return 1;
    }
    return 0;
}
