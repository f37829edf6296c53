/* Test runner: every row of the given vector files through the C library, compared with
 * the Python laws' coefficient (float64: 1e-12 relative, float32: 1e-5 relative), the mixed
 * laws' selector state checked too; then init's status codes on invalid parameters.
 * Usage: run_vectors c/vectors/LAW.csv .... Exit 0 when everything agrees. */
#include "raildamp.h"
#include "vectors.h"

#include <math.h>

#ifdef RD_FLOAT32
#define RD_TOL 1e-5
#define RD_PRECISION "f32"
#else
#define RD_TOL 1e-12
#define RD_PRECISION "f64"
#endif

static double rel_error(double got, double want)
{
    double scale = fabs(want) > fabs(got) ? fabs(want) : fabs(got);
    if (got == want) return 0.0;
    if (!(scale > 0.0) || got != got) return INFINITY;
    return fabs(got - want) / scale;
}

static int run_file(const char *path)
{
    static char line[RD_LINE_MAX];
    FILE *fh = fopen(path, "r");
    rd_controller ctrl;
    double packed[RD_N_PACKED];
    rd_vector_row row;
    int law_id = -1, have = 0, kind, status, failures = 0, checked = 0, skipped = 0, lineno = 0;
    double worst = 0.0;
    char name[64];
    rd_law_name(path, name, sizeof name);
    if (fh == NULL) { printf("%-10s cannot open %s\n", name, path); return 1; }
    while (fgets(line, sizeof line, fh) != NULL) {
        ++lineno;
        kind = rd_parse_line(line, &law_id, packed, &row);
        if (kind < 0) { printf("%s:%d: malformed line\n", path, lineno); ++failures; break; }
        if (kind == 1) {
            status = rd_controller_init(&ctrl, law_id, packed);
            if (status != RD_OK) {
                printf("%s:%d: init failed: %s\n", path, lineno, rd_status_text(status));
                ++failures;
                break;
            }
            have = 1;
        } else if (kind == 2 && have) {
            rd_measurement m;
            rd_real c;
            double err;
#ifdef RD_FLOAT32
            if (!row.f32) { ++skipped; continue; }
#endif
            if (row.reset) rd_controller_reset(&ctrl);
            m.relative_displacement = (rd_real)row.d;
            m.relative_velocity = (rd_real)row.vr;
            m.body_velocity = (rd_real)row.v;
            m.body_acceleration = (rd_real)row.a;
            rd_controller_step(&ctrl, &m, &c);
            err = rel_error((double)c, row.c);
            ++checked;
            if (err > worst) worst = err;
            if (err > RD_TOL || rd_controller_selected(&ctrl) != row.selected) {
                if (failures < 5)
                    printf("%s:%d (%s): c = %.17g, expected %.17g (rel %.3g), selected %d, "
                           "expected %d\n", path, lineno, row.case_name, (double)c, row.c, err,
                           rd_controller_selected(&ctrl), row.selected);
                ++failures;
            }
        }
    }
    fclose(fh);
    printf("%-10s %s rows %5d  skipped %4d  max rel error %.3g  %s\n", name, RD_PRECISION,
           checked, skipped, worst, failures ? "FAIL" : "ok");
    return failures != 0 || checked == 0;
}

