#include "td_pipeline.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static const struct {
    const char *name;
    bool film_stiffness, normal_damping, tangential_damping;
} models[] = {
    {"conventional", false, false, false},
    {"stiffness", true, false, false},
    {"normal", false, true, false},
    {"tangential", false, false, true},
    {"enhanced", true, true, true},
};

const char *td_model_name(const td_params *p)
{
    if (p->osc_enabled)
        return "oscillator";
    for (size_t i = 0; i < sizeof models / sizeof models[0]; i++)
        if (models[i].film_stiffness == p->film_stiffness &&
            models[i].normal_damping == p->normal_damping &&
            models[i].tangential_damping == p->tangential_damping)
            return models[i].name;
    return "custom";
}

td_status td_model_select(td_params *p, const char *name, td_error *err)
{
    for (size_t i = 0; i < sizeof models / sizeof models[0]; i++)
        if (strcmp(models[i].name, name) == 0) {
            p->film_stiffness = models[i].film_stiffness;
            p->normal_damping = models[i].normal_damping;
            p->tangential_damping = models[i].tangential_damping;
            return TD_OK;
        }
    return td_fail(err, TD_ERR_INVALID,
                   "unknown model '%s'; expected conventional, stiffness, normal, tangential or enhanced",
                   name);
}


void td_model_free(td_model *m)
{
    td_path_free(&m->path);
    td_cycle_free(&m->cycle);
    if (m->has_film)
        td_film_table_free(&m->film);
    m->has_film = false;
}

td_status td_model_build(td_model *m, const td_params *p, td_film_cache *cache, const td_progress *progress,
                         td_error *err)
{
    double t0 = td_now_ms();
    memset(m, 0, sizeof *m);
    m->params = *p;
    td_status st = td_params_check_relations(p, err);
    if (st == TD_OK)
        st = td_gear_init(&m->gear, p, err);
    if (st != TD_OK)
        return st;
    if ((st = td_path_build(&m->path, &m->gear, p, err)) != TD_OK)
        return st;
    if (p->osc_enabled) {
        /* The gear sections are not used; gear and path are still built
         * (0.2 ms) so that whatever displays them reads valid data. */
        td_scaling_oscillator(&m->scaling, p);
        if ((st = td_cycle_oscillator(&m->cycle, p, TD_OSCILLATOR_NODES, err)) != TD_OK) {
            td_model_free(m);
            return st;
        }
        m->build_ms = td_now_ms() - t0;
        return TD_OK;
    }
    td_scaling_init(&m->scaling, &m->gear, &m->path, p);
    if ((st = td_scaling_check(&m->scaling, p, err)) != TD_OK) {
        td_model_free(m);
        return st;
    }
    if (p->film_stiffness || p->normal_damping || p->tangential_damping) {
        if (cache)
            st = td_film_cache_get(cache, &m->gear, &m->path, p, progress, &m->film, &m->film_origin, m->film_note,
                                   sizeof m->film_note, err);
        else {
            st = td_film_table_build(&m->film, &m->gear, &m->path, p, progress, err);
            m->film_origin = TD_FILM_BUILT;
        }
        if (st != TD_OK) {
            td_model_free(m);
            return st;
        }
        m->has_film = true;
        st = td_cycle_enhanced(&m->cycle, &m->gear, &m->path, &m->film, &m->scaling, p, TD_CYCLE_NODES, err);
    } else {
        st = td_cycle_conventional(&m->cycle, &m->gear, &m->path, &m->scaling, TD_CYCLE_NODES, err);
    }
    if (st != TD_OK) {
        td_model_free(m);
        return st;
    }
    m->build_ms = td_now_ms() - t0;
    return TD_OK;
}

bool td_model_validity(const td_model *m, double min_x, double max_x, char *why, size_t size)
{
    if (size)
        why[0] = '\0';
    if (m->params.osc_enabled)
        return true;
    const td_gear *g = &m->gear;
    const double b = m->scaling.backlash_m;
    /* the thinner tooth at its pitch circle: the one that gives first */
    double s0 = td_gear_tooth_thickness(g, 0, g->r_pitch_m[0]), s1 = td_gear_tooth_thickness(g, 1, g->r_pitch_m[1]);
    const double s = s0 < s1 ? s0 : s1;
    /* the teeth deflect by x - 1 (drive side) or -1 - x (back side) half backlashes */
    const double drive = (max_x - 1.0) * b, back = (-1.0 - min_x) * b;
    const double defl = drive > back ? drive : back;
    if (defl > TD_DEFLECTION_MAX_FRACTION * s) {
        snprintf(why, size,
                 "the teeth would deflect by %.4g um on the %s side (x = %.4g b), %.3g %% of the tooth thickness "
                 "at the pitch circle (%.4g mm); beyond %.0f %% no gear material stays elastic and the linear mesh "
                 "stiffness of Eq. (7) does not hold",
                 defl * 1e6, drive > back ? "drive" : "back", drive > back ? max_x : min_x, 100.0 * defl / s, s * 1e3,
                 100.0 * TD_DEFLECTION_MAX_FRACTION);
        return false;
    }
    const double dte = fmax(fabs(min_x), fabs(max_x)) * b;
    if (dte > s) {
        snprintf(why, size,
                 "the DTE reaches %.4g um (x = %.4g b), more than the tooth thickness at the pitch circle (%.4g mm): "
                 "the backlash (operating.backlash_um = %g) is wider than a tooth",
                 dte * 1e6, fabs(min_x) > fabs(max_x) ? min_x : max_x, s * 1e3, m->params.backlash_um);
        return false;
    }
    return true;
}

void td_model_blame(const td_model *m, td_error *err)
{
    if (!err || (err->code != TD_ERR_SOLVER && err->code != TD_ERR_NOCONV))
        return;
    char why[256];
    const char *key = td_scaling_suspect(&m->scaling, &m->params, why, sizeof why);
    size_t n = strlen(err->msg);
    snprintf(err->msg + n, sizeof err->msg - n, "; the likeliest cause: %s", why);
    td_error_blame(err, key);
}

td_status td_model_run(const td_model *m, td_run_result *r, const td_progress *progress, td_error *err)
{
    memset(r, 0, sizeof *r);
    td_run_opts o;
    td_run_opts_default(&o, &m->params);
    td_status st = td_dynamics_run(&m->cycle, &m->scaling, &o, &r->rec, progress, err);
    if (st == TD_OK && (st = td_analyse(&r->rec, m->params.steady_periods, &r->steady, err)) != TD_OK)
        td_record_free(&r->rec);
    if (st != TD_OK)
        td_model_blame(m, err);
    else
        r->valid = td_model_validity(m, r->steady.min_x, r->steady.max_x, r->validity, sizeof r->validity);
    return st;
}

void td_run_result_free(td_run_result *r)
{
    td_record_free(&r->rec);
}
