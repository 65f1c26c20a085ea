/* The enhanced model (oil film stiffness, normal and tangential damping) at
 * the paper's Table 1, through libtribodyn: build the model, integrate it
 * from rest, print the period and the peak-to-peak DTE of the steady state.
 * Usage: enhanced_table1 [PRESET.ini]   (default: the built-in Table 1) */
#include <stdio.h>

#include <tribodyn/tribodyn.h>

int main(int argc, char **argv)
{
    td_params p;
    td_error err;
    td_params_default(&p); /* the paper's Table 1 */
    if (argc > 1 && td_preset_load(argv[1], &p, NULL, &err) != TD_OK) {
        fprintf(stderr, "enhanced_table1: %s\n", err.msg);
        return 1;
    }
    if (td_model_select(&p, "enhanced", &err) != TD_OK) {
        fprintf(stderr, "enhanced_table1: %s\n", err.msg);
        return 1;
    }
    /* the oil-film table is built here (NULL: no cache; under a second) */
    td_model m;
    if (td_model_build(&m, &p, NULL, NULL, &err) != TD_OK) {
        fprintf(stderr, "enhanced_table1: %s\n", err.msg);
        return 1;
    }
    td_run_result r;
    td_status st = td_model_run(&m, &r, NULL, &err);
    if (st == TD_OK) {
        /* x is the DTE over the half backlash b */
        printf("model %s, %d mesh periods\n", td_model_name(&m.params), m.params.periods);
        printf("period %d\n", r.steady.period);
        printf("p-p %.5f (x = DTE / b), %.4f um\n", r.steady.pp_x, r.steady.pp_x * m.params.backlash_um);
        if (!r.valid)
            printf("not physical: %s\n", r.validity);
        td_run_result_free(&r);
    } else {
        fprintf(stderr, "enhanced_table1: %s\n", err.msg);
    }
    td_model_free(&m);
    return st == TD_OK ? 0 : 1;
}
