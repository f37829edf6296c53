/*
 * fmu_states.c - the FMU's FMI 2.0 state machine, called in and out of order.
 *
 * Built with raildamp_fmu.c, raildamp.c and tests/fmu/fmu_config.h (law sh). Every function
 * called in a state where FMI 2.0 does not allow it must return fmi2Error and log a message;
 * the allowed sequence must work. Under `make -C c sanitize` (ASan, UBSan) this also checks
 * that the instance keeps its own copy of instanceName (the name is freed right after
 * fmi2Instantiate and read by every later message) and that a tiny sample period with a
 * large communication point overflows nothing.
 */
#include "fmi2Functions.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int n_messages;
static char last_message[512];
static char last_instance[64];
static int failures;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    va_list args;
    (void)env; (void)status; (void)category;
    va_start(args, message);
    vsnprintf(last_message, sizeof last_message, message, args);
    va_end(args);
    snprintf(last_instance, sizeof last_instance, "%s", instance != NULL ? instance : "(null)");
    ++n_messages;
}

static void *allocate(size_t n, size_t size) { return calloc(n, size); }

static const fmi2CallbackFunctions callbacks = {logger, allocate, free, NULL, NULL};

#define CHECK(cond, what) do { if (!(cond)) { \
    printf("FAIL %s:%d %s\n", __FILE__, __LINE__, what); ++failures; } } while (0)

/* `call` must be refused with fmi2Error and one more logger message */
#define REFUSED(call) do { int before_ = n_messages; fmi2Status s_ = (call); \
    if (s_ != fmi2Error || n_messages != before_ + 1) { \
        printf("FAIL %s:%d %s returned %d with %d new messages\n", __FILE__, __LINE__, \
               #call, (int)s_, n_messages - before_); ++failures; } } while (0)
#define OK(call) do { fmi2Status s_ = (call); if (s_ != fmi2OK) { \
    printf("FAIL %s:%d %s returned %d (%s)\n", __FILE__, __LINE__, #call, (int)s_, \
           last_message); ++failures; } } while (0)

static fmi2Component instantiate(void)
{
    /* a name on the heap, freed at once: the instance must have copied it */
    char *name = malloc(16);
    fmi2Component c;
    strcpy(name, "controller");
    c = fmi2Instantiate(name, fmi2CoSimulation, "{raildamp-fmu-state-test}", "", &callbacks,
                        fmi2False, fmi2False);
    memset(name, 'x', 15);
    free(name);
    return c;
}

/* what no state of this FMU accepts: model exchange, FMU states, derivatives */
static void refuse_the_unsupported(fmi2Component c)
{
    fmi2Real x[1] = {0.0};
    fmi2Integer i[1] = {0};
    fmi2Boolean b[1] = {0};
    fmi2String s[1] = {"a"};
    fmi2ValueReference vr[1] = {0};
    fmi2FMUstate state = NULL;
    fmi2Byte bytes[4];
    size_t n = 0;
    fmi2EventInfo info;
    fmi2Boolean e, t;
    REFUSED(fmi2GetInteger(c, vr, 1, i));
    REFUSED(fmi2GetBoolean(c, vr, 1, b));
    REFUSED(fmi2GetString(c, vr, 1, s));
    REFUSED(fmi2SetInteger(c, vr, 1, i));
    REFUSED(fmi2SetBoolean(c, vr, 1, b));
    REFUSED(fmi2SetString(c, vr, 1, s));
    REFUSED(fmi2GetFMUstate(c, &state));
    REFUSED(fmi2SetFMUstate(c, state));
    REFUSED(fmi2FreeFMUstate(c, &state));
    REFUSED(fmi2SerializedFMUstateSize(c, state, &n));
    REFUSED(fmi2SerializeFMUstate(c, state, bytes, 4));
    REFUSED(fmi2DeSerializeFMUstate(c, bytes, 4, &state));
    REFUSED(fmi2GetDirectionalDerivative(c, vr, 1, vr, 1, x, x));
    REFUSED(fmi2SetRealInputDerivatives(c, vr, 1, i, x));
    REFUSED(fmi2GetRealOutputDerivatives(c, vr, 1, i, x));
    REFUSED(fmi2EnterEventMode(c));
    REFUSED(fmi2NewDiscreteStates(c, &info));
    REFUSED(fmi2EnterContinuousTimeMode(c));
    REFUSED(fmi2CompletedIntegratorStep(c, fmi2True, &e, &t));
    REFUSED(fmi2SetTime(c, 0.0));
    REFUSED(fmi2SetContinuousStates(c, x, 1));
    REFUSED(fmi2GetDerivatives(c, x, 1));
    REFUSED(fmi2GetEventIndicators(c, x, 1));
    REFUSED(fmi2GetContinuousStates(c, x, 1));
    REFUSED(fmi2GetNominalsOfContinuousStates(c, x, 1));
    REFUSED(fmi2CancelStep(c));
}

