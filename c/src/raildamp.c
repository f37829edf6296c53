/*
 * raildamp.c - the control laws (see include/raildamp.h for equations, units, sources).
 *
 * Each step repeats the arithmetic of the law's Python kernel in src/raildamp/control/,
 * operation for operation, so the float64 build equals it to the last bit (the test
 * vectors allow 1e-12).
 */
#include "raildamp.h"

#include <math.h>
#include <stddef.h>

#define RD_PI 3.141592653589793

const char *rd_status_text(int status)
{
    switch (status) {
    case RD_OK: return "ok";
    case RD_ERR_NULL: return "a pointer argument is NULL";
    case RD_ERR_NOT_FINITE: return "a parameter is NaN or infinite";
    case RD_ERR_NEGATIVE: return "a parameter that must be non-negative is negative";
    case RD_ERR_NOT_POSITIVE: return "a parameter that must be positive is not";
    case RD_ERR_LIMITS: return "cmin exceeds cmax";
    case RD_ERR_REGIONS: return "a schedule's region count is outside 1..RD_MAX_REGIONS";
    case RD_ERR_THRESHOLDS: return "a schedule's thresholds are not strictly increasing";
    case RD_ERR_WEIGHT: return "the hybrid weight lies outside [0, 1]";
    case RD_ERR_UNKNOWN_LAW: return "unknown law id";
    case RD_ERR_NOT_INITIALISED: return "the instance was never initialised (or its init failed)";
    default: return "unknown status";
    }
}

/* ---- shared helpers (the Python _layout.py helpers) ------------------------------------ */

/* max(cmin, min(cmax, x)) as two selects; NaN maps to cmin (_layout.clip). */
static rd_real clip(rd_real x, rd_real cmin, rd_real cmax)
{
    rd_real y = x > cmin ? x : cmin;
    return y < cmax ? y : cmax;
}

/* clip(numerator/vr) if on else cmin (_layout.ratio_or_cmin); the division is skipped when
 * off, which Python computes and discards: the same value without the inf/NaN. */
static rd_real ratio_or_cmin(rd_real numerator, rd_real vr, int on, rd_real cmin, rd_real cmax)
{
    return on ? clip(numerator / vr, cmin, cmax) : cmin;
}

/* g[i] with i the number of thresholds below speed (borders belong to the lower region;
 * NaN gives g[0]); unused thresholds are +inf, so the count is the region index. */
static rd_real region_gain(rd_real speed, const rd_real *gain, const rd_real *threshold)
{
    int i = (speed > threshold[0]) + (speed > threshold[1]) + (speed > threshold[2])
          + (speed > threshold[3]) + (speed > threshold[4]) + (speed > threshold[5])
          + (speed > threshold[6]);
    return gain[i];
}

static int check_finite(rd_real x) { return isfinite(x) ? RD_OK : RD_ERR_NOT_FINITE; }

static int check_non_negative(rd_real x)
{
    if (!isfinite(x)) return RD_ERR_NOT_FINITE;
    return x < 0 ? RD_ERR_NEGATIVE : RD_OK;
}

static int check_positive(rd_real x)
{
    if (!isfinite(x)) return RD_ERR_NOT_FINITE;
    return x > 0 ? RD_OK : RD_ERR_NOT_POSITIVE;
}

static int check_limits(rd_real cmin, rd_real cmax)
{
    int s = check_non_negative(cmin);
    if (s == RD_OK) s = check_positive(cmax);
    if (s == RD_OK && cmin > cmax) s = RD_ERR_LIMITS;
    return s;
}

/* Validates `s` and writes scale*g[i] (padded with the last product) and the thresholds
 * (padded with +inf): the values the Python kernel multiplies and compares. */
