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

typedef enum { ST_INSTANTIATED, ST_INITIALISATION, ST_STEPPING, ST_TERMINATED } fmu_state;

typedef struct {
    fmi2CallbackFunctions cb;
    fmi2String name;
    fmi2Boolean logging;
    fmu_state state;
    double params[RD_N_PACKED];
    double period_s;
    double start_s;
    double inputs[4];
    double c;
    long next_sample;
    rd_controller ctrl;
} fmu_instance;

static const double default_params[RD_N_PACKED] = RD_FMU_DEFAULT_PARAMS;

static void log_error(fmu_instance *f, const char *message)
{
    if (f != NULL && f->cb.logger != NULL)
        f->cb.logger(f->cb.componentEnvironment, f->name, fmi2Error, "error", "%s", message);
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
    rd_controller_step(&f->ctrl, &m, &c);
    f->c = c;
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
    if (c == NULL) return fmi2Error;
    ((fmu_instance *)c)->logging = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String guid,
                              fmi2String resourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    fmu_instance *f;
    (void)resourceLocation; (void)visible;
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL)
        return NULL;
    if (fmuType != fmi2CoSimulation || guid == NULL || strcmp(guid, RD_FMU_GUID) != 0) {
        if (functions->logger != NULL)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "error",
                              "this FMU is co-simulation only, GUID %s", RD_FMU_GUID);
        return NULL;
    }
    f = (fmu_instance *)functions->allocateMemory(1, sizeof(fmu_instance));
    if (f == NULL) return NULL;
    memset(f, 0, sizeof *f);
    f->cb = *functions;
    f->name = instanceName;
    f->logging = loggingOn;
    memcpy(f->params, default_params, sizeof f->params);
    f->period_s = RD_FMU_SAMPLE_PERIOD_S;
    f->state = ST_INSTANTIATED;
    return f;
}

void fmi2FreeInstance(fmi2Component c)
{
    fmu_instance *f = (fmu_instance *)c;
    if (f != NULL) f->cb.freeMemory(f);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (c == NULL) return fmi2Error;
    ((fmu_instance *)c)->start_s = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    if (c == NULL) return fmi2Error;
    ((fmu_instance *)c)->state = ST_INITIALISATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    fmu_instance *f = (fmu_instance *)c;
    int status;
    if (f == NULL) return fmi2Error;
    if (!(f->period_s > 0.0) || !isfinite(f->period_s)) {
        log_error(f, "sample_period must be positive and finite");
        return fmi2Error;
    }
    status = rd_controller_init(&f->ctrl, RD_FMU_LAW_ID, f->params);
    if (status != RD_OK) {
        log_error(f, rd_status_text(status));
        return fmi2Error;
    }
    sample(f);
    f->next_sample = 0;
    f->state = ST_STEPPING;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    if (c == NULL) return fmi2Error;
    ((fmu_instance *)c)->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    fmu_instance *f = (fmu_instance *)c;
    if (f == NULL) return fmi2Error;
    memcpy(f->params, default_params, sizeof f->params);
    f->period_s = RD_FMU_SAMPLE_PERIOD_S;
    memset(f->inputs, 0, sizeof f->inputs);
    f->c = 0.0;
    f->next_sample = 0;
    f->state = ST_INSTANTIATED;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    fmu_instance *f = (fmu_instance *)c;
    size_t i;
    int slot;
    if (f == NULL || (nvr > 0 && (vr == NULL || value == NULL))) return fmi2Error;
    for (i = 0; i < nvr; ++i) {
        if (vr[i] < VR_OUTPUT) value[i] = f->inputs[vr[i] - VR_INPUTS];
        else if (vr[i] == VR_OUTPUT) value[i] = f->c;
        else if (vr[i] == VR_PERIOD) value[i] = f->period_s;
        else if ((slot = param_slot(vr[i])) >= 0) value[i] = f->params[slot];
        else { log_error(f, "fmi2GetReal: unknown value reference"); return fmi2Error; }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    fmu_instance *f = (fmu_instance *)c;
    size_t i;
    int slot;
    if (f == NULL || (nvr > 0 && (vr == NULL || value == NULL))) return fmi2Error;
    for (i = 0; i < nvr; ++i) {
        if (vr[i] < VR_OUTPUT) { f->inputs[vr[i] - VR_INPUTS] = value[i]; continue; }
        if (f->state == ST_STEPPING || f->state == ST_TERMINATED) {
            log_error(f, "fmi2SetReal: only inputs can be set after initialisation");
            return fmi2Error;
        }
        if (vr[i] == VR_PERIOD) f->period_s = value[i];
        else if ((slot = param_slot(vr[i])) >= 0) f->params[slot] = value[i];
        else { log_error(f, "fmi2SetReal: not a parameter or input"); return fmi2Error; }
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmu_instance *f = (fmu_instance *)c;
    double tolerance;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (f == NULL || f->state != ST_STEPPING || !(h >= 0.0)) return fmi2Error;
    /* sample when t reaches the next sampling instant (1e-6 of a period absorbs the
     * rounding of the master's time) */
    tolerance = 1e-6 * f->period_s;
    if (t - f->start_s + tolerance >= (double)f->next_sample * f->period_s) {
        sample(f);
        f->next_sample = (long)floor((t - f->start_s + tolerance) / f->period_s) + 1;
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }

/* ---- what this FMU does not have: no integers, booleans, strings, states, derivatives -- */
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{ (void)c; (void)vr; (void)value; return nvr == 0 ? fmi2OK : fmi2Error; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{ (void)c; (void)vr; (void)value; return nvr == 0 ? fmi2OK : fmi2Error; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{ (void)c; (void)vr; (void)value; return nvr == 0 ? fmi2OK : fmi2Error; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{ (void)c; (void)vr; (void)value; return nvr == 0 ? fmi2OK : fmi2Error; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{ (void)c; (void)vr; (void)value; return nvr == 0 ? fmi2OK : fmi2Error; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{ (void)c; (void)vr; (void)value; return nvr == 0 ? fmi2OK : fmi2Error; }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n)
{ (void)c; (void)s; (void)n; return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n)
{ (void)c; (void)s; (void)b; (void)n; return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
{ (void)c; (void)b; (void)n; (void)s; return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real dv[], fmi2Real dz[])
{ (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{ (void)c; (void)vr; (void)nvr; (void)order; (void)value; return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{ (void)c; (void)vr; (void)nvr; (void)order; (void)value; return fmi2Error; }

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
fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e) { (void)c; (void)e; return fmi2Error; }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean n, fmi2Boolean *e, fmi2Boolean *t)
{ (void)c; (void)n; (void)e; (void)t; return fmi2Error; }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { (void)c; (void)t; return fmi2Error; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n)
{ (void)c; (void)x; (void)n; return fmi2Error; }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real d[], size_t n) { (void)c; (void)d; (void)n; return fmi2Error; }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real e[], size_t n) { (void)c; (void)e; (void)n; return fmi2Error; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) { (void)c; (void)x; (void)n; return fmi2Error; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n)
{ (void)c; (void)x; (void)n; return fmi2Error; }
