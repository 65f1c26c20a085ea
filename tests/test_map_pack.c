/* td_sweep_pack / td_sweep_unpack (tribodyn-mpi's rows in flat buffers):
 * unpack(pack(r)) is r, every byte of every array; a buffer that is short,
 * too long or damaged is refused. A map row of td_map_row goes through as
 * well. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "td_map.h"
#include "td_map_pack.h"

static void assert_bytes(const void *a, const void *b, size_t n, const char *what)
{
    if ((a == NULL) != (b == NULL))
        fail_msg("%s: one is missing", what);
    if (a && b && n && memcmp(a, b, n) != 0)
        fail_msg("%s differ", what);
}

static void assert_branch_identical(const td_sweep_branch *a, const td_sweep_branch *b, int n, int points)
{
    const size_t un = (size_t)n;
    assert_bytes(a->period, b->period, un * sizeof *a->period, "period");
    assert_bytes(a->regime, b->regime, un * sizeof *a->regime, "regime");
    assert_bytes(a->steps, b->steps, un * sizeof *a->steps, "steps");
    assert_bytes(a->settling, b->settling, un * sizeof *a->settling, "settling");
    const double *fa[] = {a->mean_x, a->rms_x, a->pp_x, a->min_x, a->max_x, a->amplitude, a->dynamic_factor,
                          a->separation_fraction, a->back_contact_fraction, a->lyapunov, a->x_start, a->v_start};
    const double *fb[] = {b->mean_x, b->rms_x, b->pp_x, b->min_x, b->max_x, b->amplitude, b->dynamic_factor,
                          b->separation_fraction, b->back_contact_fraction, b->lyapunov, b->x_start, b->v_start};
    for (size_t q = 0; q < sizeof fa / sizeof fa[0]; q++)
        assert_bytes(fa[q], fb[q], un * sizeof(double), "a double array");
    assert_bytes(a->poincare_x, b->poincare_x, un * points * sizeof(double), "poincare_x");
    assert_bytes(a->poincare_v, b->poincare_v, un * points * sizeof(double), "poincare_v");
    assert_bytes(a->valid, b->valid, un, "valid");
    for (int i = 0; i < n; i++)
        assert_string_equal(a->validity[i], b->validity[i]);
}

static void assert_delta_identical(const td_sweep_delta *a, const td_sweep_delta *b, int n)
{
    assert_bytes(a->pp_x_percent, b->pp_x_percent, (size_t)n * sizeof(double), "delta pp");
    assert_bytes(a->mean_x, b->mean_x, (size_t)n * sizeof(double), "delta mean");
    assert_bytes(a->settling_periods, b->settling_periods, (size_t)n * sizeof(double), "delta settling");
    for (int i = 0; i < n; i++)
        assert_true(a->regime_changed[i] == b->regime_changed[i]);
}

static void assert_identical(const td_sweep_result *a, const td_sweep_result *b)
{
    assert_string_equal(a->param.name, b->param.name);
    assert_string_equal(a->param.label, b->param.label);
    assert_ptr_equal(a->param.key, b->param.key);
    assert_int_equal(a->param.kind, b->param.kind);
    assert_bytes(&a->param.per_unit, &b->param.per_unit, sizeof(double), "per_unit");
    assert_bytes(&a->opts, &b->opts, sizeof a->opts, "opts");
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->points, b->points);
    assert_int_equal(a->has_up, b->has_up);
    assert_int_equal(a->has_down, b->has_down);
    assert_int_equal(a->has_compare, b->has_compare);
    assert_string_equal(a->model, b->model);
    assert_string_equal(a->compare_model, b->compare_model);
    assert_bytes(&a->sweep_ms, &b->sweep_ms, sizeof(double), "sweep_ms");
    assert_bytes(a->values, b->values, (size_t)a->n * sizeof(double), "values");
    assert_bytes(a->omega_e, b->omega_e, (size_t)a->n * sizeof(double), "omega_e");
    assert_bytes(a->f_m, b->f_m, (size_t)a->n * sizeof(double), "f_m");
    assert_bytes(a->f_e, b->f_e, (size_t)a->n * sizeof(double), "f_e");
    assert_bytes(a->f_a, b->f_a, (size_t)a->n * sizeof(double), "f_a");
    if (a->has_up)
        assert_branch_identical(&a->up, &b->up, a->n, a->points);
    if (a->has_down)
        assert_branch_identical(&a->down, &b->down, a->n, a->points);
    if (a->has_compare && a->has_up) {
        assert_branch_identical(&a->compare_up, &b->compare_up, a->n, a->points);
        assert_delta_identical(&a->delta_up, &b->delta_up, a->n);
    }
    if (a->has_compare && a->has_down) {
        assert_branch_identical(&a->compare_down, &b->compare_down, a->n, a->points);
        assert_delta_identical(&a->delta_down, &b->delta_down, a->n);
    }
}

/* pack, unpack, compare; pack the copy again: the same bytes */
static void round_trip(const td_sweep_result *r)
{
    size_t size = td_sweep_pack_size(r);
    assert_true(size > 0);
    unsigned char *buf = malloc(size + 1), *again = malloc(size + 1);
    assert_non_null(buf);
    assert_non_null(again);
    td_error err;
    assert_int_equal(td_sweep_pack(r, buf, size, &err), TD_OK);
    assert_int_equal(td_sweep_pack(r, buf, size - 1, &err), TD_ERR_INVALID);
    td_sweep_result u;
    assert_int_equal(td_sweep_unpack(buf, size, &u, &err), TD_OK);
    assert_identical(r, &u);
    assert_int_equal(td_sweep_pack_size(&u), size);
    assert_int_equal(td_sweep_pack(&u, again, size, &err), TD_OK);
    assert_memory_equal(buf, again, size);
    td_sweep_free(&u);
    /* short, too long, another format, a damaged regime: refused, nothing held */
    assert_int_equal(td_sweep_unpack(buf, size - 1, &u, &err), TD_ERR_INVALID);
    assert_null(u.values);
    unsigned char *longer = calloc(size + 8, 1);
    assert_non_null(longer);
    memcpy(longer, buf, size);
    assert_int_equal(td_sweep_unpack(longer, size + 8, &u, &err), TD_ERR_INVALID);
    free(longer);
    again[0] ^= 0xff;
    assert_int_equal(td_sweep_unpack(again, size, &u, &err), TD_ERR_INVALID);
    assert_int_equal(td_sweep_unpack(buf, 3, &u, &err), TD_ERR_INVALID);
    free(again);
    free(buf);
}