static int pack_schedule(const rd_schedule *s, rd_real scale, rd_real *gain, rd_real *threshold)
{
    int i, status;
    if (s->n < 1 || s->n > RD_MAX_REGIONS) return RD_ERR_REGIONS;
    for (i = 0; i < s->n; ++i) {
        if ((status = check_positive(s->gain[i])) != RD_OK) return status;
    }
    for (i = 0; i < s->n - 1; ++i) {
        if ((status = check_positive(s->threshold_m_s[i])) != RD_OK) return status;
        if (i > 0 && !(s->threshold_m_s[i] > s->threshold_m_s[i - 1])) return RD_ERR_THRESHOLDS;
    }
    for (i = 0; i < RD_MAX_REGIONS; ++i) {
        gain[i] = s->gain[i < s->n ? i : s->n - 1] * scale;
    }
    for (i = 0; i < RD_MAX_REGIONS - 1; ++i) {
        threshold[i] = i < s->n - 1 ? s->threshold_m_s[i] : (rd_real)INFINITY;
    }
    return RD_OK;
}

/* (2 pi f)^2 as raildamp computes it: w = 2.0*pi*f in float64, then w*w. */
static rd_real selector_w2(rd_real f_hz)
{
    rd_real w = (rd_real)(2.0 * RD_PI * (double)f_hz);
    return w * w;
}

/* skyhook_terms + ratio_or_cmin */
static rd_real skyhook_gain(rd_real gain, rd_real vr, rd_real v_body, rd_real cmin, rd_real cmax)
{
    return ratio_or_cmin(gain * v_body, vr, (v_body * vr >= 0) & (vr != 0), cmin, cmax);
}

/* dv_terms + ratio_or_cmin */
static rd_real dv_gain(rd_real stiffness, rd_real d, rd_real vr, rd_real cmin, rd_real cmax)
{
    return ratio_or_cmin(-stiffness * d, vr, d * vr < 0, cmin, cmax);
}

#define RD_CHECK(expr) do { int s_ = (expr); if (s_ != RD_OK) return s_; } while (0)
/* init: an instance is not ready until its parameters have passed every check */
#define RD_CHECK_ARGS(inst, p) \
    do { if ((inst) == NULL || (p) == NULL) return RD_ERR_NULL; (inst)->ready = 0u; } while (0)
#define RD_CHECK_STEP(inst, m, c) \
    do { \
        if ((inst) == NULL || (m) == NULL || (c) == NULL) return RD_ERR_NULL; \
        if ((inst)->ready != RD_READY) return RD_ERR_NOT_INITIALISED; \
    } while (0)

/* ---- passive ------------------------------------------------------------------------------ */
int rd_passive_init(rd_passive *inst, const rd_passive_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_non_negative(p->cs));
    inst->cs = p->cs;
    inst->ready = RD_READY;
    rd_passive_reset(inst);
    return RD_OK;
}
void rd_passive_reset(rd_passive *inst)
{
    if (inst && inst->ready == RD_READY) inst->c_last = inst->cs;
}
int rd_passive_step(rd_passive *inst, const rd_measurement *m, rd_real *c_out)
{
    RD_CHECK_STEP(inst, m, c_out);
    *c_out = inst->c_last = inst->cs;
    return RD_OK;
}

/* ---- sh ----------------------------------------------------------------------------------- */
int rd_sh_init(rd_sh *inst, const rd_sh_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_non_negative(p->csky));
    inst->cmin = p->cmin; inst->cmax = p->cmax; inst->csky = p->csky;
    inst->ready = RD_READY;
    rd_sh_reset(inst);
    return RD_OK;
}
void rd_sh_reset(rd_sh *inst)
{
    if (inst && inst->ready == RD_READY) inst->c_last = inst->cmin;
}
int rd_sh_step(rd_sh *inst, const rd_measurement *m, rd_real *c_out)
{
    RD_CHECK_STEP(inst, m, c_out);
    *c_out = inst->c_last = skyhook_gain(inst->csky, m->relative_velocity, m->body_velocity,
                                         inst->cmin, inst->cmax);
    return RD_OK;
}