int main(void)
{
    fmi2ValueReference out_vr[1] = {4}, period_vr[1] = {5}, cmin_vr[1] = {100};
    fmi2ValueReference in_vr[4] = {0, 1, 2, 3};
    fmi2Real value[4] = {0.001, 0.01, 0.02, 0.1};
    fmi2Real got[1] = {0.0};
    fmi2Real tiny[1] = {1e-300};
    fmi2Real bad_cmin[1] = {-1.0};
    fmi2Component c;

    /* instantiated: no step, no exit, no terminate, no read */
    c = instantiate();
    CHECK(c != NULL, "fmi2Instantiate");
    REFUSED(fmi2DoStep(c, 0.0, 0.001, fmi2True));
    CHECK(strcmp(last_instance, "controller") == 0, "the logger gets the instance's own name");
    CHECK(strstr(last_message, "fmi2DoStep") != NULL && strstr(last_message, "instantiated") != NULL,
          "the message names the function and the state");
    REFUSED(fmi2ExitInitializationMode(c));
    REFUSED(fmi2Terminate(c));
    REFUSED(fmi2GetReal(c, out_vr, 1, got));
    refuse_the_unsupported(c);
    OK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    OK(fmi2SetReal(c, in_vr, 4, value));

    /* initialization mode: no step, no setup, no second enter, no terminate */
    OK(fmi2EnterInitializationMode(c));
    REFUSED(fmi2DoStep(c, 0.0, 0.001, fmi2True));
    REFUSED(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    REFUSED(fmi2EnterInitializationMode(c));
    REFUSED(fmi2Terminate(c));
    refuse_the_unsupported(c);
    OK(fmi2GetReal(c, period_vr, 1, got));
    CHECK(got[0] == 0.001, "the sample period reads back");

    /* step complete: steps and inputs; no parameter, no re-initialisation */
    OK(fmi2ExitInitializationMode(c));
    OK(fmi2GetReal(c, out_vr, 1, got));
    CHECK(got[0] == 50000.0, "sh at y1' vr > 0 with csky y1'/vr > cmax gives cmax");
    REFUSED(fmi2ExitInitializationMode(c));
    REFUSED(fmi2EnterInitializationMode(c));
    REFUSED(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    REFUSED(fmi2SetReal(c, cmin_vr, 1, value));
    REFUSED(fmi2DoStep(c, 0.0, -0.001, fmi2True));
    CHECK(strstr(last_message, "step size") != NULL, "a negative step size is named");
    REFUSED(fmi2DoStep(c, 1.0 / 0.0, 0.001, fmi2True));
    refuse_the_unsupported(c);
    OK(fmi2DoStep(c, 0.0, 0.001, fmi2True));
    OK(fmi2SetReal(c, in_vr, 4, value));

    /* terminated: reads, reset and free only */
    OK(fmi2Terminate(c));
    REFUSED(fmi2DoStep(c, 0.001, 0.001, fmi2True));
    REFUSED(fmi2Terminate(c));
    REFUSED(fmi2SetReal(c, in_vr, 4, value));
    REFUSED(fmi2EnterInitializationMode(c));
    refuse_the_unsupported(c);
    OK(fmi2GetReal(c, out_vr, 1, got));

    /* reset: instantiated again, with the defaults */
    OK(fmi2Reset(c));
    REFUSED(fmi2DoStep(c, 0.0, 0.001, fmi2True));
    REFUSED(fmi2GetReal(c, out_vr, 1, got));

    /* a rejected parameter at initialisation: the error state takes only reads, reset, free */
    OK(fmi2SetReal(c, cmin_vr, 1, bad_cmin));
    OK(fmi2EnterInitializationMode(c));
    REFUSED(fmi2ExitInitializationMode(c));
    CHECK(strstr(last_message, "negative") != NULL, "the init status is in the message");
    REFUSED(fmi2DoStep(c, 0.0, 0.001, fmi2True));
    REFUSED(fmi2ExitInitializationMode(c));
    REFUSED(fmi2SetReal(c, in_vr, 4, value));
    REFUSED(fmi2Terminate(c));
    OK(fmi2GetReal(c, cmin_vr, 1, got));
    CHECK(got[0] == -1.0, "the rejected parameter reads back");
    OK(fmi2Reset(c));

    /* a tiny sample period and a far communication point: no integer overflow */
    OK(fmi2SetReal(c, period_vr, 1, tiny));
    OK(fmi2EnterInitializationMode(c));
    OK(fmi2ExitInitializationMode(c));
    OK(fmi2DoStep(c, 1e10, 1.0, fmi2True));
    OK(fmi2DoStep(c, 1e10 + 1.0, 1.0, fmi2True));
    OK(fmi2Terminate(c));
    fmi2FreeInstance(c);

    /* no callbacks, a wrong GUID or model exchange: no instance */
    CHECK(fmi2Instantiate("x", fmi2CoSimulation, "{raildamp-fmu-state-test}", "", NULL,
                          fmi2False, fmi2False) == NULL, "no callbacks");
    CHECK(fmi2Instantiate("x", fmi2ModelExchange, "{raildamp-fmu-state-test}", "", &callbacks,
                          fmi2False, fmi2False) == NULL, "model exchange");
    CHECK(fmi2Instantiate("x", fmi2CoSimulation, "{other}", "", &callbacks, fmi2False,
                          fmi2False) == NULL, "a wrong GUID");
    /* a NULL instance is refused by every function */
    CHECK(fmi2DoStep(NULL, 0.0, 0.001, fmi2True) == fmi2Error, "NULL instance");
    CHECK(fmi2Reset(NULL) == fmi2Error, "NULL instance");
    fmi2FreeInstance(NULL);

    printf("fmu state machine: %d messages, %s\n", n_messages, failures ? "FAIL" : "ok");
    return failures ? 1 : 0;
}
