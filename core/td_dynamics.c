/* td_dynamics_run: Eq. (7) integrated from an initial state into a
 * td_record (samples, Poincare points, crossings, mode times), with
 * tribodyn's DP45 (td_stepper.c, the default) or SUNDIALS ARKODE (the
 * reference); both write the record through the same recorder. */
#include "td_dynamics.h"

#include <arkode/arkode_erkstep.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

double td_backlash(double x)
{
    if (x > 1.0)
        return x - 1.0;
    if (x < -1.0)
        return x + 1.0;
    return 0.0;
}

int td_contact_mode(double x, double v)
{
    if (x > 1.0 || (x == 1.0 && v > 0.0))
        return 1;
    if (x < -1.0 || (x == -1.0 && v < 0.0))
        return -1;
    return 0;
}

/* cos and sin of a phase in degrees; exact at the multiples of 90 */
static void cos_sin_deg(double deg, double *c, double *sn)
{
    double q = deg / 90.0;
    if (q == floor(q)) {
        static const double cq[4] = {1.0, 0.0, -1.0, 0.0}, sq[4] = {0.0, 1.0, 0.0, -1.0};
        int i = (int)(((long)q % 4 + 4) % 4);
        *c = cq[i];
        *sn = sq[i];
        return;
    }
    *c = cos(deg * M_PI / 180.0);
    *sn = sin(deg * M_PI / 180.0);
}

int td_forcing_coefficients(const td_scaling *sc, double *a_sin, double *a_cos, double *c, double *s)
{
    const double w2 = sc->omega_e * sc->omega_e;
    *a_sin = sc->f_e * w2;
    *a_cos = sc->f_a;
    int n = sc->ste_count < TD_OSC_MAX_HARMONICS ? sc->ste_count : TD_OSC_MAX_HARMONICS;
    for (int r = 1; r <= n; r++) {
        /* F_r (r w)^2 cos(r theta + phi) = F_r (r w)^2 (cos phi cos(r theta) - sin phi sin(r theta)) */
        double cp, sp, amp = sc->ste_f[r - 1] * (double)(r * r) * w2;
        cos_sin_deg(sc->ste_phase_deg[r - 1], &cp, &sp);
        if (r == 1) {
            *a_cos += amp * cp;
            *a_sin -= amp * sp;
        } else {
            c[r - 2] = amp * cp;
            s[r - 2] = -amp * sp;
        }
    }
    return n > 1 ? n - 1 : 0;
}

void td_run_opts_default(td_run_opts *o, const td_params *p)
{
    memset(o, 0, sizeof *o);
    o->rtol = p->rtol;
    o->atol = p->atol;
    o->periods = p->periods;
    o->samples_per_period = p->samples_per_period;
    o->integrator = p->integrator;
}

void td_record_free(td_record *rec)
{
    free(rec->t);
    free(rec->mode);
    free(rec->px);
    free(rec->crossings);
    free(rec->mode_time);
    free(rec->x_max);
    rec->x_max = rec->x_min = NULL;
    rec->crossings = NULL;
    rec->mode_time = NULL;
    rec->t = rec->x = rec->v = rec->a = rec->k = rec->px = rec->pv = NULL;
    rec->mode = NULL;
    rec->samples = rec->poincare = 0;
}

typedef struct {
    const td_cycle *cy;
    const td_scaling *sc;
    int zone;
    int mode;              /* +1 tooth contact, 0 free, -1 back contact */
    double t_zone, tau_zone; /* phase is tau_zone + (t - t_zone) / T within the zone */
    double inv_T, w, amp_sin, amp_cos;
    int harmonics;         /* of td_forcing_coefficients */
    double harm_cos[TD_OSC_MAX_HARMONICS], harm_sin[TD_OSC_MAX_HARMONICS];
    double t_last_step, h_min, h_max;
    td_record *rec;        /* the extremes of x go here (td_record.x_max, x_min) */
    double t0;
    long steps;
    long crossings[2];     /* of x = 1 and x = -1 since the last Poincare instant */
    double mode_acc[3];    /* time in free flight, contact, back contact since the last Poincare instant */
    double t_mark;         /* up to here the time is in mode_acc */
    char arkode_msg[256];
} rhs_ctx;

/* Adds the time since the last mark to the current mode (index mode + 1 of
 * free, contact, back: 0 -> 0, 1 -> 1, -1 -> 2). */
