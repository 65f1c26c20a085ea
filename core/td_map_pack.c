/* td_sweep_result <-> bytes (td_map_pack.h). */
#include "td_map_pack.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "td_sweep_internal.h"

#define PACK_MAGIC 0x52534454u /* "TDSR" */
#define PACK_VERSION 1u

/* A writer that only counts when buf is NULL. */
typedef struct {
    unsigned char *buf;
    size_t size, pos;
    bool overflow;
} writer;

static void put(writer *w, const void *p, size_t n)
{
    if (w->buf) {
        if (n > w->size - w->pos || w->pos > w->size) {
            w->overflow = true;
            return;
        }
        if (n)
            memcpy(w->buf + w->pos, p, n);
    }
    w->pos += n;
}

typedef struct {
    const unsigned char *buf;
    size_t size, pos;
    bool bad;
} reader;

static void get(reader *r, void *p, size_t n)
{
    if (r->bad || n > r->size - r->pos) {
        r->bad = true;
        if (n)
            memset(p, 0, n);
        return;
    }
    if (n)
        memcpy(p, r->buf + r->pos, n);
    r->pos += n;
}

/* The arrays of a branch of n values and `points` Poincare points each,
 * in the order of their one allocation (sweep_branch_alloc). */
static void put_branch(writer *w, const td_sweep_branch *b, int n, int points)
{
    const size_t un = (size_t)n;
    put(w, b->period, un * sizeof *b->period);
    put(w, b->regime, un * sizeof *b->regime);
    put(w, b->steps, un * sizeof *b->steps);
    put(w, b->settling, un * sizeof *b->settling);
    put(w, b->mean_x, un * 12 * sizeof *b->mean_x);
    put(w, b->poincare_x, un * (size_t)points * 2 * sizeof *b->poincare_x);
    put(w, b->valid, un * sizeof *b->valid);
    put(w, b->validity, un * sizeof *b->validity);
}

static void get_branch(reader *r, td_sweep_branch *b, int n, int points)
{
    const size_t un = (size_t)n;
    get(r, b->period, un * sizeof *b->period);
    get(r, b->regime, un * sizeof *b->regime);
    get(r, b->steps, un * sizeof *b->steps);
    get(r, b->settling, un * sizeof *b->settling);
    get(r, b->mean_x, un * 12 * sizeof *b->mean_x);
    get(r, b->poincare_x, un * (size_t)points * 2 * sizeof *b->poincare_x);
    get(r, b->valid, un * sizeof *b->valid);
    get(r, b->validity, un * sizeof *b->validity);
    /* a reason is a C string, a regime and a validity one of theirs, whatever the buffer held */
    for (int i = 0; i < n; i++) {
        b->validity[i][TD_VALIDITY_MAX - 1] = '\0';
        if (b->regime[i] < TD_REGIME_NO_IMPACT || b->regime[i] > TD_REGIME_DOUBLE_SIDED || b->valid[i] < -1 ||
            b->valid[i] > 1 || b->period[i] < 0 || b->period[i] > TD_MAX_PERIOD)
            r->bad = true;
    }
}

static void put_delta(writer *w, const td_sweep_delta *d, int n)
{
    put(w, d->pp_x_percent, (size_t)n * 3 * sizeof *d->pp_x_percent);
    put(w, d->regime_changed, (size_t)n * sizeof *d->regime_changed);
}

static void get_delta(reader *r, td_sweep_delta *d, int n)
{
    get(r, d->pp_x_percent, (size_t)n * 3 * sizeof *d->pp_x_percent);
    unsigned char *c = malloc((size_t)n);
    if (!c) {
        r->bad = true;
        return;
    }
    get(r, c, (size_t)n);
    for (int i = 0; i < n; i++)
        d->regime_changed[i] = c[i] != 0;
    free(c);
}

