/* The FMI 3.0 Co-Simulation API over core.c (see model.h). Compiled against
 * the standard's own headers (shipped in the fmpy package of the test venv). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "model.h"

typedef struct {
    Core core;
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

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         fmi3Boolean visible, fmi3Boolean logging,
                                         fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference req[], size_t n_req,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    (void)name; (void)resources; (void)visible; (void)logging; (void)event_mode;
    (void)early_return; (void)req; (void)n_req; (void)update;
    if (!token || strcmp(token, MODEL_GUID) != 0) return NULL;
    Inst *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    core_init(&in->core);
    in->env = env;
    in->log = log;
    return in;
}


void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_on, fmi3Float64 tol,
                                       fmi3Float64 t0, fmi3Boolean stop_on, fmi3Float64 stop) {
    (void)tol_on; (void)tol; (void)stop_on; (void)stop;
    ((Inst *)c)->core.t = t0;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    core_update_outputs(&((Inst *)c)->core);
    return fmi3OK;
}

fmi3Status fmi3EnterStepMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }

fmi3Status fmi3Reset(fmi3Instance c) {
    core_init(&((Inst *)c)->core);
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[],
                          size_t nv) {
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++)
        if (core_get_real(&((Inst *)c)->core, vr[i], &v[i]) != 0) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 v[], size_t nv) {
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++)
        if (core_set_real(&((Inst *)c)->core, vr[i], v[i]) != 0) {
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
        if (core_get_int(&((Inst *)c)->core, vr[i], &v[i]) != 0) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        const fmi3Int32 v[], size_t nv) {
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++)
        if (core_set_int(&((Inst *)c)->core, vr[i], v[i]) != 0) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior,
                      fmi3Boolean *event_needed, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *last_ok) {
    (void)no_prior;
    Inst *in = c;
    *event_needed = fmi3False;
    *terminate = fmi3False;
    *early = fmi3False;
    char msg[256] = "";
    int r = core_step(&in->core, t, h, msg, sizeof msg);
    *last_ok = r == 3 ? t : t + h;
    if (r == 0) return fmi3OK;
    fmi3Status st = r == 1 ? fmi3Warning : fmi3Error;
    say(in, st, msg);
    return st;
}