static void account_mode(double *acc, double *mark, int mode, double t)
{
    acc[mode == 0 ? 0 : (mode > 0 ? 1 : 2)] += t - *mark;
    *mark = t;
}

static inline double stiffness_force(int mode, double x)
{
    return mode > 0 ? x - 1.0 : (mode < 0 ? x + 1.0 : 0.0);
}

static inline double acceleration(const rhs_ctx *c, double t, double x, double v, double *k_out)
{
    double tau = c->tau_zone + (t - c->t_zone) * c->inv_T;
    double k, cc;
    td_cycle_eval(c->cy, c->zone, tau, &k, &cc);
    if (k_out)
        *k_out = k;
    double wt = c->w * t;
    double forcing = c->sc->f_m + c->amp_sin * sin(wt);
    if (c->amp_cos != 0.0)
        forcing += c->amp_cos * cos(wt);
    if (c->harmonics > 0)
        forcing = td_forcing_add_harmonics(forcing, c->harmonics, c->harm_cos, c->harm_sin, cos(wt), sin(wt));
    return forcing - cc * v - k * stiffness_force(c->mode, x);
}

/* x at time t as a candidate extreme of its mesh period (td_record.x_max, x_min) */
static inline void note_extreme(td_record *rec, double t0, double inv_T, double t, double x)
{
    long k = (long)((t - t0) * inv_T);
    int periods = rec->poincare - 1;
    if (k < 0)
        k = 0;
    if (k >= periods)
        k = periods - 1;
    if (x > rec->x_max[k])
        rec->x_max[k] = x;
    if (x < rec->x_min[k])
        rec->x_min[k] = x;
}

static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    const rhs_ctx *c = user;
    const double *Y = N_VGetArrayPointer(y);
    double *D = N_VGetArrayPointer(ydot);
    D[0] = Y[1];
    D[1] = acceleration(c, t, Y[0], Y[1], NULL);
    return 0;
}

static int contact_roots(sunrealtype t, N_Vector y, sunrealtype *g, void *user)
{
    (void)t;
    (void)user;
    const double *Y = N_VGetArrayPointer(y);
    g[0] = Y[0] - 1.0;
    g[1] = Y[0] + 1.0;
    g[2] = Y[1]; /* the turning points of x: its exact extremes */
    return 0;
}

static int after_step(sunrealtype t, N_Vector y, void *user)
{
    rhs_ctx *c = user;
    note_extreme(c->rec, c->t0, c->inv_T, t, N_VGetArrayPointer(y)[0]);
    double h = t - c->t_last_step;
    c->steps++;
    if (h > 0.0) {
        if (h < c->h_min)
            c->h_min = h;
        if (h > c->h_max)
            c->h_max = h;
    }
    c->t_last_step = t;
    return 0;
}

static void on_arkode_error(int code, const char *module, const char *function, char *msg, void *user)
{
    rhs_ctx *c = user;
    snprintf(c->arkode_msg, sizeof c->arkode_msg, "%s %s (%d): %s", module, function, code, msg);
}


typedef struct {
    void *mem;
    N_Vector y;
    rhs_ctx *ctx;
    td_error *err;
} integrator;

/* Restarts at time t with the current state: after a mode or zone change
 * the old step history belongs to a different right-hand side. */
static td_status restart(integrator *in, double t)
{
    /* keep the step the controller would take next (the last step may
     * have been cut short to land on the stop time) */
    double h_next = 0.0;
    ERKStepGetCurrentStep(in->mem, &h_next);
    if (h_next > 0.0)
        ERKStepSetInitStep(in->mem, h_next);
    in->ctx->t_last_step = t;
    if (ERKStepReset(in->mem, t, in->y) != ARK_SUCCESS)
        return td_fail(in->err, TD_ERR_SOLVER, "ARKODE could not restart at t = %g: %s", t,
                       in->ctx->arkode_msg);
    return TD_OK;
}

/* Integrates to `target`, handling contact events on the way. With a stop
 * time the integrator lands on it exactly (zone changes); otherwise it steps
 * past and returns the dense output at target (samples). */