static void sweeps_round_trip(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    td_sweep_opts o;
    td_sweep_opts_default(&o);
    o.transient_periods = 20;
    o.sampled_periods = 8;
    o.samples_per_period = 16;
    td_error err;
    for (int variant = 0; variant < 4; variant++) {
        o.direction = variant == 1 ? TD_SWEEP_UP : variant == 2 ? TD_SWEEP_DOWN : TD_SWEEP_BOTH;
        o.compare = variant == 3 ? TD_SWEEP_COMPARE_CONVENTIONAL : TD_SWEEP_COMPARE_NONE;
        o.lyapunov = variant == 0;
        o.continuation = variant != 2;
        td_sweep_result r;
        assert_int_equal(td_sweep_run(&p, "omega_e", 0.9, 1.1, 4, &o, NULL, &r, NULL, &err), TD_OK);
        /* a failed value and a reason, as a sweep marks them: NaN and text go through too */
        td_sweep_branch *b = r.has_up ? &r.up : &r.down;
        b->mean_x[1] = NAN;
        b->poincare_x[2] = -NAN;
        b->valid[1] = -1;
        b->period[1] = 0;
        snprintf(b->validity[1], TD_VALIDITY_MAX, "failed: \"quoted\", with a comma");
        b->valid[2] = 0;
        snprintf(b->validity[2], TD_VALIDITY_MAX, "not physical: a film thinner than the roughness");
        round_trip(&r);
        td_sweep_free(&r);
    }
}

static void a_map_row_round_trips(void **state)
{
    (void)state;
    td_params p;
    td_params_default(&p);
    td_map_spec s;
    td_map_spec_default(&s);
    snprintf(s.x_name, sizeof s.x_name, "omega_e");
    snprintf(s.y_name, sizeof s.y_name, "operating.backlash_um");
    s.x_from = 0.8;
    s.x_to = 1.2;
    s.nx = 5;
    s.y_from = 50;
    s.y_to = 100;
    s.ny = 2;
    s.sweep.transient_periods = 10;
    s.sweep.sampled_periods = 4;
    s.sweep.samples_per_period = 16;
    s.sweep.direction = TD_SWEEP_BOTH;
    td_map_result m;
    td_error err;
    assert_int_equal(td_map_prepare(&p, &s, &m, &err), TD_OK);
    assert_int_equal(td_map_row(&p, &m, 1, NULL, NULL, &err), TD_OK);
    round_trip(&m.rows[1]);
    td_map_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sweeps_round_trip),
        cmocka_unit_test(a_map_row_round_trips),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
