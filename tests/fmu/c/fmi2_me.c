/* The FMI 2.0 Model Exchange API over me_core.c (see me_core.h). Compiled
 * against the standard's own headers (shipped in the fmpy package of the test venv). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "me_core.h"

typedef struct {
    MeCore me;
    fmi2CallbackFunctions cb;
    char name[128];
} Inst;

static void say(Inst *in, fmi2Status st, const char *msg) {
    if (in->cb.logger) in->cb.logger(in->cb.componentEnvironment, in->name, st, "logAll", "%s", msg);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible; (void)logging;
    if (type != fmi2ModelExchange || !guid || strcmp(guid, MODEL_GUID) != 0) return NULL;
    Inst *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    me_init(&in->me);
    if (cb) in->cb = *cb;
    snprintf(in->name, sizeof in->name, "%s", name ? name : "");
    return in;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_on, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean stop_on, fmi2Real stop) {
    (void)tol_on; (void)tol; (void)stop_on; (void)stop;
    ((Inst *)c)->me.core.t = t0;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    me_init(&((Inst *)c)->me);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    for (size_t i = 0; i < n; i++)
        if (me_get_real(&((Inst *)c)->me, vr[i], &v[i]) != 0) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    for (size_t i = 0; i < n; i++)
        if (me_set_real(&((Inst *)c)->me, vr[i], v[i]) != 0) {
            char msg[96];
            snprintf(msg, sizeof msg, "fmi2SetReal: variable %u cannot be set", vr[i]);
            say(c, fmi2Error, msg);
            return fmi2Error;
        }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    for (size_t i = 0; i < n; i++)
        if (core_get_int(&((Inst *)c)->me.core, vr[i], &v[i]) != 0) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    for (size_t i = 0; i < n; i++)
        if (core_set_int(&((Inst *)c)->me.core, vr[i], v[i]) != 0) return fmi2Error;
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Inst *in = c;
    MeEvent e;
    char msg[160] = "";
    me_update(&in->me, &e, msg, sizeof msg);
    if (e.terminate) say(in, fmi2OK, msg);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = e.terminate ? fmi2True : fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = e.values_changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = e.next_defined ? fmi2True : fmi2False;
    info->nextEventTime = e.next_time;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_prior,
                                       fmi2Boolean *enter_event, fmi2Boolean *terminate) {
    (void)no_prior;
    Inst *in = c;
    *enter_event = fmi2False;
    *terminate = fmi2False;
    char msg[160] = "";
    int r = me_completed(&in->me, msg, sizeof msg);
    if (r == 0) return fmi2OK;
    fmi2Status st = r == 1 ? fmi2Warning : fmi2Error;
    say(in, st, msg);
    return st;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {
    ((Inst *)c)->me.core.t = t;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    if (n != (size_t)MODEL.nx) return fmi2Error;
    memcpy(((Inst *)c)->me.core.x, x, n * sizeof x[0]);
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    if (n != (size_t)MODEL.nx) return fmi2Error;
    memcpy(x, ((Inst *)c)->me.core.x, n * sizeof x[0]);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    const MeCore *m = &((Inst *)c)->me;
    if (n != (size_t)MODEL.nx) return fmi2Error;
    MODEL.deriv(m->core.p, m->phase, m->core.x, m->core.u, m->core.s, dx);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    if (n != 1) return fmi2Error;
    z[0] = me_indicator(&((Inst *)c)->me);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real nominals[], size_t n) {
    (void)c;
    for (size_t i = 0; i < n; i++) nominals[i] = 1.0;
    return fmi2OK;
}

/* The FMU state is a copy of the core (no description declares canGetAndSetFMUstate). */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    MeCore *copy = *state ? (MeCore *)*state : malloc(sizeof *copy);
    if (!copy) return fmi2Error;
    *copy = ((Inst *)c)->me;
    *state = copy;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    if (!state) return fmi2Error;
    ((Inst *)c)->me = *(const MeCore *)state;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)c;
    free(*state);
    *state = NULL;
    return fmi2OK;
}