static td_status advance(integrator *in, double target, double t_stop, td_run_stats *stats, double *t_now)
{
    for (;;) {
        ERKStepSetStopTime(in->mem, t_stop);
        double tret = *t_now;
        int flag = ERKStepEvolve(in->mem, target, in->y, &tret, ARK_NORMAL);
        if (flag < 0)
            return td_fail(in->err, TD_ERR_SOLVER,
                           "the integrator failed at t = %.6g (flag %s): %s", tret,
                           ERKStepGetReturnFlagName(flag), in->ctx->arkode_msg);
        *t_now = tret;
        if (flag == ARK_ROOT_RETURN) {
            int found[3] = {0, 0, 0};
            ERKStepGetRootInfo(in->mem, found);
            if (found[2])
                note_extreme(in->ctx->rec, in->ctx->t0, in->ctx->inv_T, tret, N_VGetArrayPointer(in->y)[0]);
            if (!found[0] && !found[1]) {
                /* a turning point only: the step sequence goes on, no restart */
                if (tret >= target)
                    return TD_OK;
                continue;
            }
            int mode = in->ctx->mode;
            account_mode(in->ctx->mode_acc, &in->ctx->t_mark, mode, tret);
            if (found[0] > 0)
                mode = 1;
            else if (found[0] < 0)
                mode = 0;
            if (found[1] > 0)
                mode = 0;
            else if (found[1] < 0)
                mode = -1;
            in->ctx->mode = mode;
            stats->contact_events++;
            if (found[0])
                in->ctx->crossings[0]++;
            if (found[1])
                in->ctx->crossings[1]++;
            td_status st = restart(in, tret);
            if (st != TD_OK)
                return st;
            if (tret >= target)
                return TD_OK;
            continue;
        }
        /* a grazing double crossing inside one step is invisible to root
         * finding; if the state ended on the wrong side, correct the mode */
        const double *Y = N_VGetArrayPointer(in->y);
        int expect = td_contact_mode(Y[0], Y[1]);
        if ((in->ctx->mode == 0 && fabs(Y[0]) > 1.0 + 1e-7) ||
            (in->ctx->mode == 1 && Y[0] < 1.0 - 1e-7) || (in->ctx->mode == -1 && Y[0] > -1.0 + 1e-7)) {
            account_mode(in->ctx->mode_acc, &in->ctx->t_mark, in->ctx->mode, tret);
            in->ctx->mode = expect;
            stats->contact_events++;
            td_status st = restart(in, tret);
            if (st != TD_OK)
                return st;
        }
        return TD_OK;
    }
}



double td_record_bytes(double periods, double samples_per_period)
{
    double samples = samples_per_period > 0 ? periods * samples_per_period + 1.0 : 0.0;
    return samples * (5.0 * sizeof(double) + 1.0) +
           periods * (2.0 * sizeof(double) + 2.0 * sizeof(int) + 5.0 * sizeof(double)) + 2.0 * sizeof(double);
}

td_status td_dynamics_check_memory(long periods, int samples_per_period, const char *periods_name,
                                   const char *samples_name, td_error *err)
{
    double bytes = td_record_bytes((double)periods, samples_per_period);
    if (bytes <= TD_RECORD_MAX_BYTES)
        return TD_OK;
    double samples = samples_per_period > 0 ? (double)periods * samples_per_period + 1.0 : 0.0;
    /* the largest number of periods that fits at this sampling */
    double fit = floor(TD_RECORD_MAX_BYTES / td_record_bytes(1.0, samples_per_period));
    td_fail(err, TD_ERR_INVALID,
            "%ld mesh periods with %d samples per period are %.4g samples, %.3g GB of records, more than the "
            "limit of %.3g GB: integrate fewer periods (%s; at most %.0f at this sampling) or take fewer "
            "samples per period (%s)",
            periods, samples_per_period, samples, bytes / 1e9, TD_RECORD_MAX_BYTES / 1e9, periods_name, fit,
            samples_name);
    /* the one further above its default (200 periods, 64 samples) is the likelier mistake */
    td_error_blame(err, (double)periods / 200.0 >= samples_per_period / 64.0 ? "solver.periods"
                                                                               : "solver.samples_per_period");
    return TD_ERR_INVALID;
}