/* init must return a status for invalid parameters, never crash */
static int check_statuses(void)
{
    int failures = 0;
    double p[40];
    int i;
    rd_sh inst;
    rd_sh_params sp = {3333.0, 50000.0, 50000.0};
    rd_new_sh_params np;
    rd_new_sh ninst;
    rd_sh_gh_params gp = {3333.0, 50000.0, 50000.0, 1.5};
    rd_sh_gh ginst;
    rd_controller ctrl;
    rd_measurement m = {0.001, 0.01, 0.02, 0.1};
    rd_real c = (rd_real)-7.0;
#define EXPECT(expr, want) do { int got_ = (expr); if (got_ != (want)) { \
        printf("status check %s: got %d, expected %d\n", #expr, got_, (want)); ++failures; } } while (0)
    EXPECT(rd_sh_init(NULL, &sp), RD_ERR_NULL);
    EXPECT(rd_sh_init(&inst, NULL), RD_ERR_NULL);
    EXPECT(rd_sh_init(&inst, &sp), RD_OK);
    EXPECT(rd_sh_step(&inst, NULL, NULL), RD_ERR_NULL);
    EXPECT(rd_sh_step(&inst, &m, &c), RD_OK);
    sp.cmin = 60000.0;
    EXPECT(rd_sh_init(&inst, &sp), RD_ERR_LIMITS);
    /* a failed init leaves the instance unusable: no output is written */
    c = (rd_real)-7.0;
    EXPECT(rd_sh_step(&inst, &m, &c), RD_ERR_NOT_INITIALISED);
    EXPECT(c == (rd_real)-7.0, 1);
    /* never initialised: zeroed or garbage memory */
    memset(&inst, 0, sizeof inst);
    EXPECT(rd_sh_step(&inst, &m, &c), RD_ERR_NOT_INITIALISED);
    memset(&inst, 0xa5, sizeof inst);
    EXPECT(rd_sh_step(&inst, &m, &c), RD_ERR_NOT_INITIALISED);
    rd_sh_reset(&inst);  /* a no-op, not a write through garbage */
    memset(&ctrl, 0, sizeof ctrl);
    EXPECT(rd_controller_step(&ctrl, &m, &c), RD_ERR_NOT_INITIALISED);
    EXPECT(rd_controller_selected(&ctrl), -1);
    EXPECT(c == (rd_real)-7.0, 1);
    sp.cmin = -1.0;
    EXPECT(rd_sh_init(&inst, &sp), RD_ERR_NEGATIVE);
    sp.cmin = (rd_real)NAN;
    EXPECT(rd_sh_init(&inst, &sp), RD_ERR_NOT_FINITE);
    sp.cmin = 3333.0; sp.cmax = 0.0;
    EXPECT(rd_sh_init(&inst, &sp), RD_ERR_NOT_POSITIVE);
    EXPECT(rd_sh_gh_init(&ginst, &gp), RD_ERR_WEIGHT);
    memset(&np, 0, sizeof np);
    np.cmin = 3333.0; np.cmax = 50000.0; np.csky = 50000.0;
    EXPECT(rd_new_sh_init(&ninst, &np), RD_ERR_REGIONS);
    np.alpha.n = RD_MAX_REGIONS + 1;
    EXPECT(rd_new_sh_init(&ninst, &np), RD_ERR_REGIONS);
    np.alpha.n = 3;
    np.alpha.gain[0] = 1.0; np.alpha.gain[1] = 2.0; np.alpha.gain[2] = 3.0;
    np.alpha.threshold_m_s[0] = 0.02; np.alpha.threshold_m_s[1] = 0.01;
    EXPECT(rd_new_sh_init(&ninst, &np), RD_ERR_THRESHOLDS);
    np.alpha.threshold_m_s[1] = 0.03;
    EXPECT(rd_new_sh_init(&ninst, &np), RD_OK);
    np.alpha.gain[2] = 0.0;
    EXPECT(rd_new_sh_init(&ninst, &np), RD_ERR_NOT_POSITIVE);
    for (i = 0; i < 40; ++i) p[i] = 0.0;
    p[RD_P_CMAX] = 50000.0;
    EXPECT(rd_controller_init(&ctrl, 99, p), RD_ERR_UNKNOWN_LAW);
    EXPECT(rd_controller_step(&ctrl, &m, &c), RD_ERR_NOT_INITIALISED);
    EXPECT(rd_controller_init(&ctrl, RD_LAW_SH_DV, p), RD_ERR_NOT_POSITIVE);  /* ks = 0 */
    p[RD_P_N_ALPHA] = 2.5;
    EXPECT(rd_controller_init(&ctrl, RD_LAW_NEW_SH, p), RD_ERR_REGIONS);
    EXPECT(rd_controller_init(&ctrl, RD_LAW_ADD, p), RD_OK);
    EXPECT(rd_controller_step(&ctrl, &m, &c), RD_OK);
    EXPECT(c == (rd_real)50000.0, 1);  /* add: y1'' vr > 0 gives cmax */
    EXPECT(rd_controller_init(&ctrl, RD_LAW_SH_DV, p), RD_ERR_NOT_POSITIVE);
    EXPECT(rd_controller_step(&ctrl, &m, &c), RD_ERR_NOT_INITIALISED);
    EXPECT(rd_controller_step(NULL, NULL, NULL), RD_ERR_NULL);
    printf("status checks %s: %s\n", RD_PRECISION, failures ? "FAIL" : "ok");
    return failures;
}

int main(int argc, char **argv)
{
    int i, failed = 0;
    for (i = 1; i < argc; ++i) failed += run_file(argv[i]);
    failed += check_statuses();
    if (argc < 2) { printf("usage: run_vectors FILE.csv...\n"); return 2; }
    return failed ? 1 : 0;
}
