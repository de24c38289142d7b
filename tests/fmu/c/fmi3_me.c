/* The FMI 3.0 Model Exchange API over me_core.c (see me_core.h). Compiled
 * against the standard's own headers (shipped in the fmpy package of the test venv). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "me_core.h"

typedef struct {
    MeCore me;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Inst;

static void say(Inst *in, fmi3Status st, const char *msg) {
    if (in->log) in->log(in->env, st, "logAll", msg);
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources,
                                          fmi3Boolean visible, fmi3Boolean logging,
                                          fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    (void)name; (void)resources; (void)visible; (void)logging;
    if (!token || strcmp(token, MODEL_GUID) != 0) return NULL;
    Inst *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    me_init(&in->me);
    in->env = env;
    in->log = log;
    return in;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_on, fmi3Float64 tol,
                                       fmi3Float64 t0, fmi3Boolean stop_on, fmi3Float64 stop) {
    (void)tol_on; (void)tol; (void)stop_on; (void)stop;
    ((Inst *)c)->me.core.t = t0;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3EnterEventMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }

fmi3Status fmi3Reset(fmi3Instance c) {
    me_init(&((Inst *)c)->me);
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[],
                          size_t nv) {
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++)
        if (me_get_real(&((Inst *)c)->me, vr[i], &v[i]) != 0) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 v[], size_t nv) {
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++)
        if (me_set_real(&((Inst *)c)->me, vr[i], v[i]) != 0) {
            char msg[96];
            snprintf(msg, sizeof msg, "fmi3SetFloat64: variable %u cannot be set", vr[i]);
            say(c, fmi3Error, msg);
            return fmi3Error;
        }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[],
                        size_t nv) {
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++)
        if (core_get_int(&((Inst *)c)->me.core, vr[i], &v[i]) != 0) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        const fmi3Int32 v[], size_t nv) {
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++)
        if (core_set_int(&((Inst *)c)->me.core, vr[i], v[i]) != 0) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *need_update,
                                    fmi3Boolean *terminate, fmi3Boolean *nominals_changed,
                                    fmi3Boolean *values_changed, fmi3Boolean *next_defined,
                                    fmi3Float64 *next_time) {
    Inst *in = c;
    MeEvent e;
    char msg[160] = "";
    me_update(&in->me, &e, msg, sizeof msg);
    if (e.terminate) say(in, fmi3OK, msg);
    *need_update = fmi3False;
    *terminate = e.terminate ? fmi3True : fmi3False;
    *nominals_changed = fmi3False;
    *values_changed = e.values_changed ? fmi3True : fmi3False;
    *next_defined = e.next_defined ? fmi3True : fmi3False;
    *next_time = e.next_time;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_prior,
                                       fmi3Boolean *enter_event, fmi3Boolean *terminate) {
    (void)no_prior;
    Inst *in = c;
    *enter_event = fmi3False;
    *terminate = fmi3False;
    char msg[160] = "";
    int r = me_completed(&in->me, msg, sizeof msg);
    if (r == 0) return fmi3OK;
    fmi3Status st = r == 1 ? fmi3Warning : fmi3Error;
    say(in, st, msg);
    return st;
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) {
    ((Inst *)c)->me.core.t = t;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    if (n != (size_t)MODEL.nx) return fmi3Error;
    memcpy(((Inst *)c)->me.core.x, x, n * sizeof x[0]);
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    if (n != (size_t)MODEL.nx) return fmi3Error;
    memcpy(x, ((Inst *)c)->me.core.x, n * sizeof x[0]);
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
    const MeCore *m = &((Inst *)c)->me;
    if (n != (size_t)MODEL.nx) return fmi3Error;
    MODEL.deriv(m->core.p, m->phase, m->core.x, m->core.u, m->core.s, dx);
    return fmi3OK;
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) {
    if (n != 1) return fmi3Error;
    z[0] = me_indicator(&((Inst *)c)->me);
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t n) {
    (void)c;
    for (size_t i = 0; i < n; i++) nominals[i] = 1.0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    (void)c;
    *n = 1;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    (void)c;
    *n = (size_t)MODEL.nx;
    return fmi3OK;
}
