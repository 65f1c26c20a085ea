#include "td_spectrum.h"

#include <fftw3.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "td_atomic.h"

/* FFTW's planner is not re-entrant. td_ehl serialises its own plans with a
 * lock of its own; fftw_make_planner_thread_safe (libfftw3_threads) puts
 * every plan of the process, ours and td_ehl's, behind FFTW's planner lock
 * too, so spectra can be planned on any thread. */
static pthread_once_t planner_once = PTHREAD_ONCE_INIT;

static void make_planner_thread_safe(void)
{
    fftw_make_planner_thread_safe();
}

void td_spectrum_free(td_spectrum *s)
{
    free(s->order);
    s->order = s->amplitude = s->phase = NULL;
    s->bins = 0;
}

td_status td_spectrum_compute(const double *x, int samples_per_period, int periods, td_spectrum *s, td_error *err)
{
    memset(s, 0, sizeof *s);
    if (samples_per_period < 2 || periods < 1)
        return td_fail(err, TD_ERR_INVALID,
                       "spectrum of %d periods at %d samples per period: need at least 1 period and 2 samples",
                       periods, samples_per_period);
    long nl = (long)samples_per_period * periods;
    if (nl > (1L << 30))
        return td_fail(err, TD_ERR_INVALID, "spectrum of %ld samples: at most 2^30", nl);
    int n = (int)nl, bins = n / 2 + 1;
    pthread_once(&planner_once, make_planner_thread_safe);
    double *in = fftw_malloc(sizeof *in * (size_t)n);
    fftw_complex *out = fftw_malloc(sizeof *out * (size_t)bins);
    s->order = malloc(sizeof *s->order * (size_t)bins * 3);
    if (!in || !out || !s->order) {
        fftw_free(in);
        fftw_free(out);
        td_spectrum_free(s);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for a spectrum of %d samples", n);
    }
    s->amplitude = s->order + bins;
    s->phase = s->order + 2 * bins;
    fftw_plan plan = fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE);
    if (!plan) {
        fftw_free(in);
        fftw_free(out);
        td_spectrum_free(s);
        return td_fail(err, TD_ERR_SOLVER, "FFTW could not plan a transform of %d samples", n);
    }
    memcpy(in, x, sizeof *in * (size_t)n);
    fftw_execute(plan);
    s->bins = bins;
    s->periods = periods;
    s->samples_per_period = samples_per_period;
    s->mean = out[0][0] / n;
    for (int i = 0; i < bins; i++) {
        double re = out[i][0], im = out[i][1];
        /* single-sided: the negative frequencies fold onto the positive
         * ones except at 0 and at the Nyquist bin of an even n */
        double scale = (i == 0 || (n % 2 == 0 && i == n / 2)) ? 1.0 / n : 2.0 / n;
        s->order[i] = (double)i / periods;
        s->amplitude[i] = scale * hypot(re, im);
        s->phase[i] = atan2(im, re);
    }
    fftw_destroy_plan(plan);
    fftw_free(in);
    fftw_free(out);
    return TD_OK;
}

/* First sample and count of the last `periods` whole periods. */
static td_status window(const td_record *rec, int *periods, int *spp, int *first, td_error *err)
{
    int total = rec->poincare - 1;
    if (rec->samples <= 0 || total < 1)
        return td_fail(err, TD_ERR_INVALID,
                       "the record has no sampled output (samples_per_period = 0): a spectrum needs samples");
    *spp = (rec->samples - 1) / total;
    if (*periods <= 0 || *periods > total)
        *periods = total;
    *first = rec->samples - 1 - *periods * *spp;
    return TD_OK;
}

td_status td_spectrum_of_record(const td_record *rec, int periods, td_spectrum *s, td_error *err)
{
    memset(s, 0, sizeof *s);
    int spp = 0, first = 0;
    td_status st = window(rec, &periods, &spp, &first, err);
    if (st != TD_OK)
        return st;
    return td_spectrum_compute(rec->x + first, spp, periods, s, err);
}

double td_spectrum_at(const td_spectrum *s, double order)
{
    long i = lround(order * s->periods);
    if (i < 0 || i >= s->bins)
        return 0.0;
    return s->amplitude[i];
}

int td_spectrum_shown(const td_spectrum *s)
{
    int n = 0;
    while (n + 1 < s->bins && s->order[n + 1] <= TD_SPECTRUM_MAX_ORDER)
        n++;
    return n;
}

int td_spectrum_overlay_points(const td_spectrum *s, const td_spectrum *other, double *x, double *y)
{
    const int n = td_spectrum_shown(s), m = td_spectrum_shown(other);
    double big = 0.0;
    for (int i = 1; i <= n; i++)
        big = fmax(big, s->amplitude[i]);
    for (int i = 1; i <= m; i++)
        big = fmax(big, other->amplitude[i]);
    int k = 0;
    for (int i = 1; i <= m; i++)
        if (other->amplitude[i] >= 5e-3 * big) {
            x[k] = other->order[i];
            y[k++] = other->amplitude[i];
        }
    return k;
}