/* What the branches are: up, down, compare_up, compare_down. */
void td_sweep_param_pack(const td_sweep_param *sp, unsigned char out[TD_SWEEP_PARAM_BYTES])
{
    size_t count;
    const td_param_key *keys = td_param_keys(&count);
    const int64_t key = sp->key ? (int64_t)(sp->key - keys) : -1;
    const int32_t kind = (int32_t)sp->kind;
    unsigned char *at = out;
    memcpy(at, &key, sizeof key);
    at += sizeof key;
    memcpy(at, sp->name, sizeof sp->name);
    at += sizeof sp->name;
    memcpy(at, &kind, sizeof kind);
    at += sizeof kind;
    memcpy(at, &sp->per_unit, sizeof sp->per_unit);
    at += sizeof sp->per_unit;
    memcpy(at, sp->label, sizeof sp->label);
}

bool td_sweep_param_unpack(const unsigned char in[TD_SWEEP_PARAM_BYTES], td_sweep_param *sp)
{
    size_t count;
    const td_param_key *keys = td_param_keys(&count);
    int64_t key = -2;
    int32_t kind = -1;
    reader r = {in, TD_SWEEP_PARAM_BYTES, 0, false};
    get(&r, &key, sizeof key);
    get(&r, sp->name, sizeof sp->name);
    get(&r, &kind, sizeof kind);
    get(&r, &sp->per_unit, sizeof sp->per_unit);
    get(&r, sp->label, sizeof sp->label);
    sp->name[sizeof sp->name - 1] = sp->label[sizeof sp->label - 1] = '\0';
    if (key < -1 || key >= (int64_t)count || kind < TD_SWEEP_KEY || kind > TD_SWEEP_F_E)
        return false;
    sp->key = key >= 0 ? &keys[key] : NULL;
    sp->kind = (td_sweep_kind)kind;
    return true;
}

static unsigned branch_bits(const td_sweep_result *r)
{
    return (r->has_up ? 1u : 0u) | (r->has_down ? 2u : 0u) | (r->has_compare && r->has_up ? 4u : 0u) |
           (r->has_compare && r->has_down ? 8u : 0u);
}

static void pack(const td_sweep_result *r, writer *w)
{
    const uint32_t head[2] = {PACK_MAGIC, PACK_VERSION};
    put(w, head, sizeof head);
    unsigned char param[TD_SWEEP_PARAM_BYTES];
    td_sweep_param_pack(&r->param, param);
    put(w, param, sizeof param);
    put(w, &r->opts, sizeof r->opts);
    const int32_t ints[3] = {r->n, r->points, (int32_t)branch_bits(r)};
    put(w, ints, sizeof ints);
    put(w, r->model, sizeof r->model);
    put(w, r->compare_model, sizeof r->compare_model);
    put(w, &r->sweep_ms, sizeof r->sweep_ms);
    /* values, omega_e, f_m, f_e, f_a: one block */
    put(w, r->values, (size_t)r->n * 5 * sizeof *r->values);
    const td_sweep_branch *b[4] = {&r->up, &r->down, &r->compare_up, &r->compare_down};
    const unsigned bits = branch_bits(r);
    for (int k = 0; k < 4; k++)
        if (bits & (1u << k))
            put_branch(w, b[k], r->n, r->points);
    if (bits & 4u)
        put_delta(w, &r->delta_up, r->n);
    if (bits & 8u)
        put_delta(w, &r->delta_down, r->n);
}

size_t td_sweep_pack_size(const td_sweep_result *r)
{
    writer w = {NULL, 0, 0, false};
    pack(r, &w);
    return w.pos;
}

td_status td_sweep_pack(const td_sweep_result *r, void *buf, size_t size, td_error *err)
{
    writer w = {buf, size, 0, false};
    pack(r, &w);
    if (w.overflow)
        return td_fail(err, TD_ERR_INVALID, "a packed sweep of %d values needs %zu bytes, %zu given", r->n,
                       td_sweep_pack_size(r), size);
    return TD_OK;
}

