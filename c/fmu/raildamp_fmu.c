/*
 * raildamp_fmu.c - an FMI 2.0 co-simulation slave around one law of the C library.
 *
 * `raildamp export-fmu` generates fmu_config.h (law id, GUID, default parameter vector,
 * sample period) and compiles this file with src/raildamp.c into binaries/linux64/.
 * Build for another platform from the FMU's sources/ folder:
 *     cc -std=c99 -O2 -ffp-contract=off -shared -fPIC -I. raildamp_fmu.c raildamp.c \
 *        -o <modelIdentifier>.so -lm
 *
 * Value references: 0..3 the inputs (relative displacement [m], relative velocity [m/s],
 * body velocity [m/s], body acceleration [m/s^2]); 4 the output, the damping coefficient
 * [N s/m]; 5 the sample period [s]; 100 + i slot i of the law's parameter vector (see
 * raildamp.h, rd_controller_init).
 *
 * Timing: the controller samples its inputs at the communication points that reach a
 * sampling instant (start + k * sample_period) and holds the coefficient it computes:
 * the output read after fmi2DoStep(t, h) is the coefficient commanded over [t, t + h)
 * from the inputs set at t. After initialisation the output is the law at the initial
 * inputs.
 *
 * State machine (FMI 2.0, section 4.2.4): each function checks the state it is called in.
 * A call outside its states returns fmi2Error with a logger message naming the function
 * and the state, and leaves the instance as it was. An error while running (parameters
 * that rd_controller_init rejects) puts the instance in the error state, from which only
 * fmi2GetReal, fmi2Reset, fmi2SetDebugLogging and fmi2FreeInstance are accepted. The
 * functions of what this FMU does not have (integers, booleans, strings, FMU states,
 * derivatives, model exchange) return fmi2Error with a message; fmi2Get*Status returns
 * fmi2Discard (no asynchronous steps).
 */
#include "fmi2Functions.h"
#include "fmu_config.h"
#include "raildamp.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define VR_INPUTS 0
#define VR_OUTPUT 4
#define VR_PERIOD 5
#define VR_PARAMS 100

/* the states of the FMI 2.0 co-simulation state machine this FMU has, as bits */
typedef enum {
    ST_INSTANTIATED = 1, ST_INITIALISATION = 2, ST_STEPPING = 4, ST_TERMINATED = 8,
    ST_ERROR = 16
} fmu_state;
#define ST_ANY (ST_INSTANTIATED | ST_INITIALISATION | ST_STEPPING | ST_TERMINATED | ST_ERROR)

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;          /* a copy of instanceName (the master may free its own) */
    fmi2Boolean logging;
    fmu_state state;
    double params[RD_N_PACKED];
    double period_s;
    double start_s;
    double inputs[4];
    double c;
    double next_sample;  /* index of the next sampling instant (a double: no overflow) */
    rd_controller ctrl;
} fmu_instance;

static const double default_params[RD_N_PACKED] = RD_FMU_DEFAULT_PARAMS;

static const char *state_name(fmu_state s)
{
    switch (s) {
    case ST_INSTANTIATED: return "instantiated";
    case ST_INITIALISATION: return "initialization mode";
    case ST_STEPPING: return "step complete";
    case ST_TERMINATED: return "terminated";
    case ST_ERROR: return "error";
    default: return "unknown";
    }
}

static void log_error(fmu_instance *f, const char *function, const char *message)
{
    if (f != NULL && f->cb.logger != NULL)
        f->cb.logger(f->cb.componentEnvironment, f->name, fmi2Error, "logStatusError", "%s: %s",
                     function, message);
}

/* whether `c` may call `function` now; logs the refusal otherwise */
static int allowed(fmi2Component c, int states, const char *function)
{
    fmu_instance *f = (fmu_instance *)c;
    if (f == NULL) return 0;
    if (f->state & states) return 1;
    if (f->cb.logger != NULL)
        f->cb.logger(f->cb.componentEnvironment, f->name, fmi2Error, "logStatusError",
                     "%s: not allowed in state %s", function, state_name(f->state));
    return 0;
}

/* what this FMU does not have: refused with a message */
static fmi2Status unsupported(fmi2Component c, const char *function)
{
    log_error((fmu_instance *)c, function, "not supported by this co-simulation FMU");
    return fmi2Error;
}

/* the controller's step from the current inputs */
static void sample(fmu_instance *f)
{
    rd_measurement m;
    rd_real c;
    m.relative_displacement = f->inputs[0];
    m.relative_velocity = f->inputs[1];
    m.body_velocity = f->inputs[2];
    m.body_acceleration = f->inputs[3];
    if (rd_controller_step(&f->ctrl, &m, &c) == RD_OK) f->c = c;
}

