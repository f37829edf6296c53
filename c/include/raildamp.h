/*
 * raildamp.h - the control laws of raildamp as a portable C99 library.
 *
 * Every built-in law of the Python package raildamp (src/raildamp/control/) as an instance
 * struct with the init / reset / step pattern of CMSIS-DSP (for example
 * arm_biquad_cascade_df2T_init_f64):
 *
 *     rd_sh inst;
 *     rd_sh_params p = {3333.0, 50000.0, 50000.0};    (cmin, cmax, csky)
 *     if (rd_sh_init(&inst, &p) != RD_OK) { ... }
 *     rd_sh_step(&inst, &m, &c);                       (every controller period)
 *
 * No dynamic memory, no globals: an instance holds everything a law needs. The arithmetic
 * is the Python laws' own, in the same order, so that the float64 build reproduces them to
 * 1e-12 (c/vectors/ holds the shared test vectors, `make -C c test` checks them).
 *
 * Precision: rd_real is double, or float when compiled with -DRD_FLOAT32.
 * Build with -ffp-contract=off (gcc's default under -std=c99, not under -std=gnu99): a
 * product fused into an FMA rounds differently from the Python law, and the mixed laws'
 * selector border vectors then fail (seen with -O3 -march=native -ffp-contract=fast).
 *
 * Units (SI throughout):
 *   relative displacement d = y1 - y2 [m]  (carbody minus bogie, lateral)
 *   relative velocity    vr = y1' - y2' [m/s]
 *   body velocity        y1' [m/s]
 *   body acceleration    y1'' [m/s^2]
 *   damping coefficients cmin, cmax, cs, csky, cgnd, output c [N s/m]
 *   stiffness            ks [N/m]
 *   velocity thresholds  [m/s]; selector frequencies [Hz]
 *
 * Common definitions:
 *   clip(x) = max(cmin, min(cmax, x)), computed as y = (x > cmin ? x : cmin);
 *             c = (y < cmax ? y : cmax), so a NaN x gives cmin.
 *   A ratio law whose condition holds at vr = 0 still gives cmin (no division by zero).
 *   Region schedules: n regions (1..RD_MAX_REGIONS) with gains g[0..n-1] and strictly
 *   increasing thresholds T[0..n-2] > 0; the speed |y1'| picks g[i] with i the number of
 *   thresholds below it: |y1'| <= T[0] -> g[0], T[0] < |y1'| <= T[1] -> g[1], ...
 *   (a border belongs to the lower region; a NaN speed gives g[0]).
 *
 * Mixed laws (sh-dv, new-sh-dv, sh-add) select a component by the sign of the frequency
 * selector FS = y1''^2 - w^2 y1'^2, w = 2 pi f_sel. raildamp's `sampled` evaluation feeds
 * them the carbody acceleration held from the end of the previous simulation step, i.e.
 * the acceleration measured at the sampling instant; on a controller, pass the measured
 * acceleration. The instance keeps the selector state of its last step: the acceleration
 * it used (a_held) and the component it chose (selected: 1 = the first component, SH).
 *
 * Sources: Shiao & Huynh (2024), Appl. Sci. 14(24) 11680 (SH Eq. 4, DV Eq. 5, mixed SH-DV
 * Eq. 6, new SH Eq. 7-8, new DV Eq. 9-10, new mixed SH-DV Eq. 11, passive Table 1);
 * Karnopp, Crosby & Harwood (1974), J. Eng. Ind. 96(2) 619-626 (skyhook); Valasek, Novak,
 * Sika & Vaculin (1997), Veh. Syst. Dyn. 27 289-303 (groundhook); Goncalves & Ahmadian
 * (2003), Shock and Vibration 10(1) 59-69 (hybrid SH-GH); Savaresi, Silani & Bittanti
 * (2005), J. Dyn. Syst. Meas. Control 127(2) 218-229 (ADD); Savaresi & Spelta (2007),
 * J. Dyn. Syst. Meas. Control 129(4) 382-392 (mixed SH-ADD).
 */