static td_status alloc_record(td_record *rec, const td_run_opts *opts, double T, td_error *err)
{
    const int spp = opts->samples_per_period;
    rec->period_T = T;
    rec->poincare = opts->periods + 1;
    rec->px = malloc((size_t)rec->poincare * 2 * sizeof *rec->px);
    rec->crossings = calloc((size_t)opts->periods * 2, sizeof *rec->crossings);
    rec->mode_time = calloc((size_t)opts->periods * 3, sizeof *rec->mode_time);
    rec->x_max = malloc((size_t)opts->periods * 2 * sizeof *rec->x_max);
    /* check_opts kept the record below TD_RECORD_MAX_BYTES: the count fits an int */
    const long samples = spp > 0 ? (long)opts->periods * spp + 1 : 0;
    if (spp > 0) {
        rec->samples = (int)samples;
        rec->t = malloc((size_t)samples * 5 * sizeof *rec->t);
        rec->mode = malloc((size_t)samples);
    }
    if (!rec->px || !rec->crossings || !rec->mode_time || !rec->x_max || (spp > 0 && (!rec->t || !rec->mode))) {
        td_record_free(rec);
        td_fail(err, TD_ERR_NOMEM, "out of memory for %ld samples (%.3g GB of records)", samples,
                td_record_bytes(opts->periods, spp) / 1e9);
        return TD_ERR_NOMEM; /* spelled out: the callers rely on a failure here */
    }
    rec->pv = rec->px + rec->poincare;
    rec->x_min = rec->x_max + opts->periods;
    for (int k = 0; k < opts->periods; k++) {
        rec->x_max[k] = -HUGE_VAL;
        rec->x_min[k] = HUGE_VAL;
    }
    if (spp > 0) {
        rec->x = rec->t + rec->samples;
        rec->v = rec->t + 2 * rec->samples;
        rec->a = rec->t + 3 * rec->samples;
        rec->k = rec->t + 4 * rec->samples;
    }
    return TD_OK;
}

/* What both integrators write at the instants of the output stream. */
typedef struct {
    td_record *rec;
    const td_run_opts *opts;
    const td_progress *progress;
    int spp, stream;
    int last_progress;
} recorder;

/* Sample i (when sampling): the state at t, its acceleration a and
 * stiffness k, the contact mode. */
static void record_sample(const recorder *r, long i, double t, double x, double v, double a, double k, int mode)
{
    td_record *rec = r->rec;
    rec->t[i] = t;
    rec->x[i] = x;
    rec->v[i] = v;
    rec->a[i] = a;
    rec->k[i] = k;
    rec->mode[i] = (signed char)mode;
}

/* At stream instant i that ends mesh period kp = i / stream: the Poincare
 * point, the period's boundary crossings and mode times (both then reset),
 * and the progress report; TD_ERR_CANCELLED when the user asks. */
static td_status record_period(recorder *r, long i, double t, double x, double v, int mode, long crossings[2],
                               double mode_acc[3], double *mark, td_error *err)
{
    td_record *rec = r->rec;
    long kp = i / r->stream;
    rec->px[kp] = x;
    rec->pv[kp] = v;
    /* x at t_kp bounds the periods on both sides of it */
    rec->x_max[kp - 1] = fmax(rec->x_max[kp - 1], x);
    rec->x_min[kp - 1] = fmin(rec->x_min[kp - 1], x);
    if (kp < rec->poincare - 1) {
        rec->x_max[kp] = fmax(rec->x_max[kp], x);
        rec->x_min[kp] = fmin(rec->x_min[kp], x);
    }
    rec->crossings[2 * (kp - 1)] = (int)crossings[0];
    rec->crossings[2 * (kp - 1) + 1] = (int)crossings[1];
    crossings[0] = crossings[1] = 0;
    account_mode(mode_acc, mark, mode, t);
    for (int q = 0; q < 3; q++) {
        rec->mode_time[3 * (kp - 1) + q] = mode_acc[q];
        mode_acc[q] = 0.0;
    }
    int pct = (int)(100 * kp / r->opts->periods);
    if (pct != r->last_progress) {
        r->last_progress = pct;
        if (td_progress_report(r->progress, (double)kp / r->opts->periods, "dynamics"))
            return td_fail(err, TD_ERR_CANCELLED, "cancelled at mesh period %ld of %d", kp, r->opts->periods);
    }
    return TD_OK;
}

