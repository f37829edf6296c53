/* Reading c/vectors/<law>.csv (format: scripts/gen_vectors.py). Shared by the test runner
 * and the benchmark; fixed-size buffers, no dynamic memory. */
#ifndef RD_TEST_VECTORS_H
#define RD_TEST_VECTORS_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RD_LINE_MAX 4096

typedef struct {
    char case_name[32];
    int reset, selected, f32;
    double d, vr, v, a, c;
} rd_vector_row;

/* Splits `line` at commas in place; returns the number of fields (at most max_fields). */
static int rd_split(char *line, char **fields, int max_fields)
{
    int n = 0;
    char *s = line;
    while (n < max_fields) {
        char *comma = strchr(s, ',');
        fields[n++] = s;
        if (comma == NULL) break;
        *comma = '\0';
        s = comma + 1;
    }
    return n;
}

/* 1 for a params line (law id and packed vector filled), 2 for a row, 0 for a comment or
 * blank line, -1 for a malformed line. */
static int rd_parse_line(char *line, int *law_id, double *packed, rd_vector_row *row)
{
    char *f[48];
    int n, i;
    line[strcspn(line, "\r\n")] = '\0';
    if (line[0] == '#' || line[0] == '\0') return 0;
    n = rd_split(line, f, 48);
    if (strcmp(f[0], "params") == 0) {
        if (n != 2 + 40) return -1;
        *law_id = atoi(f[1]);
        for (i = 0; i < 40; ++i) packed[i] = strtod(f[2 + i], NULL);
        return 1;
    }
    if (strcmp(f[0], "row") == 0 && n == 10) {
        strncpy(row->case_name, f[1], sizeof row->case_name - 1);
        row->case_name[sizeof row->case_name - 1] = '\0';
        row->reset = atoi(f[2]);
        row->d = strtod(f[3], NULL);
        row->vr = strtod(f[4], NULL);
        row->v = strtod(f[5], NULL);
        row->a = strtod(f[6], NULL);
        row->c = strtod(f[7], NULL);
        row->selected = atoi(f[8]);
        row->f32 = atoi(f[9]);
        return 2;
    }
    return -1;
}

/* "c/vectors/sh-dv.csv" -> "sh-dv" */
static void rd_law_name(const char *path, char *out, size_t size)
{
    const char *base = strrchr(path, '/');
    size_t n;
    base = base ? base + 1 : path;
    n = strcspn(base, ".");
    if (n >= size) n = size - 1;
    memcpy(out, base, n);
    out[n] = '\0';
}

#endif