/* ---- dv ----------------------------------------------------------------------------------- */
int rd_dv_init(rd_dv *inst, const rd_dv_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_positive(p->ks));
    inst->cmin = p->cmin; inst->cmax = p->cmax; inst->ks = p->ks;
    inst->ready = RD_READY;
    rd_dv_reset(inst);
    return RD_OK;
}
void rd_dv_reset(rd_dv *inst)
{
    if (inst && inst->ready == RD_READY) inst->c_last = inst->cmin;
}
int rd_dv_step(rd_dv *inst, const rd_measurement *m, rd_real *c_out)
{
    RD_CHECK_STEP(inst, m, c_out);
    *c_out = inst->c_last = dv_gain(inst->ks, m->relative_displacement, m->relative_velocity,
                                    inst->cmin, inst->cmax);
    return RD_OK;
}

/* ---- sh-dv -------------------------------------------------------------------------------- */
int rd_sh_dv_init(rd_sh_dv *inst, const rd_sh_dv_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_non_negative(p->csky));
    RD_CHECK(check_positive(p->ks));
    RD_CHECK(check_positive(p->fc_hz));
    inst->cmin = p->cmin; inst->cmax = p->cmax; inst->csky = p->csky; inst->ks = p->ks;
    inst->w2 = selector_w2(p->fc_hz);
    inst->ready = RD_READY;
    rd_sh_dv_reset(inst);
    return RD_OK;
}
void rd_sh_dv_reset(rd_sh_dv *inst)
{
    if (inst && inst->ready == RD_READY) { inst->c_last = inst->cmin; inst->a_held = 0; inst->selected = 0; }
}
int rd_sh_dv_step(rd_sh_dv *inst, const rd_measurement *m, rd_real *c_out)
{
    rd_real d, vr, v, a, numerator;
    int sh, on;
    RD_CHECK_STEP(inst, m, c_out);
    d = m->relative_displacement; vr = m->relative_velocity;
    v = m->body_velocity; a = m->body_acceleration;
    /* FS = a^2 - w^2 v^2 < 0 -> SH (Python: a*a - w*w*v*v, left to right) */
    sh = a * a - inst->w2 * v * v < 0;
    /* pick the component's numerator and condition, divide once (mixed_sh_dv.py) */
    numerator = sh ? inst->csky * v : -inst->ks * d;
    on = sh ? ((v * vr >= 0) & (vr != 0)) : (d * vr < 0);
    inst->a_held = a;
    inst->selected = sh;
    *c_out = inst->c_last = ratio_or_cmin(numerator, vr, on, inst->cmin, inst->cmax);
    return RD_OK;
}

/* ---- new-sh ------------------------------------------------------------------------------- */
int rd_new_sh_init(rd_new_sh *inst, const rd_new_sh_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_non_negative(p->csky));
    RD_CHECK(pack_schedule(&p->alpha, p->csky, inst->gain, inst->threshold));
    inst->cmin = p->cmin; inst->cmax = p->cmax;
    inst->ready = RD_READY;
    rd_new_sh_reset(inst);
    return RD_OK;
}
void rd_new_sh_reset(rd_new_sh *inst)
{
    if (inst && inst->ready == RD_READY) inst->c_last = inst->cmin;
}
int rd_new_sh_step(rd_new_sh *inst, const rd_measurement *m, rd_real *c_out)
{
    rd_real v;
    RD_CHECK_STEP(inst, m, c_out);
    v = m->body_velocity;
    *c_out = inst->c_last = skyhook_gain(region_gain(fabs(v), inst->gain, inst->threshold),
                                         m->relative_velocity, v, inst->cmin, inst->cmax);
    return RD_OK;
}

/* ---- new-dv ------------------------------------------------------------------------------- */
int rd_new_dv_init(rd_new_dv *inst, const rd_new_dv_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_positive(p->ks));
    RD_CHECK(pack_schedule(&p->beta, p->ks, inst->gain, inst->threshold));
    inst->cmin = p->cmin; inst->cmax = p->cmax;
    inst->ready = RD_READY;
    rd_new_dv_reset(inst);
    return RD_OK;
}
void rd_new_dv_reset(rd_new_dv *inst)
{
    if (inst && inst->ready == RD_READY) inst->c_last = inst->cmin;
}
int rd_new_dv_step(rd_new_dv *inst, const rd_measurement *m, rd_real *c_out)
{
    RD_CHECK_STEP(inst, m, c_out);
    *c_out = inst->c_last = dv_gain(region_gain(fabs(m->body_velocity), inst->gain, inst->threshold),
                                    m->relative_displacement, m->relative_velocity,
                                    inst->cmin, inst->cmax);
    return RD_OK;
}

