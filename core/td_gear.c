#include "td_gear.h"

#include <math.h>
#include <stdio.h>

double td_involute(double a)
{
    return tan(a) - a;
}

/* Solves inv(a) = y for a in (0, pi/2) by Newton's method; d inv/da = tan^2 a. */
static double inverse_involute(double y)
{
    double a = cbrt(3.0 * y); /* inv(a) ~ a^3/3 for small a */
    for (int it = 0; it < 60; it++) {
        double t = tan(a);
        double step = (t - a - y) / (t * t);
        a -= step;
        if (a <= 0.0)
            a = 1e-6;
        if (fabs(step) < 1e-15)
            break;
    }
    return a;
}

double td_gear_tooth_thickness(const td_gear *g, int i, double r_m)
{
    double rb = g->r_base_m[i];
    if (r_m < rb)
        r_m = rb; /* the involute starts at the base circle */
    double ax = acos(rb / r_m);
    double half_angle = M_PI / (2.0 * g->teeth[i]) +
                        2.0 * g->profile_shift[i] * tan(g->pressure_angle_rad) / g->teeth[i] +
                        td_involute(g->pressure_angle_rad) - td_involute(ax);
    return 2.0 * r_m * half_angle;
}

/* Rack coordinates: xi along the datum line, eta away from the gear centre,
 * the datum at radius r + x m. The tip rounding's centre C sits rho above the
 * tip line and rho from the flank xi = pi m/4 - eta tan(alpha). At generating
 * angle phi (gear turned by phi, rack moved by -r phi) the rack touches the
 * gear at the point whose normal passes through the pitch point I = (r phi, -x m):
 * P = C - rho (I - C)/|I - C|. From phi0 = xi_c / r (P on the tip line: the
 * root circle) to phi1 (P where the rounding meets the flank: the form circle). */
static void rack_tip_centre(const td_gear *g, double *xi_c, double *eta_c)
{
    double m = g->module_m, a = g->pressure_angle_rad, rho = g->rack_tip_radius_m;
    *eta_c = -g->rack_dedendum_m + rho;
    *xi_c = M_PI * m / 4.0 + (rho - *eta_c * sin(a)) / cos(a);
}

void td_gear_fillet_point(const td_gear *g, int i, double t, double *r_m, double *angle_rad)
{
    double xi_c, eta_c;
    rack_tip_centre(g, &xi_c, &eta_c);
    double r = g->r_pitch_m[i], xm = g->profile_shift[i] * g->module_m, rho = g->rack_tip_radius_m;
    double phi0 = xi_c / r;
    double phi1 = (xi_c + (-xm - eta_c) / tan(g->pressure_angle_rad)) / r;
    double phi = phi0 + t * (phi1 - phi0);
    double ix = r * phi - xi_c, iy = -xm - eta_c, len = hypot(ix, iy);
    double xi_p = xi_c - rho * ix / len, eta_p = eta_c - rho * iy / len;
    double X = xi_p - r * phi, Y = r + xm + eta_p;
    double xg = X * cos(phi) + Y * sin(phi), yg = -X * sin(phi) + Y * cos(phi);
    *r_m = hypot(xg, yg);
    *angle_rad = atan2(xg, yg);
}

static td_status blame(td_error *err, const char *key, const char *fmt, double a, double b)
{
    td_fail(err, TD_ERR_GEOMETRY, fmt, a, b);
    td_error_blame(err, key);
    return TD_ERR_GEOMETRY;
}

