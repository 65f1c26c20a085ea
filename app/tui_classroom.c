/* The explorer's classroom keys: the difference view and physical units
 * (the modes themselves are drawn by tui_views.c). */
#include <string.h>

#include "tui_layout.h"

void tui_key_difference(tui *t)
{
    tui_difference_toggle();
    if (!tui_difference_on()) {
        tui_set_message(t, false, "difference off: the curves themselves (d shows the difference)");
        return;
    }
    if (t->view != VIEW_DISPLACEMENT && t->view != VIEW_VELOCITY && t->view != VIEW_ACCELERATION)
        t->view = VIEW_DISPLACEMENT;
    /* the difference is from the conventional run, which the worker makes
     * alongside when the overlay is the conventional model */
    t->overlay = OVERLAY_CONVENTIONAL;
    tui_set_message(t, false, "difference: the model on screen minus the conventional model, on its own scale (d "
                              "again: the curves)");
    if (t->have_cur && !t->cur.have_conv && strcmp(td_model_name(&t->cur.params), "conventional") != 0)
        tui_request_run(t);
}

void tui_key_units(tui *t)
{
    tui_units_toggle();
    if (t->have_cur && t->cur.params.osc_enabled)
        tui_set_message(t, false, "units: the oscillator is dimensionless (no backlash b, no omega_n); u applies to the "
                                  "gear pair");
    else if (tui_units_physical(t))
        tui_set_message(t, false, "units: physical, the DTE in um and its rates in um/s and um/s^2 (u: dimensionless)");
    else
        tui_set_message(t, false, "units: dimensionless, x = DTE/b and v = dx/dt in omega_n t (u: physical)");
}