/* ---- new-sh-dv ---------------------------------------------------------------------------- */
int rd_new_sh_dv_init(rd_new_sh_dv *inst, const rd_new_sh_dv_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_non_negative(p->csky));
    RD_CHECK(check_positive(p->ks));
    RD_CHECK(check_positive(p->fcn_hz));
    RD_CHECK(pack_schedule(&p->alpha, p->csky, inst->gain_sh, inst->threshold_sh));
    RD_CHECK(pack_schedule(&p->beta, p->ks, inst->gain_dv, inst->threshold_dv));
    inst->cmin = p->cmin; inst->cmax = p->cmax;
    inst->w2 = selector_w2(p->fcn_hz);
    inst->ready = RD_READY;
    rd_new_sh_dv_reset(inst);
    return RD_OK;
}
void rd_new_sh_dv_reset(rd_new_sh_dv *inst)
{
    if (inst && inst->ready == RD_READY) { inst->c_last = inst->cmin; inst->a_held = 0; inst->selected = 0; }
}
int rd_new_sh_dv_step(rd_new_sh_dv *inst, const rd_measurement *m, rd_real *c_out)
{
    rd_real d, vr, v, a, speed, numerator;
    int sh, on;
    RD_CHECK_STEP(inst, m, c_out);
    d = m->relative_displacement; vr = m->relative_velocity;
    v = m->body_velocity; a = m->body_acceleration;
    sh = a * a - inst->w2 * v * v < 0;
    speed = fabs(v);
    numerator = sh ? region_gain(speed, inst->gain_sh, inst->threshold_sh) * v
                   : -region_gain(speed, inst->gain_dv, inst->threshold_dv) * d;
    on = sh ? ((v * vr >= 0) & (vr != 0)) : (d * vr < 0);
    inst->a_held = a;
    inst->selected = sh;
    *c_out = inst->c_last = ratio_or_cmin(numerator, vr, on, inst->cmin, inst->cmax);
    return RD_OK;
}

/* ---- gh ----------------------------------------------------------------------------------- */
int rd_gh_init(rd_gh *inst, const rd_gh_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_non_negative(p->cgnd));
    inst->cmin = p->cmin; inst->cmax = p->cmax; inst->cgnd = p->cgnd;
    inst->ready = RD_READY;
    rd_gh_reset(inst);
    return RD_OK;
}
void rd_gh_reset(rd_gh *inst)
{
    if (inst && inst->ready == RD_READY) inst->c_last = inst->cmin;
}
int rd_gh_step(rd_gh *inst, const rd_measurement *m, rd_real *c_out)
{
    rd_real vr, v_bogie;
    RD_CHECK_STEP(inst, m, c_out);
    vr = m->relative_velocity;
    v_bogie = m->body_velocity - vr;
    /* Python: clip(-cgnd*v_bogie/vr) if (-v_bogie*vr >= 0 and vr != 0) else cmin */
    *c_out = inst->c_last = ratio_or_cmin(-inst->cgnd * v_bogie, vr,
                                          (-v_bogie * vr >= 0) & (vr != 0), inst->cmin, inst->cmax);
    return RD_OK;
}