td_status td_gear_init(td_gear *g, const td_params *p, td_error *err)
{
    static const char *const name[2] = {"pinion", "gear"};
    static const char *const teeth_key[2] = {"gear.teeth_pinion", "gear.teeth_gear"};
    static const char *const shift_key[2] = {"gear.profile_shift_pinion", "gear.profile_shift_gear"};

    g->teeth[0] = p->teeth_pinion;
    g->teeth[1] = p->teeth_gear;
    g->module_m = p->module_mm * 1e-3;
    g->pressure_angle_rad = p->pressure_angle_deg * M_PI / 180.0;
    g->profile_shift[0] = p->profile_shift_pinion;
    g->profile_shift[1] = p->profile_shift_gear;
    g->face_width_m = p->face_width_mm * 1e-3;
    g->rack_dedendum_m = p->dedendum_coefficient * p->module_mm * 1e-3;
    g->rack_tip_radius_m = p->root_radius_coefficient * p->module_mm * 1e-3;

    const double m = g->module_m, alpha = g->pressure_angle_rad;
    const double ha = p->addendum_coefficient, hf = p->dedendum_coefficient;
    const double rho = p->root_radius_coefficient;

    /* the rack's tip rounding must fit in its tip land */
    double rho_max = (M_PI / 4.0 - hf * tan(alpha)) * cos(alpha) / (1.0 - sin(alpha));
    if (rho_max <= 0.0) {
        /* no root radius fits (not even 0): the advice is about the keys that did it */
        td_fail(err, TD_ERR_GEOMETRY,
                "[gear] dedendum_coefficient = %g is too deep for pressure_angle_deg = %g: the basic rack's "
                "tooth comes to a point before its tip, leaving no tip land for any root radius (h_fP tan(alpha) "
                "must be below pi/4: a dedendum_coefficient below %.4g at this pressure angle, or a smaller "
                "pressure angle for this dedendum)",
                hf, p->pressure_angle_deg, M_PI / 4.0 / tan(alpha));
        td_error_blame(err, "gear.dedendum_coefficient");
        return TD_ERR_GEOMETRY;
    }
    if (rho > rho_max)
        return blame(err, "gear.root_radius_coefficient",
                     "[gear] root_radius_coefficient = %g does not fit the basic rack's tip: at "
                     "most %.4g for this pressure angle and dedendum",
                     rho, rho_max);

    double inv_w = td_involute(alpha) + 2.0 * tan(alpha) * (g->profile_shift[0] + g->profile_shift[1]) /
                                            (g->teeth[0] + g->teeth[1]);
    g->working_angle_rad = inverse_involute(inv_w);
    for (int i = 0; i < 2; i++) {
        double x = g->profile_shift[i];
        g->r_pitch_m[i] = 0.5 * g->teeth[i] * m;
        g->r_base_m[i] = g->r_pitch_m[i] * cos(alpha);
        g->r_tip_m[i] = g->r_pitch_m[i] + (ha + x) * m;
        g->r_root_m[i] = g->r_pitch_m[i] - (hf - x) * m;
        /* The rack's straight flank ends (tip rounding starts) at depth
         * d_L below the generating pitch line; it generates the involute
         * point d_L / sin(alpha) from the pitch point along the generating
         * line, towards the base-circle tangent point. */
        double d_l = (hf - x - rho * (1.0 - sin(alpha))) * m;
        double from_n = g->r_pitch_m[i] * sin(alpha) - d_l / sin(alpha);
        if (from_n < 0.0) {
            double zmin = 2.0 * (hf - x - rho * (1.0 - sin(alpha))) / (sin(alpha) * sin(alpha));
            td_fail(err, TD_ERR_GEOMETRY,
                    "the %s is undercut: %d teeth with profile shift %g need at least %.1f teeth "
                    "(or a larger profile shift) at this pressure angle",
                    name[i], g->teeth[i], x, zmin);
            td_error_blame(err, from_n < 0.0 && x == 0.0 ? teeth_key[i] : shift_key[i]);
            return TD_ERR_GEOMETRY;
        }
        g->r_form_m[i] = hypot(g->r_base_m[i], from_n);
        double xi_c, eta_c;
        rack_tip_centre(g, &xi_c, &eta_c);
        g->root_half_angle_rad[i] = xi_c / g->r_pitch_m[i];
    }
    g->center_distance_m = (g->r_pitch_m[0] + g->r_pitch_m[1]) * cos(alpha) / cos(g->working_angle_rad);
    g->n1n2_m = g->center_distance_m * sin(g->working_angle_rad);
    g->base_pitch_m = M_PI * m * cos(alpha);

    for (int i = 0; i < 2; i++) {
        double s_tip = td_gear_tooth_thickness(g, i, g->r_tip_m[i]);
        if (s_tip <= 0.0) {
            td_fail(err, TD_ERR_GEOMETRY,
                    "the %s teeth are pointed (tip thickness %.3g mm): reduce the addendum or "
                    "the profile shift",
                    name[i], s_tip * 1e3);
            td_error_blame(err, shift_key[i]);
            return TD_ERR_GEOMETRY;
        }
        double clearance = g->center_distance_m - g->r_tip_m[i] - g->r_root_m[1 - i];
        if (clearance < 0.0) {
            td_fail(err, TD_ERR_GEOMETRY,
                    "the %s tip runs into the %s root (clearance %.3g mm): the dedendum "
                    "coefficient must exceed the addendum coefficient",
                    name[i], name[1 - i], clearance * 1e3);
            td_error_blame(err, "gear.dedendum_coefficient");
            return TD_ERR_GEOMETRY;
        }
    }

    const double bore[2] = {p->bore_radius_pinion_mm * 1e-3, p->bore_radius_gear_mm * 1e-3};
    static const char *const bore_key[2] = {"gear.bore_radius_pinion_mm", "gear.bore_radius_gear_mm"};
    for (int i = 0; i < 2; i++)
        if (bore[i] >= g->r_root_m[i]) {
            /* both ways out: the bore is often left at its default while the module or teeth shrank */
            td_fail(err, TD_ERR_GEOMETRY,
                    "the %s bore radius %.4g mm reaches the root circle (%.4g mm): set %s below %.4g mm, or make "
                    "the %s larger (gear.module_mm, its number of teeth)",
                    name[i], bore[i] * 1e3, g->r_root_m[i] * 1e3, bore_key[i], g->r_root_m[i] * 1e3, name[i]);
            td_error_blame(err, bore_key[i]);
            return TD_ERR_GEOMETRY;
        }

    g->s_e_m = sqrt(g->r_tip_m[0] * g->r_tip_m[0] - g->r_base_m[0] * g->r_base_m[0]);
    g->s_a_m = g->n1n2_m - sqrt(g->r_tip_m[1] * g->r_tip_m[1] - g->r_base_m[1] * g->r_base_m[1]);
    g->s_p_m = g->r_base_m[0] * tan(g->working_angle_rad);
    g->s_d_m = g->s_e_m - g->base_pitch_m;
    g->s_b_m = g->s_a_m + g->base_pitch_m;
    g->contact_ratio = (g->s_e_m - g->s_a_m) / g->base_pitch_m;

    /* Tip interference: each tip must meet the mate on its generated
     * involute, above the form circle. */
    double form_from_n1 = sqrt(g->r_form_m[0] * g->r_form_m[0] - g->r_base_m[0] * g->r_base_m[0]);
    double form_from_n2 = sqrt(g->r_form_m[1] * g->r_form_m[1] - g->r_base_m[1] * g->r_base_m[1]);
    if (g->s_a_m < form_from_n1) {
        td_fail(err, TD_ERR_GEOMETRY,
                "tip interference: the gear tip meets the pinion below its involute (%.3f mm "
                "from N1, the involute starts at %.3f mm); use more pinion teeth, a positive "
                "pinion profile shift or a smaller addendum",
                g->s_a_m * 1e3, form_from_n1 * 1e3);
        td_error_blame(err, "gear.teeth_pinion");
        return TD_ERR_GEOMETRY;
    }
    if (g->n1n2_m - g->s_e_m < form_from_n2) {
        td_fail(err, TD_ERR_GEOMETRY,
                "tip interference: the pinion tip meets the gear below its involute (%.3f mm "
                "from N2, the involute starts at %.3f mm); use more gear teeth or a smaller addendum",
                (g->n1n2_m - g->s_e_m) * 1e3, form_from_n2 * 1e3);
        td_error_blame(err, "gear.teeth_gear");
        return TD_ERR_GEOMETRY;
    }
    if (g->contact_ratio < 1.0)
        return blame(err, "gear.addendum_coefficient",
                     "contact ratio %.4f is below 1: the next tooth pair would engage only after "
                     "the current one has left (path of contact %.3f base pitches); raise the "
                     "addendum coefficient or the number of teeth",
                     g->contact_ratio, g->contact_ratio);
    if (g->contact_ratio >= TD_MAX_PAIRS)
        return blame(err, "gear.addendum_coefficient",
                     "contact ratio %.3f is %g or more: tribodyn follows at most 4 pairs in contact",
                     g->contact_ratio, (double)TD_MAX_PAIRS);

    g->omega_rad_s[0] = p->speed_pinion_rpm * 2.0 * M_PI / 60.0;
    g->omega_rad_s[1] = g->omega_rad_s[0] * g->teeth[0] / g->teeth[1];
    g->roll_speed_m_s = g->r_base_m[0] * g->omega_rad_s[0];
    g->mesh_frequency_hz = g->teeth[0] * p->speed_pinion_rpm / 60.0;
    g->mesh_period_s = 1.0 / g->mesh_frequency_hz;

    const double inertia_given[2] = {p->inertia_pinion_kg_m2, p->inertia_gear_kg_m2};
    for (int i = 0; i < 2; i++) {
        double r = g->r_pitch_m[i];
        g->inertia_kg_m2[i] = inertia_given[i] > 0.0
                                  ? inertia_given[i]
                                  : 0.5 * p->gear_density_kg_m3 * M_PI * r * r * r * r * g->face_width_m;
    }
    double ip = g->inertia_kg_m2[0], ig = g->inertia_kg_m2[1];
    double rp = g->r_base_m[0], rg = g->r_base_m[1];
    g->equivalent_mass_kg = ip * ig / (ip * rg * rg + ig * rp * rp);
    g->mesh_force_n = p->torque_pinion_nm / rp;
    return TD_OK;
}

