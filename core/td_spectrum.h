/* Spectrum of the steady dynamic transmission error, the dynamic mesh force
 * with the dynamic factor, and the time fractions in separation and in
 * back-side contact (docs/model.md section 10).
 *
 * The spectrum is the FFT (FFTW) of x over a whole number P of mesh periods
 * sampled uniformly (samples_per_period S, the window's end point left
 * out), so bin i is at mesh order i / P: a harmonic of the mesh frequency,
 * or a subharmonic m / P, falls on a bin with no leakage. Amplitudes are
 * single-sided: A cos(2 pi q t / T + phi) with q a multiple of 1/P appears
 * as amplitude A and phase phi at order q (for 0 < q < S/2); bin 0 holds
 * the mean. Plain data: render/ and the explorer plot order[] against
 * amplitude[]. */
#ifndef TD_SPECTRUM_H
#define TD_SPECTRUM_H

#include "td_dynamics.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int bins;                /* n/2 + 1 for n = periods * samples_per_period */
    int periods;             /* whole mesh periods transformed */
    int samples_per_period;
    double *order;           /* [bins] mesh order of bin i: i / periods */
    double *amplitude;       /* [bins] single-sided amplitude (bin 0: |mean|) */
    double *phase;           /* [bins] phase of the cosine, rad */
    double mean;             /* the signal's mean (with its sign) */
} td_spectrum;

/* Spectrum of x[0 .. periods * samples_per_period - 1]. */
td_status td_spectrum_compute(const double *x, int samples_per_period, int periods, td_spectrum *s, td_error *err);

/* Spectrum of the record's x over its last `periods` mesh periods (all if
 * periods <= 0 or more than the record has). Needs sampled output. */
td_status td_spectrum_of_record(const td_record *rec, int periods, td_spectrum *s, td_error *err);

void td_spectrum_free(td_spectrum *s);

/* Amplitude of the bin nearest to `order` (0 outside the spectrum). */
double td_spectrum_at(const td_spectrum *s, double order);

/* What a plot of spectra shows (the figures and the explorer alike): the
 * bins 1 .. td_spectrum_shown(s), the orders 1/P .. TD_SPECTRUM_MAX_ORDER
 * (bin 0, the mean, is the static deflection: left out). */
#define TD_SPECTRUM_MAX_ORDER 8.0
int td_spectrum_shown(const td_spectrum *s);

/* The lines of `other` drawn as points on their stem tops beside the stems
 * of s (its stems would hide those of s): those of its shown bins at least
 * 0.5 % of the largest shown amplitude of either; a point on the baseline
 * at every order in between says nothing. x, y have room for
 * td_spectrum_shown(other); returns how many were written. */
int td_spectrum_overlay_points(const td_spectrum *s, const td_spectrum *other, double *x, double *y);

/* One bin without FFTW, by direct summation (O(n), re-entrant, for the
 * many points of a sweep): amplitude and phase of x at mesh order `order`
 * (a multiple of 1 / periods), the same definition as td_spectrum. */
void td_harmonic(const double *x, int samples_per_period, int periods, double order, double *amplitude,
                 double *phase);

/* The dynamic mesh force of Eq. (7) in units of b k_ref (multiply by
 * newtons_per_unit for N): W = k(tau) f(x) + c(tau) x', the elastic and the
 * damping force of the mesh (the damping acts at all times, docs/model.md
 * section 3 item 9). Over a periodic orbit its mean is F_m exactly. */
typedef struct {
    int samples;             /* the window's samples (whole periods, end point left out); 0 without arrays */
    double *t, *force, *elastic; /* [samples] time, W, k f(x); NULL when not asked for */
    double static_force;     /* F_m */
    double mean_force, rms_force, min_force, max_force;
    double dynamic_factor;   /* max W / F_m (NaN when F_m = 0) */
    double separation_fraction;   /* of the window's time with |x| < 1 (teeth apart) */
    double back_contact_fraction; /* with x < -1 (back flanks in contact) */
    double newtons_per_unit; /* b k_ref (1 for the dimensionless oscillator) */
} td_mesh_force;

/* Over the record's last `periods` mesh periods (all if <= 0); `arrays`
 * keeps the force history. The fractions come from the located contact
 * events (td_record.mode_time), the force from the samples. */
td_status td_mesh_force_compute(const td_cycle *cy, const td_scaling *sc, const td_record *rec, int periods,
                                bool arrays, td_mesh_force *out, td_error *err);
void td_mesh_force_free(td_mesh_force *f);

/* CSV of a spectrum (order, amplitude, phase_rad), written atomically. */
td_status td_spectrum_write_csv(const char *path, const td_spectrum *s, const char *title, td_error *err);

#ifdef __cplusplus
}
#endif

#endif