/* ---- sh-gh -------------------------------------------------------------------------------- */
int rd_sh_gh_init(rd_sh_gh *inst, const rd_sh_gh_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_non_negative(p->csky));
    RD_CHECK(check_finite(p->hybrid_weight));
    if (!(p->hybrid_weight >= 0 && p->hybrid_weight <= 1)) return RD_ERR_WEIGHT;
    inst->cmin = p->cmin; inst->cmax = p->cmax; inst->csky = p->csky; inst->w = p->hybrid_weight;
    inst->ready = RD_READY;
    rd_sh_gh_reset(inst);
    return RD_OK;
}
void rd_sh_gh_reset(rd_sh_gh *inst)
{
    if (inst && inst->ready == RD_READY) inst->c_last = inst->cmin;
}
int rd_sh_gh_step(rd_sh_gh *inst, const rd_measurement *m, rd_real *c_out)
{
    rd_real vr, v, v_bogie, sigma_sky, sigma_gnd, force, w;
    RD_CHECK_STEP(inst, m, c_out);
    vr = m->relative_velocity;
    v = m->body_velocity;
    v_bogie = v - vr;
    sigma_sky = v * vr >= 0 ? v : 0;
    sigma_gnd = -v_bogie * vr >= 0 ? -v_bogie : 0;
    w = inst->w;
    force = inst->csky * (w * sigma_sky + (1 - w) * sigma_gnd);
    *c_out = inst->c_last = ratio_or_cmin(force, vr, vr != 0, inst->cmin, inst->cmax);
    return RD_OK;
}

/* ---- add ---------------------------------------------------------------------------------- */
int rd_add_init(rd_add *inst, const rd_add_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    inst->cmin = p->cmin; inst->cmax = p->cmax;
    inst->ready = RD_READY;
    rd_add_reset(inst);
    return RD_OK;
}
void rd_add_reset(rd_add *inst)
{
    if (inst && inst->ready == RD_READY) inst->c_last = inst->cmin;
}
int rd_add_step(rd_add *inst, const rd_measurement *m, rd_real *c_out)
{
    RD_CHECK_STEP(inst, m, c_out);
    *c_out = inst->c_last = m->body_acceleration * m->relative_velocity > 0 ? inst->cmax : inst->cmin;
    return RD_OK;
}

/* ---- sh-add ------------------------------------------------------------------------------- */
int rd_sh_add_init(rd_sh_add *inst, const rd_sh_add_params *p)
{
    RD_CHECK_ARGS(inst, p);
    RD_CHECK(check_limits(p->cmin, p->cmax));
    RD_CHECK(check_positive(p->fsa_hz));
    inst->cmin = p->cmin; inst->cmax = p->cmax;
    inst->w2 = selector_w2(p->fsa_hz);
    inst->ready = RD_READY;
    rd_sh_add_reset(inst);
    return RD_OK;
}
void rd_sh_add_reset(rd_sh_add *inst)
{
    if (inst && inst->ready == RD_READY) { inst->c_last = inst->cmin; inst->a_held = 0; inst->selected = 0; }
}
int rd_sh_add_step(rd_sh_add *inst, const rd_measurement *m, rd_real *c_out)
{
    rd_real vr, v, a;
    int sh, on;
    RD_CHECK_STEP(inst, m, c_out);
    vr = m->relative_velocity; v = m->body_velocity; a = m->body_acceleration;
    sh = a * a - inst->w2 * v * v <= 0;  /* SH on-off where FS <= 0 (mixed_sh_add.py) */
    on = sh ? v * vr > 0 : a * vr > 0;
    inst->a_held = a;
    inst->selected = sh;
    *c_out = inst->c_last = on ? inst->cmax : inst->cmin;
    return RD_OK;
}

/* ---- any law by id ------------------------------------------------------------------------ */
static void unpack_schedule(const double *packed, int n_index, int gains_index,
                            int thresholds_index, rd_schedule *s)
{
    int i;
    double n = packed[n_index];
    /* a count that is not an integer in range is passed on as 0, which init rejects */
    s->n = (n >= 1 && n <= RD_MAX_REGIONS && n == (double)(int)n) ? (int)n : 0;
    for (i = 0; i < RD_MAX_REGIONS; ++i) s->gain[i] = (rd_real)packed[gains_index + i];
    for (i = 0; i < RD_MAX_REGIONS - 1; ++i)
        s->threshold_m_s[i] = (rd_real)packed[thresholds_index + i];
}