void td_gear_kinematics(const td_gear *g, double s_m, td_kinematics *k)
{
    k->rho_m[0] = s_m;
    k->rho_m[1] = g->n1n2_m - s_m;
    k->radius_m = k->rho_m[0] * k->rho_m[1] / (k->rho_m[0] + k->rho_m[1]);
    for (int i = 0; i < 2; i++) {
        k->u_m_s[i] = g->omega_rad_s[i] * k->rho_m[i];
        k->arm_m[i] = k->rho_m[i];
        k->r_contact_m[i] = hypot(g->r_base_m[i], k->rho_m[i]);
    }
    k->u_entrain_m_s = 0.5 * (k->u_m_s[0] + k->u_m_s[1]);
    k->u_slide_m_s = k->u_m_s[0] - k->u_m_s[1];
    k->slide_roll = k->u_slide_m_s / k->u_entrain_m_s;
    double ip = g->inertia_kg_m2[0], ig = g->inertia_kg_m2[1];
    double rp = g->r_base_m[0], rg = g->r_base_m[1];
    k->mu = tan(g->working_angle_rad) * (k->arm_m[0] * rp * ig + k->arm_m[1] * rg * ip) /
            (ip * rg * rg + ig * rp * rp);
}

int td_gear_pairs_at_phase(const td_gear *g, double phase, double s_m[TD_MAX_PAIRS])
{
    double frac = phase - floor(phase);
    int n = 0;
    for (int j = 0; j < TD_MAX_PAIRS; j++) {
        double s = g->s_a_m + (frac + j) * g->base_pitch_m;
        if (s > g->s_e_m)
            break;
        s_m[n++] = s;
    }
    return n;
}

int td_gear_path_breaks(const td_gear *g, double *s_m, int max)
{
    const double tiny = 1e-12 * g->base_pitch_m;
    int n = 0;
    for (int j = 1; j <= TD_MAX_PAIRS; j++) {
        double cand[2] = {g->s_a_m + j * g->base_pitch_m, g->s_e_m - j * g->base_pitch_m};
        for (int c = 0; c < 2; c++) {
            double s = cand[c];
            if (s <= g->s_a_m + tiny || s >= g->s_e_m - tiny)
                continue;
            int dup = 0;
            for (int q = 0; q < n; q++)
                if (fabs(s_m[q] - s) < tiny)
                    dup = 1;
            if (!dup && n < max)
                s_m[n++] = s;
        }
    }
    for (int a = 1; a < n; a++) /* insertion sort: n is tiny */
        for (int b = a; b > 0 && s_m[b] < s_m[b - 1]; b--) {
            double t = s_m[b];
            s_m[b] = s_m[b - 1];
            s_m[b - 1] = t;
        }
    return n;
}
