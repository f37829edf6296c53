/* C step time per law: each vector row (the float32 build: each f32 row) stepped REPEAT
 * times through rd_controller_step, in BATCHES batches; the row's time is the median over
 * its batches of the mean per step (robust to the preemption of a shared machine); reported
 * as the median and the maximum over the rows, in ns. Usage: bench c/vectors/LAW.csv ... */
#define _POSIX_C_SOURCE 199309L
#include "raildamp.h"
#include "vectors.h"

#include <time.h>

#define REPEAT 250
#define BATCHES 9
#define MAX_ROWS 20000

#ifdef RD_FLOAT32
#define RD_PRECISION "f32"
#else
#define RD_PRECISION "f64"
#endif

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int compare(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double times[MAX_ROWS];

int main(int argc, char **argv)
{
    static char line[RD_LINE_MAX];
    int f;
    double worst_median = 0.0, worst_max = 0.0;
    char worst_median_law[64] = "", worst_max_law[64] = "";
    printf("law        prec  rows   median_ns  max_ns\n");
    for (f = 1; f < argc; ++f) {
        FILE *fh = fopen(argv[f], "r");
        rd_controller ctrl;
        double packed[RD_N_PACKED];
        rd_vector_row row;
        int law_id = -1, n = 0, kind, k;
        char name[64];
        volatile rd_real sink = 0;
        rd_law_name(argv[f], name, sizeof name);
        if (fh == NULL) { printf("%s: cannot open\n", argv[f]); return 1; }
        while (fgets(line, sizeof line, fh) != NULL && n < MAX_ROWS) {
            kind = rd_parse_line(line, &law_id, packed, &row);
            if (kind == 1 && rd_controller_init(&ctrl, law_id, packed) != RD_OK) return 1;
            if (kind == 2) {
                rd_measurement m;
                rd_real c = 0;
                double t0, batch[BATCHES];
                int b;
#ifdef RD_FLOAT32
                if (!row.f32) continue;
#endif
                m.relative_displacement = (rd_real)row.d;
                m.relative_velocity = (rd_real)row.vr;
                m.body_velocity = (rd_real)row.v;
                m.body_acceleration = (rd_real)row.a;
                for (b = 0; b < BATCHES; ++b) {
                    t0 = now_ns();
                    for (k = 0; k < REPEAT; ++k) {
                        rd_controller_step(&ctrl, &m, &c);
                        sink = c;
                    }
                    batch[b] = (now_ns() - t0) / REPEAT;
                }
                qsort(batch, BATCHES, sizeof batch[0], compare);
                times[n++] = batch[BATCHES / 2];
            }
        }
        fclose(fh);
        (void)sink;
        qsort(times, (size_t)n, sizeof times[0], compare);
        printf("%-10s %s  %5d  %9.1f  %7.1f\n", name, RD_PRECISION, n, times[n / 2], times[n - 1]);
        if (times[n / 2] > worst_median) {
            worst_median = times[n / 2];
            strcpy(worst_median_law, name);
        }
        if (times[n - 1] > worst_max) {
            worst_max = times[n - 1];
            strcpy(worst_max_law, name);
        }
    }
    printf("worst case %s: median %.1f ns (%s; target < 50 ns), max %.1f ns (%s)\n", RD_PRECISION,
           worst_median, worst_median_law, worst_max, worst_max_law);
    return 0;
}