/* the law's own init from the packed vector (rd_controller_init sets `ready`) */
static int init_law(rd_controller *ctrl, int law_id, const double *packed)
{
    rd_real cmin = (rd_real)packed[RD_P_CMIN];
    rd_real cmax = (rd_real)packed[RD_P_CMAX];
    switch (law_id) {
    case RD_LAW_PASSIVE: {
        rd_passive_params p;
        p.cs = (rd_real)packed[RD_P_CS];
        return rd_passive_init(&ctrl->u.passive, &p);
    }
    case RD_LAW_SH: {
        rd_sh_params p;
        p.cmin = cmin; p.cmax = cmax; p.csky = (rd_real)packed[RD_P_CSKY];
        return rd_sh_init(&ctrl->u.sh, &p);
    }
    case RD_LAW_DV: {
        rd_dv_params p;
        p.cmin = cmin; p.cmax = cmax; p.ks = (rd_real)packed[RD_P_KS];
        return rd_dv_init(&ctrl->u.dv, &p);
    }
    case RD_LAW_SH_DV: {
        rd_sh_dv_params p;
        p.cmin = cmin; p.cmax = cmax; p.csky = (rd_real)packed[RD_P_CSKY];
        p.ks = (rd_real)packed[RD_P_KS]; p.fc_hz = (rd_real)packed[RD_P_SELECTOR_HZ];
        return rd_sh_dv_init(&ctrl->u.sh_dv, &p);
    }
    case RD_LAW_NEW_SH: {
        rd_new_sh_params p;
        p.cmin = cmin; p.cmax = cmax; p.csky = (rd_real)packed[RD_P_CSKY];
        unpack_schedule(packed, RD_P_N_ALPHA, RD_P_ALPHA, RD_P_ALPHA_THRESHOLDS_M_S, &p.alpha);
        return rd_new_sh_init(&ctrl->u.new_sh, &p);
    }
    case RD_LAW_NEW_DV: {
        rd_new_dv_params p;
        p.cmin = cmin; p.cmax = cmax; p.ks = (rd_real)packed[RD_P_KS];
        unpack_schedule(packed, RD_P_N_BETA, RD_P_BETA, RD_P_BETA_THRESHOLDS_M_S, &p.beta);
        return rd_new_dv_init(&ctrl->u.new_dv, &p);
    }
    case RD_LAW_NEW_SH_DV: {
        rd_new_sh_dv_params p;
        p.cmin = cmin; p.cmax = cmax; p.csky = (rd_real)packed[RD_P_CSKY];
        p.ks = (rd_real)packed[RD_P_KS]; p.fcn_hz = (rd_real)packed[RD_P_SELECTOR_HZ];
        unpack_schedule(packed, RD_P_N_ALPHA, RD_P_ALPHA, RD_P_ALPHA_THRESHOLDS_M_S, &p.alpha);
        unpack_schedule(packed, RD_P_N_BETA, RD_P_BETA, RD_P_BETA_THRESHOLDS_M_S, &p.beta);
        return rd_new_sh_dv_init(&ctrl->u.new_sh_dv, &p);
    }
    case RD_LAW_GH: {
        rd_gh_params p;
        p.cmin = cmin; p.cmax = cmax; p.cgnd = (rd_real)packed[RD_P_CGND];
        return rd_gh_init(&ctrl->u.gh, &p);
    }
    case RD_LAW_SH_GH: {
        rd_sh_gh_params p;
        p.cmin = cmin; p.cmax = cmax; p.csky = (rd_real)packed[RD_P_CSKY];
        p.hybrid_weight = (rd_real)packed[RD_P_HYBRID_WEIGHT];
        return rd_sh_gh_init(&ctrl->u.sh_gh, &p);
    }
    case RD_LAW_ADD: {
        rd_add_params p;
        p.cmin = cmin; p.cmax = cmax;
        return rd_add_init(&ctrl->u.add, &p);
    }
    case RD_LAW_SH_ADD: {
        rd_sh_add_params p;
        p.cmin = cmin; p.cmax = cmax; p.fsa_hz = (rd_real)packed[RD_P_SELECTOR_HZ];
        return rd_sh_add_init(&ctrl->u.sh_add, &p);
    }
    default:
        return RD_ERR_UNKNOWN_LAW;
    }
}