static td_status check_opts(const td_run_opts *o, const td_scaling *sc, td_error *err)
{
    if (!(o->rtol > 0.0 && o->rtol <= 1e-2) || !(o->atol > 0.0))
        return td_fail(err, TD_ERR_INVALID, "tolerances rtol = %g, atol = %g: need 0 < rtol <= 0.01 and atol > 0",
                       o->rtol, o->atol);
    if (o->periods < 1)
        return td_fail(err, TD_ERR_INVALID, "periods = %d: need at least 1", o->periods);
    if (o->samples_per_period < 0 || o->samples_per_period > 4096)
        return td_fail(err, TD_ERR_INVALID, "samples_per_period = %d: need 0..4096", o->samples_per_period);
    if (!(sc->omega_e > 0.0) || !isfinite(sc->omega_e))
        return td_fail(err, TD_ERR_INVALID, "the mesh frequency ratio w_e (mesh frequency / natural frequency) is %s: "
                       "it must be a positive number", isfinite(sc->omega_e) ? "not positive" : "not a finite number");
    if (!isfinite(o->x0) || !isfinite(o->v0) || !isfinite(o->t0))
        return td_fail(err, TD_ERR_INVALID, "initial state (%g, %g) at t0 = %g is not finite", o->x0, o->v0, o->t0);
    td_status st = td_dynamics_check_memory(o->periods, o->samples_per_period, "periods", "samples_per_period", err);
    if (st != TD_OK)
        return st;
    return td_dynamics_check_work(sc->omega_e, o->periods, err);
}

td_status td_dynamics_check_work(double omega_e, long periods, td_error *err)
{
    double steps = (double)periods * 10.0 / omega_e;
    if (!(steps <= TD_DYNAMICS_MAX_STEPS))
        return td_fail(err, TD_ERR_INVALID,
                       "omega_e = %.3g (mesh frequency / natural frequency) is so low that %ld mesh periods need "
                       "at least %.2g integration steps (no step is longer than a tenth of a natural period; "
                       "the limit is %.0e): this is a quasi-static case; raise the speed "
                       "(operating.speed_pinion_rpm, or oscillator.omega) or integrate fewer periods",
                       omega_e, periods, steps, TD_DYNAMICS_MAX_STEPS);
    return TD_OK;
}

static td_status run_dp45(const td_cycle *cy, const td_scaling *sc, const td_run_opts *opts, td_record *rec,
                          const td_progress *progress, td_error *err);