td_status td_sweep_unpack(const void *buf, size_t size, td_sweep_result *r, td_error *err)
{
    memset(r, 0, sizeof *r);
    reader rd = {buf, size, 0, false};
    uint32_t head[2];
    get(&rd, head, sizeof head);
    if (rd.bad || head[0] != PACK_MAGIC || head[1] != PACK_VERSION)
        return td_fail(err, TD_ERR_INVALID, "not a packed sweep of this version (%zu bytes)", size);
    unsigned char param[TD_SWEEP_PARAM_BYTES] = {0};
    get(&rd, param, sizeof param);
    const bool param_ok = td_sweep_param_unpack(param, &r->param);
    get(&rd, &r->opts, sizeof r->opts);
    int32_t ints[3];
    get(&rd, ints, sizeof ints);
    get(&rd, r->model, sizeof r->model);
    get(&rd, r->compare_model, sizeof r->compare_model);
    get(&rd, &r->sweep_ms, sizeof r->sweep_ms);
    r->model[sizeof r->model - 1] = r->compare_model[sizeof r->compare_model - 1] = '\0';
    const int n = ints[0], points = ints[1];
    const unsigned bits = (unsigned)ints[2];
    /* the branches a sweep can have: up and/or down, compared ones only beside them */
    const bool bits_ok = bits < 16u && (bits & 3u) && ((bits >> 2) == 0 || (bits >> 2) == (bits & 3u));
    if (rd.bad || !param_ok || n < 1 || points < 1 || !bits_ok)
        return td_fail(err, TD_ERR_INVALID, "a packed sweep with an inconsistent header (%zu bytes)", size);
    /* the sizes the header claims must be the buffer's before anything is allocated */
    r->n = n;
    r->points = points;
    r->has_up = bits & 1u;
    r->has_down = bits & 2u;
    r->has_compare = bits & 12u;
    const double per_branch = (double)n * (sizeof(int) * 2 + sizeof(td_regime) + sizeof(long) + 12 * sizeof(double) +
                                           1 + TD_VALIDITY_MAX) +
                              (double)n * points * 2.0 * sizeof(double);
    double need = (double)rd.pos + (double)n * 5 * sizeof(double);
    for (int k = 0; k < 4; k++)
        need += (bits & (1u << k)) ? per_branch : 0.0;
    need += (double)__builtin_popcount(bits >> 2) * (double)n * (3 * sizeof(double) + 1);
    if (need != (double)size)
        return td_fail(err, TD_ERR_INVALID, "a packed sweep of %d values of %d points is %.0f bytes, not %zu", n,
                       points, need, size);
    r->values = malloc((size_t)n * 5 * sizeof *r->values);
    td_sweep_branch *b[4] = {&r->up, &r->down, &r->compare_up, &r->compare_down};
    bool ok = r->values != NULL;
    for (int k = 0; k < 4 && ok; k++)
        if (bits & (1u << k))
            ok = sweep_branch_alloc(b[k], n, points);
    if (ok && (bits & 4u))
        ok = sweep_delta_alloc(&r->delta_up, n);
    if (ok && (bits & 8u))
        ok = sweep_delta_alloc(&r->delta_down, n);
    if (!ok) {
        td_sweep_free(r);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for a sweep of %d values", n);
    }
    r->omega_e = r->values + n;
    r->f_m = r->values + 2 * n;
    r->f_e = r->values + 3 * n;
    r->f_a = r->values + 4 * n;
    get(&rd, r->values, (size_t)n * 5 * sizeof *r->values);
    for (int k = 0; k < 4; k++)
        if (bits & (1u << k))
            get_branch(&rd, b[k], n, points);
    if (bits & 4u)
        get_delta(&rd, &r->delta_up, n);
    if (bits & 8u)
        get_delta(&rd, &r->delta_down, n);
    if (rd.bad || rd.pos != size) {
        td_sweep_free(r);
        return td_fail(err, TD_ERR_INVALID, "a packed sweep that is short or too long (%zu bytes)", size);
    }
    return TD_OK;
}
