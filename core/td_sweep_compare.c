/* The film's effect in a compared sweep: the model against the
 * conventional model value by value (docs/model.md section 10.3). The
 * sweep itself (td_sweep.c) runs both; this is what is made of the pair. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "td_sweep.h"
#include "td_sweep_internal.h"

td_status td_sweep_compare_parse(const char *text, td_sweep_compare *c, td_error *err)
{
    if (strcmp(text, "conventional") == 0) {
        *c = TD_SWEEP_COMPARE_CONVENTIONAL;
        return TD_OK;
    }
    return td_fail(err, TD_ERR_INVALID,
                   "'%s': a sweep compares with conventional only (the model without its oil-film terms)", text);
}

void td_sweep_delta_free(td_sweep_delta *d)
{
    free(d->pp_x_percent);
    free(d->regime_changed);
    memset(d, 0, sizeof *d);
}

bool sweep_delta_alloc(td_sweep_delta *d, int n)
{
    memset(d, 0, sizeof *d);
    d->pp_x_percent = malloc((size_t)n * 3 * sizeof *d->pp_x_percent);
    d->regime_changed = malloc((size_t)n * sizeof *d->regime_changed);
    if (!d->pp_x_percent || !d->regime_changed) {
        td_sweep_delta_free(d);
        return false;
    }
    d->mean_x = d->pp_x_percent + n;
    d->settling_periods = d->pp_x_percent + 2 * n;
    return true;
}

bool td_sweep_delta_make(const td_sweep_branch *m, const td_sweep_branch *c, int n, td_sweep_delta *d)
{
    if (!sweep_delta_alloc(d, n))
        return false;
    for (int i = 0; i < n; i++) {
        /* a conventional response without any fluctuation has no relative change */
        d->pp_x_percent[i] = c->pp_x[i] > 0.0 ? 100.0 * (m->pp_x[i] / c->pp_x[i] - 1.0) : NAN;
        d->mean_x[i] = m->mean_x[i] - c->mean_x[i];
        d->settling_periods[i] =
            m->settling[i] >= 0 && c->settling[i] >= 0 ? (double)(m->settling[i] - c->settling[i]) : NAN;
        d->regime_changed[i] = m->period[i] != c->period[i] || m->regime[i] != c->regime[i];
    }
    return true;
}