td_status td_dynamics_run(const td_cycle *cy, const td_scaling *sc, const td_run_opts *opts,
                          td_record *rec, const td_progress *progress, td_error *err)
{
    memset(rec, 0, sizeof *rec);
    td_status st = check_opts(opts, sc, err);
    if (st != TD_OK)
        return st;
    /* auto: tribodyn's DP45, the same method and error control as ARKODE's
     * Dormand-Prince with a fifth of the cost per step (tests compare the two);
     * arkode stays available as the reference */
    if (opts->integrator != TD_INTEGRATOR_ARKODE)
        return run_dp45(cy, sc, opts, rec, progress, err);
    double t_start_ms = td_now_ms();

    const double T = 2.0 * M_PI / sc->omega_e;
    const int spp = opts->samples_per_period;
    const int stream = spp > 0 ? spp : 1; /* output stream: samples, or Poincare instants only */
    const long n_stream = (long)opts->periods * stream;
    if ((st = alloc_record(rec, opts, T, err)) != TD_OK)
        return st;

    rhs_ctx ctx = {.cy = cy, .sc = sc, .inv_T = 1.0 / T, .w = sc->omega_e, .h_min = HUGE_VAL, .h_max = 0.0,
                   .rec = rec, .t0 = opts->t0};
    ctx.harmonics = td_forcing_coefficients(sc, &ctx.amp_sin, &ctx.amp_cos, ctx.harm_cos, ctx.harm_sin);
    note_extreme(rec, opts->t0, ctx.inv_T, opts->t0, opts->x0);
    double tau_abs = sc->phase0 + opts->t0 / T;
    ctx.zone = td_cycle_zone(cy, tau_abs);
    ctx.t_zone = opts->t0;
    ctx.tau_zone = tau_abs - floor(tau_abs);
    ctx.mode = td_contact_mode(opts->x0, opts->v0);
    ctx.t_last_step = opts->t0;
    ctx.t_mark = opts->t0;

    SUNContext sun = NULL;
    if (SUNContext_Create(NULL, &sun) != 0) {
        td_record_free(rec);
        return td_fail(err, TD_ERR_SOLVER, "could not create a SUNDIALS context");
    }
    N_Vector y = N_VNew_Serial(2, sun);
    void *mem = NULL;
    if (y) {
        N_VEnableFusedOps_Serial(y, SUNTRUE);
        double *Y = N_VGetArrayPointer(y);
        Y[0] = opts->x0;
        Y[1] = opts->v0;
        mem = ERKStepCreate(rhs, opts->t0, y, sun);
    }
    integrator in = {.mem = mem, .y = y, .ctx = &ctx, .err = err};
    if (!mem) {
        st = td_fail(err, TD_ERR_NOMEM, "could not create the ARKODE integrator");
        goto done;
    }
    ERKStepSetErrHandlerFn(mem, on_arkode_error, &ctx);
    ERKStepSetUserData(mem, &ctx);
    ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5);
    ERKStepSStolerances(mem, opts->rtol, opts->atol);
    ERKStepSetMaxNumSteps(mem, 1000000);
    ERKStepRootInit(mem, 3, contact_roots);
    ERKStepSetNoInactiveRootWarn(mem);
    ERKStepSetPostprocessStepFn(mem, after_step);
    /* no step longer than a tenth of a natural period keeps root finding
     * from stepping over a brief excursion through the backlash */
    ERKStepSetMaxStep(mem, 0.1 * 2.0 * M_PI);
    /* from rest ARKODE's estimate is tiny (x = v = 0); the error test
     * shrinks this first step if it is too long */
    ERKStepSetInitStep(mem, 1e-3);
    /* adapt the step every time: ARKODE by default keeps it when the
     * suggested growth is below 1.5, which wastes steps here */
    ERKStepSetFixedStepBounds(mem, 1.0, 1.0);

    double t = opts->t0;
    double tau_edge = 0.0;
    double t_zone_next = td_cycle_next_edge(cy, tau_abs, sc->phase0, T, &tau_edge);
    const double dt_stream = T / stream;
    const double tiny = 1e-9 * dt_stream;

    /* sample 0: the initial state */
    recorder out = {rec, opts, progress, spp, stream, -1};
    if (spp > 0) {
        double k0, a0 = acceleration(&ctx, t, opts->x0, opts->v0, &k0);
        record_sample(&out, 0, t, opts->x0, opts->v0, a0, k0, ctx.mode);
    }
    rec->px[0] = opts->x0;
    rec->pv[0] = opts->v0;

    long i = 1;
    while (i <= n_stream) {
        double t_sample = opts->t0 + i * dt_stream;
        bool zone_first = t_zone_next < t_sample - tiny;
        double target = zone_first ? t_zone_next : t_sample;
        if ((st = advance(&in, target, t_zone_next, &rec->stats, &t)) != TD_OK)
            goto done;
        t = target;
        if (!zone_first) {
            const double *Y = N_VGetArrayPointer(y);
            if (spp > 0) {
                double k, a = acceleration(&ctx, t, Y[0], Y[1], &k);
                record_sample(&out, i, t, Y[0], Y[1], a, k, ctx.mode);
            }
            if (i % stream == 0 && (st = record_period(&out, i, t, Y[0], Y[1], ctx.mode, ctx.crossings,
                                                        ctx.mode_acc, &ctx.t_mark, err)) != TD_OK)
                goto done;
            i++;
        }
        if (fabs(t_zone_next - t) <= tiny) {
            /* a stiffness jump: continue in the next zone of the cycle */
            ctx.zone = (ctx.zone + 1) % cy->grid.zones;
            ctx.t_zone = t;
            ctx.tau_zone = cy->grid.edge[ctx.zone];
            rec->stats.zone_changes++;
            if ((st = restart(&in, t)) != TD_OK)
                goto done;
            t_zone_next = td_cycle_next_edge(cy, tau_edge, sc->phase0, T, &tau_edge);
        }
    }
    {
        const double *Y = N_VGetArrayPointer(y);
        rec->t_end = t;
        rec->x_end = Y[0];
        rec->v_end = Y[1];
        if (!isfinite(Y[0]) || !isfinite(Y[1]))
            st = td_fail(err, TD_ERR_SOLVER, "the solution is not finite at t = %g", t);
    }
    long natt = 0, nfe = 0, netf = 0;
    ERKStepGetNumStepAttempts(mem, &natt);
    ERKStepGetNumRhsEvals(mem, &nfe);
    ERKStepGetNumErrTestFails(mem, &netf);
    rec->stats.steps = ctx.steps; /* counted by after_step: accepted steps only */
    rec->stats.attempts = natt;
    rec->stats.rhs_evals = nfe;
    rec->stats.error_fails = netf;
    rec->stats.h_min = ctx.h_min;
    rec->stats.h_max = ctx.h_max;

