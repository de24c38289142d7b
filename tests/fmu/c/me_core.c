/* See me_core.h. */
#include <stdio.h>

#include "me_core.h"

void me_init(MeCore *m) {
    core_init(&m->core);
    m->phase = 0;
    m->terminate_at = -1.0;
    m->reset_at = 1e9;
    m->above = -1;
    m->completed = 0;
}

int me_get_real(const MeCore *m, unsigned vr, double *v) {
    const Core *c = &m->core;
    if (vr >= VR_DX0 && vr < VR_DX0 + (unsigned)MODEL.nx) {
        double dx[MAX_X];
        MODEL.deriv(c->p, m->phase, c->x, c->u, c->s, dx);
        *v = dx[vr - VR_DX0];
        return 0;
    }
    if (vr == VR_F) { *v = MODEL.uncertainty(c->p, m->phase, c->x); return 0; }
    if (vr == VR_TERMINATE_AT) { *v = m->terminate_at; return 0; }
    if (vr == VR_RESET_AT) { *v = m->reset_at; return 0; }
    if (vr == VR_Z) { *v = me_indicator(m); return 0; }
    return core_get_real(c, vr, v);
}

int me_set_real(MeCore *m, unsigned vr, double v) {
    if (vr == VR_TERMINATE_AT) { m->terminate_at = v; return 0; }
    if (vr == VR_RESET_AT) { m->reset_at = v; return 0; }
    return core_set_real(&m->core, vr, v);
}

double me_indicator(const MeCore *m) { return m->reset_at - m->core.x[1]; }

void me_update(MeCore *m, MeEvent *e, char *msg, size_t n) {
    double t = m->core.t;
    while (m->phase < MODEL.n_changes && t >= MODEL.change_t[m->phase]) m->phase++;
    int above = me_indicator(m) < 0.0;
    e->values_changed = m->above == 0 && above;
    if (e->values_changed) m->core.x[0] = 0.0;
    m->above = above;
    e->terminate = m->terminate_at >= 0.0 && t >= m->terminate_at;
    if (e->terminate) snprintf(msg, n, "terminate_at_s = %g s reached at t = %g s", m->terminate_at, t);
    e->next_defined = 0;
    e->next_time = 0.0;
    if (m->phase < MODEL.n_changes) {
        e->next_defined = 1;
        e->next_time = MODEL.change_t[m->phase];
    }
    if (m->terminate_at > t && (!e->next_defined || m->terminate_at < e->next_time)) {
        e->next_defined = 1;
        e->next_time = m->terminate_at;
    }
}

int me_completed(MeCore *m, char *msg, size_t n) {
    long step = m->completed++;
    if (m->core.fail_at_step >= 0 && step == m->core.fail_at_step) {
        snprintf(msg, n, "injected failure at integrator step %ld (fail_at_step)", step);
        return 3;
    }
    if (m->core.warn_at_step >= 0 && step == m->core.warn_at_step) {
        snprintf(msg, n, "injected warning at integrator step %ld (warn_at_step)", step);
        return 1;
    }
    return 0;
}
