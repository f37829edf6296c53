/* The configuration the FMU state-machine test builds raildamp_fmu.c with: law sh
 * (cmin 3333, cmax 50000, csky 50000 N s/m), a 1 ms sample period. `raildamp export-fmu`
 * generates this file for a real FMU. */
#define RD_FMU_LAW_ID 1
#define RD_FMU_GUID "{raildamp-fmu-state-test}"
#define RD_FMU_SAMPLE_PERIOD_S 0.001
#define RD_FMU_DEFAULT_PARAMS {3333.0, 50000.0, 50000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, \
    0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, \
    0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}
#define RD_FMU_EXPOSED_SLOTS {0, 1, 2}