done:
    if (mem)
        ERKStepFree(&mem);
    if (y)
        N_VDestroy(y);
    SUNContext_Free(&sun);
    if (st != TD_OK)
        td_record_free(rec);
    else
        rec->run_ms = td_now_ms() - t_start_ms;
    return st;
}

/* td_dynamics_run with the stepper: the same record as the ARKODE path. */
static td_status run_dp45(const td_cycle *cy, const td_scaling *sc, const td_run_opts *opts, td_record *rec,
                          const td_progress *progress, td_error *err)
{
    double t_start_ms = td_now_ms();
    const double T = 2.0 * M_PI / sc->omega_e;
    const int spp = opts->samples_per_period;
    const int stream = spp > 0 ? spp : 1;
    const long n_stream = (long)opts->periods * stream;
    td_status st = alloc_record(rec, opts, T, err);
    if (st != TD_OK)
        return st;
    td_stepper s;
    const double y0[2] = {opts->x0, opts->v0};
    if ((st = td_stepper_init(&s, cy, sc, opts->rtol, opts->atol, 0, opts->t0, y0, err)) != TD_OK) {
        td_record_free(rec);
        return st;
    }
    const double t_end = opts->t0 + opts->periods * T;
    const double dt_stream = T / stream;
    recorder out = {rec, opts, progress, spp, stream, -1};
    if (spp > 0) {
        double k0, a0 = td_stepper_acceleration(&s, opts->t0, opts->x0, opts->v0, &k0);
        record_sample(&out, 0, opts->t0, opts->x0, opts->v0, a0, k0, s.mode);
    }
    rec->px[0] = opts->x0;
    rec->pv[0] = opts->v0;
    double acc[3] = {0.0, 0.0, 0.0}, mark = opts->t0;
    long cross[2] = {0, 0};
    long i = 1;
    note_extreme(rec, opts->t0, s.inv_T, opts->t0, opts->x0);
    while (i <= n_stream) {
        if ((st = td_stepper_step(&s, t_end, err)) != TD_OK)
            goto fail;
        /* the extremes of x from the dense output: the samples stay for plotting only */
        double turn_t[TD_STEPPER_MAX_TURNS], turn_x[TD_STEPPER_MAX_TURNS];
        int turns = td_stepper_may_turn(&s) ? td_stepper_turns(&s, turn_t, turn_x) : 0;
        for (int q = 0; q < turns; q++)
            note_extreme(rec, opts->t0, s.inv_T, turn_t[q], turn_x[q]);
        /* the stream instants in this interval, in the interval's mode */
        while (i <= n_stream) {
            double ti = i == n_stream ? t_end : opts->t0 + i * dt_stream;
            if (ti > s.t)
                break;
            double y[TD_STEPPER_MAX_DIM] = {0.0};
            td_stepper_dense(&s, ti, y);
            if (spp > 0) {
                double k, a = td_stepper_acceleration(&s, ti, y[0], y[1], &k);
                record_sample(&out, i, ti, y[0], y[1], a, k, s.mode);
            }
            if (i % stream == 0 &&
                (st = record_period(&out, i, ti, y[0], y[1], s.mode, cross, acc, &mark, err)) != TD_OK)
                goto fail;
            i++;
        }
        if (s.pending_boundary) {
            account_mode(acc, &mark, s.mode, s.t);
            cross[s.pending_boundary > 0 ? 0 : 1]++;
        }
    }
    rec->t_end = t_end;
    rec->x_end = s.y[0];
    rec->v_end = s.y[1];
    if (!isfinite(s.y[0]) || !isfinite(s.y[1])) {
        st = td_fail(err, TD_ERR_SOLVER, "the solution is not finite at t = %g", s.t);
        goto fail;
    }
    rec->stats = s.stats;
    /* located at the very end: no further step applies them */
    if (s.pending_boundary)
        rec->stats.contact_events++;
    if (s.pending_zone)
        rec->stats.zone_changes++;
    rec->run_ms = td_now_ms() - t_start_ms;
    return TD_OK;
fail:
    td_record_free(rec);
    return st;
}