void td_harmonic(const double *x, int samples_per_period, int periods, double order, double *amplitude,
                 double *phase)
{
    long n = (long)samples_per_period * periods;
    long bin = lround(order * periods);
    /* the rotation e^{-i 2 pi bin j / n} by angle recurrence would drift
     * over 10^5 samples; the angle is reduced exactly in integers instead */
    double re = 0.0, im = 0.0;
    for (long j = 0; j < n; j++) {
        long m = (bin * j) % n;
        double a = 2.0 * M_PI * (double)m / (double)n;
        re += x[j] * cos(a);
        im -= x[j] * sin(a);
    }
    double scale = (bin == 0 || (n % 2 == 0 && bin == n / 2)) ? 1.0 / n : 2.0 / n;
    if (amplitude)
        *amplitude = scale * hypot(re, im);
    if (phase)
        *phase = atan2(im, re);
}

void td_mesh_force_free(td_mesh_force *f)
{
    free(f->t);
    f->t = f->force = f->elastic = NULL;
    f->samples = 0;
}

td_status td_mesh_force_compute(const td_cycle *cy, const td_scaling *sc, const td_record *rec, int periods,
                                bool arrays, td_mesh_force *out, td_error *err)
{
    memset(out, 0, sizeof *out);
    int spp = 0, first = 0;
    td_status st = window(rec, &periods, &spp, &first, err);
    if (st != TD_OK)
        return st;
    const int n = periods * spp;
    if (arrays) {
        out->t = malloc(sizeof *out->t * (size_t)n * 3);
        if (!out->t)
            return td_fail(err, TD_ERR_NOMEM, "out of memory for the mesh force of %d samples", n);
        out->force = out->t + n;
        out->elastic = out->t + 2 * n;
        out->samples = n;
    }
    const double T = rec->period_T;
    double sum = 0.0, sum2 = 0.0, lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < n; i++) {
        int j = first + i;
        double tau = sc->phase0 + rec->t[j] / T, k, c;
        td_cycle_eval(cy, td_cycle_zone(cy, tau), tau - floor(tau), &k, &c);
        /* k as the integrator had it (the zone at a jump instant is its own) */
        k = rec->k[j];
        double el = k * td_backlash(rec->x[j]);
        double w = el + c * rec->v[j];
        sum += w;
        sum2 += w * w;
        lo = fmin(lo, w);
        hi = fmax(hi, w);
        if (arrays) {
            out->t[i] = rec->t[j];
            out->force[i] = w;
            out->elastic[i] = el;
        }
    }
    out->static_force = sc->f_m;
    out->mean_force = sum / n;
    out->rms_force = sqrt(fmax(0.0, sum2 / n - out->mean_force * out->mean_force));
    out->min_force = lo;
    out->max_force = hi;
    out->dynamic_factor = sc->f_m != 0.0 ? hi / sc->f_m : NAN;
    out->newtons_per_unit = sc->backlash_m * sc->k_ref_n_per_m;
    double free_t = 0.0, back_t = 0.0, all_t = 0.0;
    int total = rec->poincare - 1;
    for (int k = total - periods; k < total; k++) {
        free_t += rec->mode_time[3 * k];
        back_t += rec->mode_time[3 * k + 2];
        all_t += rec->mode_time[3 * k] + rec->mode_time[3 * k + 1] + rec->mode_time[3 * k + 2];
    }
    out->separation_fraction = all_t > 0.0 ? free_t / all_t : 0.0;
    out->back_contact_fraction = all_t > 0.0 ? back_t / all_t : 0.0;
    return TD_OK;
}

td_status td_spectrum_write_csv(const char *path, const td_spectrum *s, const char *title, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open(&af, path, err);
    if (st != TD_OK)
        return st;
    fprintf(af.f, "# tribodyn %s spectrum%s%s\n", TD_VERSION, title ? ": " : "", title ? title : "");
    fprintf(af.f, "# periods=%d\n# samples_per_period=%d\n# mean=%.12g\n", s->periods, s->samples_per_period,
            s->mean);
    fprintf(af.f, "# columns: mesh order, single-sided amplitude (A cos(2 pi order t/T + phase) -> A), phase\n");
    fprintf(af.f, "order,amplitude,phase_rad\n");
    for (int i = 0; i < s->bins; i++)
        fprintf(af.f, "%.10g,%.10g,%.10g\n", s->order[i], s->amplitude[i], s->phase[i]);
    return td_atomic_commit(&af, err);
}