#ifndef RAILDAMP_H
#define RAILDAMP_H

#ifdef __cplusplus
extern "C" {
#endif

#ifdef RD_FLOAT32
typedef float rd_real;
#else
typedef double rd_real;
#endif

/** Largest number of velocity regions of a schedule (new SH alpha, new DV beta). */
#define RD_MAX_REGIONS 8

/** The `ready` member of an instance after a successful init (0 before it, or after a
 *  failed one). A step or reset of an instance that is not ready does nothing and the
 *  step returns RD_ERR_NOT_INITIALISED: a stack instance that was never initialised is
 *  caught unless its garbage happens to hold this value. */
#define RD_READY 0x52444459u

/** Status codes of init and step. */
typedef enum {
    RD_OK = 0,                /**< success */
    RD_ERR_NULL = 1,          /**< a pointer argument is NULL */
    RD_ERR_NOT_FINITE = 2,    /**< a parameter is NaN or infinite */
    RD_ERR_NEGATIVE = 3,      /**< a parameter that must be >= 0 is negative
                                   (cmin, cs, csky, cgnd) */
    RD_ERR_NOT_POSITIVE = 4,  /**< a parameter that must be > 0 is not (cmax, ks,
                                   selector frequency, a schedule gain or threshold) */
    RD_ERR_LIMITS = 5,        /**< cmin > cmax */
    RD_ERR_REGIONS = 6,       /**< a schedule's region count is not in 1..RD_MAX_REGIONS */
    RD_ERR_THRESHOLDS = 7,    /**< a schedule's thresholds are not strictly increasing */
    RD_ERR_WEIGHT = 8,        /**< the hybrid weight is outside [0, 1] */
    RD_ERR_UNKNOWN_LAW = 9,   /**< rd_controller_init: no law with this id */
    RD_ERR_NOT_INITIALISED = 10 /**< step on an instance whose init never succeeded */
} rd_status;

/** Short text of a status code (a static string; never NULL). */
const char *rd_status_text(int status);

/** What the controller measures at a sampling instant (SI units, see above). */
typedef struct {
    rd_real relative_displacement;  /**< d = y1 - y2 [m] */
    rd_real relative_velocity;      /**< vr = y1' - y2' [m/s] */
    rd_real body_velocity;          /**< y1' [m/s] */
    rd_real body_acceleration;      /**< y1'' [m/s^2] (read by add, sh-add, sh-dv, new-sh-dv) */
} rd_measurement;

/** A velocity-region schedule: n gains [-] and n - 1 thresholds [m/s]. */
typedef struct {
    int n;                                      /**< number of regions, 1..RD_MAX_REGIONS */
    rd_real gain[RD_MAX_REGIONS];               /**< g[0..n-1] > 0 */
    rd_real threshold_m_s[RD_MAX_REGIONS - 1];  /**< T[0..n-2] > 0, strictly increasing */
} rd_schedule;

/* ---- passive (law id 0): c = cs. Shiao & Huynh (2024) Table 1. Not limited to
 *      [cmin, cmax] (the passive damper is not the MR damper). ---------------------------- */
typedef struct { rd_real cs; } rd_passive_params;  /**< cs >= 0 [N s/m] */
typedef struct { rd_real cs; rd_real c_last; unsigned ready; } rd_passive;
int rd_passive_init(rd_passive *inst, const rd_passive_params *p);
void rd_passive_reset(rd_passive *inst);
int rd_passive_step(rd_passive *inst, const rd_measurement *m, rd_real *c_out);

/* ---- sh (id 1), skyhook: c = clip(csky y1'/vr) if y1' vr >= 0 and vr != 0, else cmin.
 *      Karnopp et al. (1974); Shiao & Huynh (2024) Eq. 4. ------------------------------- */
typedef struct { rd_real cmin, cmax, csky; } rd_sh_params;  /**< csky >= 0 */
typedef struct { rd_real cmin, cmax, csky; rd_real c_last; unsigned ready; } rd_sh;
int rd_sh_init(rd_sh *inst, const rd_sh_params *p);
void rd_sh_reset(rd_sh *inst);
int rd_sh_step(rd_sh *inst, const rd_measurement *m, rd_real *c_out);

/* ---- dv (id 2), displacement-velocity: c = clip(-ks d/vr) if d vr < 0, else cmin.
 *      Shiao & Huynh (2024) Eq. 5. --------------------------------------------------------- */
typedef struct { rd_real cmin, cmax, ks; } rd_dv_params;  /**< ks > 0 [N/m] */
typedef struct { rd_real cmin, cmax, ks; rd_real c_last; unsigned ready; } rd_dv;
int rd_dv_init(rd_dv *inst, const rd_dv_params *p);
void rd_dv_reset(rd_dv *inst);
int rd_dv_step(rd_dv *inst, const rd_measurement *m, rd_real *c_out);

/* ---- sh-dv (id 3), mixed SH-DV: FS = y1''^2 - wc^2 y1'^2, wc = 2 pi fc; FS < 0 -> SH,
 *      else DV. Shiao & Huynh (2024) Eq. 6. ----------------------------------------------- */
typedef struct { rd_real cmin, cmax, csky, ks, fc_hz; } rd_sh_dv_params;  /**< fc_hz > 0 */
typedef struct {
    rd_real cmin, cmax, csky, ks, w2;  /* w2 = (2 pi fc)^2 [rad^2/s^2] */
    rd_real c_last, a_held;            /* selector state: the last step's output and y1'' */
    int selected;                      /* 1: the last step used SH, 0: DV */
    unsigned ready;                          /* RD_READY after a successful init */
} rd_sh_dv;
int rd_sh_dv_init(rd_sh_dv *inst, const rd_sh_dv_params *p);
void rd_sh_dv_reset(rd_sh_dv *inst);
int rd_sh_dv_step(rd_sh_dv *inst, const rd_measurement *m, rd_real *c_out);

/* ---- new-sh (id 4), new skyhook: c = clip(alpha(|y1'|) csky y1'/vr) if y1' vr >= 0 and
 *      vr != 0, else cmin. Shiao & Huynh (2024) Eq. 7-8. ---------------------------------- */
typedef struct { rd_real cmin, cmax, csky; rd_schedule alpha; } rd_new_sh_params;
typedef struct {
    rd_real cmin, cmax;
    rd_real gain[RD_MAX_REGIONS];           /* alpha[i] csky, padded with the last one */
    rd_real threshold[RD_MAX_REGIONS - 1];  /* padded with +inf */
    rd_real c_last;
    unsigned ready;                          /* RD_READY after a successful init */
} rd_new_sh;
int rd_new_sh_init(rd_new_sh *inst, const rd_new_sh_params *p);
void rd_new_sh_reset(rd_new_sh *inst);
int rd_new_sh_step(rd_new_sh *inst, const rd_measurement *m, rd_real *c_out);

/* ---- new-dv (id 5), new displacement-velocity: c = clip(-beta(|y1'|) ks d/vr) if d vr < 0,
 *      else cmin. Shiao & Huynh (2024) Eq. 9-10. --------------------------------------- */
typedef struct { rd_real cmin, cmax, ks; rd_schedule beta; } rd_new_dv_params;
typedef struct {
    rd_real cmin, cmax;
    rd_real gain[RD_MAX_REGIONS];           /* beta[i] ks, padded with the last one */
    rd_real threshold[RD_MAX_REGIONS - 1];  /* padded with +inf */
    rd_real c_last;
    unsigned ready;                          /* RD_READY after a successful init */
} rd_new_dv;
int rd_new_dv_init(rd_new_dv *inst, const rd_new_dv_params *p);
void rd_new_dv_reset(rd_new_dv *inst);
int rd_new_dv_step(rd_new_dv *inst, const rd_measurement *m, rd_real *c_out);

/* ---- new-sh-dv (id 6), new mixed SH-DV: FSn = y1''^2 - wcn^2 y1'^2, wcn = 2 pi fcn;
 *      FSn < 0 -> new SH, else new DV. Shiao & Huynh (2024) Eq. 11. --------------------- */
typedef struct {
    rd_real cmin, cmax, csky, ks;
    rd_schedule alpha, beta;
    rd_real fcn_hz;  /**< > 0 */
} rd_new_sh_dv_params;
typedef struct {
    rd_real cmin, cmax, w2;                  /* w2 = (2 pi fcn)^2 */
    rd_real gain_sh[RD_MAX_REGIONS], threshold_sh[RD_MAX_REGIONS - 1];
    rd_real gain_dv[RD_MAX_REGIONS], threshold_dv[RD_MAX_REGIONS - 1];
    rd_real c_last, a_held;                  /* selector state */
    int selected;                            /* 1: new SH, 0: new DV */
    unsigned ready;                          /* RD_READY after a successful init */
} rd_new_sh_dv;
int rd_new_sh_dv_init(rd_new_sh_dv *inst, const rd_new_sh_dv_params *p);
void rd_new_sh_dv_reset(rd_new_sh_dv *inst);
int rd_new_sh_dv_step(rd_new_sh_dv *inst, const rd_measurement *m, rd_real *c_out);

/* ---- gh (id 7), groundhook: with y2' = y1' - vr, c = clip(-cgnd y2'/vr) if -y2' vr >= 0
 *      and vr != 0, else cmin. Valasek et al. (1997). ------------------------------------ */
typedef struct { rd_real cmin, cmax, cgnd; } rd_gh_params;  /**< cgnd >= 0 */
typedef struct { rd_real cmin, cmax, cgnd; rd_real c_last; unsigned ready; } rd_gh;
int rd_gh_init(rd_gh *inst, const rd_gh_params *p);
void rd_gh_reset(rd_gh *inst);
int rd_gh_step(rd_gh *inst, const rd_measurement *m, rd_real *c_out);

/* ---- sh-gh (id 8), hybrid skyhook-groundhook: s_sky = y1' if y1' vr >= 0 else 0,
 *      s_gnd = -y2' if -y2' vr >= 0 else 0, F = csky (w s_sky + (1 - w) s_gnd),
 *      c = clip(F/vr), vr = 0 gives cmin. Goncalves & Ahmadian (2003). --------------------- */
typedef struct { rd_real cmin, cmax, csky, hybrid_weight; } rd_sh_gh_params;  /**< w in [0,1] */
typedef struct { rd_real cmin, cmax, csky, w; rd_real c_last; unsigned ready; } rd_sh_gh;
int rd_sh_gh_init(rd_sh_gh *inst, const rd_sh_gh_params *p);
void rd_sh_gh_reset(rd_sh_gh *inst);
int rd_sh_gh_step(rd_sh_gh *inst, const rd_measurement *m, rd_real *c_out);

/* ---- add (id 9), acceleration-driven damping: c = cmax if y1'' vr > 0, else cmin.
 *      Savaresi, Silani & Bittanti (2005). ------------------------------------------------ */
typedef struct { rd_real cmin, cmax; } rd_add_params;
typedef struct { rd_real cmin, cmax; rd_real c_last; unsigned ready; } rd_add;
int rd_add_init(rd_add *inst, const rd_add_params *p);
void rd_add_reset(rd_add *inst);
int rd_add_step(rd_add *inst, const rd_measurement *m, rd_real *c_out);

/* ---- sh-add (id 10), mixed SH-ADD: FS = y1''^2 - w^2 y1'^2, w = 2 pi fsa; c = cmax if
 *      [FS <= 0 and y1' vr > 0] or [FS > 0 and y1'' vr > 0], else cmin.
 *      Savaresi & Spelta (2007). -------------------------------------------------------- */
typedef struct { rd_real cmin, cmax, fsa_hz; } rd_sh_add_params;  /**< fsa_hz > 0 */
typedef struct {
    rd_real cmin, cmax, w2;   /* w2 = (2 pi fsa)^2 */
    rd_real c_last, a_held;   /* selector state */
    int selected;             /* 1: SH on-off, 0: ADD on-off */
    unsigned ready;                          /* RD_READY after a successful init */
} rd_sh_add;
int rd_sh_add_init(rd_sh_add *inst, const rd_sh_add_params *p);
void rd_sh_add_reset(rd_sh_add *inst);
int rd_sh_add_step(rd_sh_add *inst, const rd_measurement *m, rd_real *c_out);

/* ---- Any law by id, from a flat parameter vector ------------------------------------
 * For bindings (Python ctypes, the FMU): one struct holding any law, initialised from the
 * vector raildamp packs for its kernels (src/raildamp/control/_layout.py, RD_N_PACKED
 * doubles), except that slot RD_P_SELECTOR_HZ holds the selector frequency in Hz (raildamp
 * packs 2 pi f there). Region counts are read from slots RD_P_N_ALPHA and RD_P_N_BETA. */
/* ---- generated by `make c-header` from src/raildamp/control: do not edit ---- */
/** Slots of the flat parameter vector (raildamp's control/_layout.py). */
enum {
    RD_P_CMIN = 0, RD_P_CMAX = 1, RD_P_KS = 2, RD_P_CS = 3, RD_P_CSKY = 4,
    RD_P_SELECTOR_HZ = 5, RD_P_N_ALPHA = 6, RD_P_ALPHA = 7,
    RD_P_ALPHA_THRESHOLDS_M_S = 15, RD_P_N_BETA = 22, RD_P_BETA = 23,
    RD_P_BETA_THRESHOLDS_M_S = 31, RD_P_CGND = 38, RD_P_HYBRID_WEIGHT = 39,
    RD_N_PACKED = 40
};

/** Law ids (raildamp's ControlLaw.law_id). */
enum {
    RD_LAW_PASSIVE = 0, RD_LAW_SH = 1, RD_LAW_DV = 2, RD_LAW_SH_DV = 3,
    RD_LAW_NEW_SH = 4, RD_LAW_NEW_DV = 5, RD_LAW_NEW_SH_DV = 6, RD_LAW_GH = 7,
    RD_LAW_SH_GH = 8, RD_LAW_ADD = 9, RD_LAW_SH_ADD = 10, RD_N_LAWS = 11
};
/* ---- end of the generated block ---- */

typedef struct {
    int law;
    unsigned ready;  /* RD_READY after a successful rd_controller_init */
    union {
        rd_passive passive; rd_sh sh; rd_dv dv; rd_sh_dv sh_dv; rd_new_sh new_sh;
        rd_new_dv new_dv; rd_new_sh_dv new_sh_dv; rd_gh gh; rd_sh_gh sh_gh; rd_add add;
        rd_sh_add sh_add;
    } u;
} rd_controller;

/** Initialise `ctrl` as law `law_id` from `packed` (RD_N_PACKED values, layout above).
 *  Returns RD_OK, RD_ERR_UNKNOWN_LAW, or the law's own init status. */
int rd_controller_init(rd_controller *ctrl, int law_id, const double *packed);
void rd_controller_reset(rd_controller *ctrl);
int rd_controller_step(rd_controller *ctrl, const rd_measurement *m, rd_real *c_out);
/** The selector state of a mixed law's last step: 1 first component (SH), 0 second,
 *  -1 for a law without a selector (or a NULL ctrl). */
int rd_controller_selected(const rd_controller *ctrl);
/** Size of rd_controller in bytes, and of rd_real (for bindings that allocate it). */
int rd_controller_size(void);
int rd_real_size(void);

#ifdef __cplusplus
}
#endif

#endif /* RAILDAMP_H */