/* whether `vr` is an exposed parameter slot (value reference 100 + slot) */
static int param_slot(fmi2ValueReference vr)
{
    static const int exposed[] = RD_FMU_EXPOSED_SLOTS;
    size_t i;
    for (i = 0; i < sizeof exposed / sizeof exposed[0]; ++i)
        if (vr == (fmi2ValueReference)(VR_PARAMS + exposed[i])) return exposed[i];
    return -1;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n,
                               const fmi2String categories[])
{
    (void)n; (void)categories;
    if (!allowed(c, ST_ANY, "fmi2SetDebugLogging")) return fmi2Error;
    ((fmu_instance *)c)->logging = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String guid,
                              fmi2String resourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    fmu_instance *f;
    const char *name = instanceName != NULL ? instanceName : "";
    size_t n = strlen(name) + 1;
    (void)resourceLocation; (void)visible;
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL)
        return NULL;
    if (fmuType != fmi2CoSimulation || guid == NULL || strcmp(guid, RD_FMU_GUID) != 0) {
        if (functions->logger != NULL)
            functions->logger(functions->componentEnvironment, name, fmi2Error,
                              "logStatusError",
                              "fmi2Instantiate: this FMU is co-simulation only, GUID %s",
                              RD_FMU_GUID);
        return NULL;
    }
    f = (fmu_instance *)functions->allocateMemory(1, sizeof(fmu_instance));
    if (f == NULL) return NULL;
    memset(f, 0, sizeof *f);
    f->name = (char *)functions->allocateMemory(n, 1);
    if (f->name == NULL) {
        functions->freeMemory(f);
        return NULL;
    }
    memcpy(f->name, name, n);
    f->cb = *functions;
    f->logging = loggingOn;
    memcpy(f->params, default_params, sizeof f->params);
    f->period_s = RD_FMU_SAMPLE_PERIOD_S;
    f->state = ST_INSTANTIATED;
    return f;
}