int rd_controller_init(rd_controller *ctrl, int law_id, const double *packed)
{
    int status;
    if (ctrl == NULL || packed == NULL) return RD_ERR_NULL;
    ctrl->ready = 0u;
    ctrl->law = law_id;
    status = init_law(ctrl, law_id, packed);
    if (status == RD_OK) ctrl->ready = RD_READY;
    return status;
}

void rd_controller_reset(rd_controller *ctrl)
{
    if (ctrl == NULL || ctrl->ready != RD_READY) return;
    switch (ctrl->law) {
    case RD_LAW_PASSIVE: rd_passive_reset(&ctrl->u.passive); break;
    case RD_LAW_SH: rd_sh_reset(&ctrl->u.sh); break;
    case RD_LAW_DV: rd_dv_reset(&ctrl->u.dv); break;
    case RD_LAW_SH_DV: rd_sh_dv_reset(&ctrl->u.sh_dv); break;
    case RD_LAW_NEW_SH: rd_new_sh_reset(&ctrl->u.new_sh); break;
    case RD_LAW_NEW_DV: rd_new_dv_reset(&ctrl->u.new_dv); break;
    case RD_LAW_NEW_SH_DV: rd_new_sh_dv_reset(&ctrl->u.new_sh_dv); break;
    case RD_LAW_GH: rd_gh_reset(&ctrl->u.gh); break;
    case RD_LAW_SH_GH: rd_sh_gh_reset(&ctrl->u.sh_gh); break;
    case RD_LAW_ADD: rd_add_reset(&ctrl->u.add); break;
    case RD_LAW_SH_ADD: rd_sh_add_reset(&ctrl->u.sh_add); break;
    default: break;
    }
}

int rd_controller_step(rd_controller *ctrl, const rd_measurement *m, rd_real *c_out)
{
    if (ctrl == NULL) return RD_ERR_NULL;
    if (ctrl->ready != RD_READY) return RD_ERR_NOT_INITIALISED;
    switch (ctrl->law) {
    case RD_LAW_PASSIVE: return rd_passive_step(&ctrl->u.passive, m, c_out);
    case RD_LAW_SH: return rd_sh_step(&ctrl->u.sh, m, c_out);
    case RD_LAW_DV: return rd_dv_step(&ctrl->u.dv, m, c_out);
    case RD_LAW_SH_DV: return rd_sh_dv_step(&ctrl->u.sh_dv, m, c_out);
    case RD_LAW_NEW_SH: return rd_new_sh_step(&ctrl->u.new_sh, m, c_out);
    case RD_LAW_NEW_DV: return rd_new_dv_step(&ctrl->u.new_dv, m, c_out);
    case RD_LAW_NEW_SH_DV: return rd_new_sh_dv_step(&ctrl->u.new_sh_dv, m, c_out);
    case RD_LAW_GH: return rd_gh_step(&ctrl->u.gh, m, c_out);
    case RD_LAW_SH_GH: return rd_sh_gh_step(&ctrl->u.sh_gh, m, c_out);
    case RD_LAW_ADD: return rd_add_step(&ctrl->u.add, m, c_out);
    case RD_LAW_SH_ADD: return rd_sh_add_step(&ctrl->u.sh_add, m, c_out);
    default: return RD_ERR_UNKNOWN_LAW;
    }
}

int rd_controller_selected(const rd_controller *ctrl)
{
    if (ctrl == NULL || ctrl->ready != RD_READY) return -1;
    switch (ctrl->law) {
    case RD_LAW_SH_DV: return ctrl->u.sh_dv.selected;
    case RD_LAW_NEW_SH_DV: return ctrl->u.new_sh_dv.selected;
    case RD_LAW_SH_ADD: return ctrl->u.sh_add.selected;
    default: return -1;
    }
}

int rd_controller_size(void) { return (int)sizeof(rd_controller); }
int rd_real_size(void) { return (int)sizeof(rd_real); }