void fmi2FreeInstance(fmi2Component c)
{
    fmu_instance *f = (fmu_instance *)c;
    if (f == NULL) return;
    f->cb.freeMemory(f->name);
    f->cb.freeMemory(f);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (!allowed(c, ST_INSTANTIATED, "fmi2SetupExperiment")) return fmi2Error;
    if (!isfinite(startTime)) {
        log_error((fmu_instance *)c, "fmi2SetupExperiment", "startTime must be finite");
        return fmi2Error;
    }
    ((fmu_instance *)c)->start_s = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    if (!allowed(c, ST_INSTANTIATED, "fmi2EnterInitializationMode")) return fmi2Error;
    ((fmu_instance *)c)->state = ST_INITIALISATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    fmu_instance *f = (fmu_instance *)c;
    int status;
    if (!allowed(c, ST_INITIALISATION, "fmi2ExitInitializationMode")) return fmi2Error;
    if (!(f->period_s > 0.0) || !isfinite(f->period_s)) {
        log_error(f, "fmi2ExitInitializationMode", "sample_period must be positive and finite");
        f->state = ST_ERROR;
        return fmi2Error;
    }
    status = rd_controller_init(&f->ctrl, RD_FMU_LAW_ID, f->params);
    if (status != RD_OK) {
        log_error(f, "fmi2ExitInitializationMode", rd_status_text(status));
        f->state = ST_ERROR;
        return fmi2Error;
    }
    sample(f);
    f->next_sample = 0.0;
    f->state = ST_STEPPING;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    if (!allowed(c, ST_STEPPING, "fmi2Terminate")) return fmi2Error;
    ((fmu_instance *)c)->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    fmu_instance *f = (fmu_instance *)c;
    if (!allowed(c, ST_ANY, "fmi2Reset")) return fmi2Error;
    memcpy(f->params, default_params, sizeof f->params);
    f->period_s = RD_FMU_SAMPLE_PERIOD_S;
    f->start_s = 0.0;
    memset(f->inputs, 0, sizeof f->inputs);
    f->c = 0.0;
    f->next_sample = 0.0;
    memset(&f->ctrl, 0, sizeof f->ctrl);
    f->state = ST_INSTANTIATED;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    fmu_instance *f = (fmu_instance *)c;
    size_t i;
    int slot;
    if (!allowed(c, ST_INITIALISATION | ST_STEPPING | ST_TERMINATED | ST_ERROR, "fmi2GetReal"))
        return fmi2Error;
    if (nvr > 0 && (vr == NULL || value == NULL)) {
        log_error(f, "fmi2GetReal", "NULL value reference or value array");
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        if (vr[i] < VR_OUTPUT) value[i] = f->inputs[vr[i] - VR_INPUTS];
        else if (vr[i] == VR_OUTPUT) value[i] = f->c;
        else if (vr[i] == VR_PERIOD) value[i] = f->period_s;
        else if ((slot = param_slot(vr[i])) >= 0) value[i] = f->params[slot];
        else { log_error(f, "fmi2GetReal", "unknown value reference"); return fmi2Error; }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    fmu_instance *f = (fmu_instance *)c;
    size_t i;
    int slot;
    if (!allowed(c, ST_INSTANTIATED | ST_INITIALISATION | ST_STEPPING, "fmi2SetReal"))
        return fmi2Error;
    if (nvr > 0 && (vr == NULL || value == NULL)) {
        log_error(f, "fmi2SetReal", "NULL value reference or value array");
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        if (vr[i] < VR_OUTPUT) { f->inputs[vr[i] - VR_INPUTS] = value[i]; continue; }
        if (f->state == ST_STEPPING) {
            log_error(f, "fmi2SetReal", "only inputs can be set after initialisation");
            return fmi2Error;
        }
        if (vr[i] == VR_PERIOD) f->period_s = value[i];
        else if ((slot = param_slot(vr[i])) >= 0) f->params[slot] = value[i];
        else { log_error(f, "fmi2SetReal", "not a parameter or input"); return fmi2Error; }
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmu_instance *f = (fmu_instance *)c;
    double tolerance, elapsed;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!allowed(c, ST_STEPPING, "fmi2DoStep")) return fmi2Error;
    if (!(h >= 0.0) || !isfinite(h)) {
        log_error(f, "fmi2DoStep", "the communication step size must be finite and >= 0");
        return fmi2Error;
    }
    if (!isfinite(t)) {
        log_error(f, "fmi2DoStep", "the communication point must be finite");
        return fmi2Error;
    }
    /* sample when t reaches the next sampling instant (1e-6 of a period absorbs the
     * rounding of the master's time) */
    tolerance = 1e-6 * f->period_s;
    elapsed = t - f->start_s + tolerance;
    if (elapsed >= f->next_sample * f->period_s) {
        sample(f);
        f->next_sample = floor(elapsed / f->period_s) + 1.0;
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    if (!allowed(c, 0, "fmi2CancelStep")) return fmi2Error;  /* no step is ever pending */
    return fmi2Error;
}

/* ---- what this FMU does not have: no integers, booleans, strings, states, derivatives -- */
#define RD_NO_VARIABLES(fn, type, cnst)                                                      \
    fmi2Status fn(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,               \
                  cnst type value[])                                                         \
    {                                                                                        \
        (void)vr; (void)value;                                                               \
        if (!allowed(c, ST_ANY, #fn)) return fmi2Error;                                      \
        return nvr == 0 ? fmi2OK : unsupported(c, #fn);                                      \
    }
RD_NO_VARIABLES(fmi2GetInteger, fmi2Integer, )
RD_NO_VARIABLES(fmi2GetBoolean, fmi2Boolean, )
RD_NO_VARIABLES(fmi2GetString, fmi2String, )
RD_NO_VARIABLES(fmi2SetInteger, fmi2Integer, const)
RD_NO_VARIABLES(fmi2SetBoolean, fmi2Boolean, const)
RD_NO_VARIABLES(fmi2SetString, fmi2String, const)

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s)
{ (void)s; return unsupported(c, "fmi2GetFMUstate"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s)
{ (void)s; return unsupported(c, "fmi2SetFMUstate"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s)
{ (void)s; return unsupported(c, "fmi2FreeFMUstate"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n)
{ (void)s; (void)n; return unsupported(c, "fmi2SerializedFMUstateSize"); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n)
{ (void)s; (void)b; (void)n; return unsupported(c, "fmi2SerializeFMUstate"); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
{ (void)b; (void)n; (void)s; return unsupported(c, "fmi2DeSerializeFMUstate"); }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real dv[], fmi2Real dz[])
{
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

/* no asynchronous steps: there is no status to report */
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{ (void)c; (void)s; (void)value; return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{ (void)c; (void)s; (void)value; return fmi2Discard; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{ (void)c; (void)s; (void)value; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{ (void)c; (void)s; (void)value; return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{ (void)c; (void)s; (void)value; return fmi2Discard; }

/* Model-exchange functions: this is a co-simulation FMU */
fmi2Status fmi2EnterEventMode(fmi2Component c) { return unsupported(c, "fmi2EnterEventMode"); }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e)
{ (void)e; return unsupported(c, "fmi2NewDiscreteStates"); }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{ return unsupported(c, "fmi2EnterContinuousTimeMode"); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean n, fmi2Boolean *e, fmi2Boolean *t)
{ (void)n; (void)e; (void)t; return unsupported(c, "fmi2CompletedIntegratorStep"); }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { (void)t; return unsupported(c, "fmi2SetTime"); }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n)
{ (void)x; (void)n; return unsupported(c, "fmi2SetContinuousStates"); }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real d[], size_t n)
{ (void)d; (void)n; return unsupported(c, "fmi2GetDerivatives"); }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real e[], size_t n)
{ (void)e; (void)n; return unsupported(c, "fmi2GetEventIndicators"); }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n)
{ (void)x; (void)n; return unsupported(c, "fmi2GetContinuousStates"); }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n)
{ (void)x; (void)n; return unsupported(c, "fmi2GetNominalsOfContinuousStates"); }
