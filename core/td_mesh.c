#include "td_mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Young's modulus from the equivalent modulus of two equal materials,
 * E' = E / (1 - nu^2). */
static double young_modulus(const td_params *p)
{
    return p->reduced_modulus_gpa * 1e9 * (1.0 - p->poisson_ratio * p->poisson_ratio);
}

/* Half angle subtended by the tooth at radius r, from the centre line. */
static double half_angle(const td_gear *g, int i, double r)
{
    return td_gear_tooth_thickness(g, i, r) / (2.0 * r);
}

void td_ishikawa_tooth_build(const td_gear *g, int i, td_ishikawa_tooth *t)
{
    double rf = g->r_root_m[i], r_form = g->r_form_m[i], ra = g->r_tip_m[i];
    double b_form = half_angle(g, i, r_form), b_tip = half_angle(g, i, ra);
    t->s_f_m = 2.0 * r_form * sin(b_form);
    t->h_r_m = r_form * cos(b_form) - rf;
    t->s_tip_m = 2.0 * ra * sin(b_tip);
    t->h_tip_m = ra * cos(b_tip) - rf;
    /* straight flanks through the form-circle and tip corners, extended */
    t->h_i_m = t->h_r_m + (t->h_tip_m - t->h_r_m) * t->s_f_m / (t->s_f_m - t->s_tip_m);
}

double td_ishikawa_tooth_compliance(const td_gear *g, int i, const td_ishikawa_tooth *t,
                                    double e_pa, double nu, double r_contact_m,
                                    td_ishikawa_terms *terms)
{
    const double b = g->face_width_m, sf = t->s_f_m, hr = t->h_r_m, hi = t->h_i_m;
    double beta = half_angle(g, i, r_contact_m);
    double alpha_x = acos(g->r_base_m[i] / r_contact_m);
    double w = alpha_x - beta;
    /* the load slides along its line to the centre line: same moment */
    double hx = r_contact_m * (cos(beta) - sin(beta) * tan(w)) - g->r_root_m[i];
    if (hx < 0.0)
        hx = 0.0;
    double c2 = cos(w) * cos(w);
    double ebs3 = e_pa * b * sf * sf * sf;
    td_ishikawa_terms tm = {0};
    if (hx <= hr) {
        /* load within the rectangle: a uniform cantilever of length h_x */
        tm.bending_rect = 4.0 * c2 * hx * hx * hx / ebs3;
        tm.shear = 2.0 * (1.0 + nu) * c2 * hx / (e_pa * b * sf);
    } else {
        double q = (hi - hx) / (hi - hr);
        tm.bending_rect = 12.0 * c2 * (hx * hr * (hx - hr) + hr * hr * hr / 3.0) / ebs3;
        tm.bending_trap = 6.0 * c2 * pow(hi - hr, 3) * (q * (4.0 - q) - 2.0 * log(q) - 3.0) / ebs3;
        tm.shear = 2.0 * (1.0 + nu) * c2 * (hr + (hi - hr) * log((hi - hr) / (hi - hx))) / (e_pa * b * sf);
    }
    tm.foundation = 24.0 * c2 * hx * hx / (M_PI * e_pa * b * sf * sf);
    tm.load_angle_rad = w;
    tm.load_height_m = hx;
    if (terms)
        *terms = tm;
    return tm.bending_rect + tm.bending_trap + tm.shear + tm.foundation;
}

static double ishikawa_pair(const td_gear *g, const td_params *p, double s)
{
    double e = young_modulus(p), nu = p->poisson_ratio;
    td_kinematics k;
    td_gear_kinematics(g, s, &k);
    double compliance = 4.0 * (1.0 - nu * nu) / (M_PI * e * g->face_width_m); /* contact, once per pair */
    for (int i = 0; i < 2; i++) {
        td_ishikawa_tooth t;
        td_ishikawa_tooth_build(g, i, &t);
        compliance += td_ishikawa_tooth_compliance(g, i, &t, e, nu, k.r_contact_m[i], NULL);
    }
    return 1.0 / compliance;
}

void td_iso6336_stiffness(const td_gear *g, const td_params *p, td_iso6336 *out)
{
    static const double c[9] = {0.04723, 0.15551, 0.25791, -0.00635, -0.11654,
                                -0.00193, -0.24188, 0.00529, 0.00182};
    double z1 = g->teeth[0], z2 = g->teeth[1], x1 = g->profile_shift[0], x2 = g->profile_shift[1];
    out->q_prime = c[0] + c[1] / z1 + c[2] / z2 + c[3] * x1 + c[4] * x1 / z1 + c[5] * x2 +
                   c[6] * x2 / z2 + c[7] * x1 * x1 + c[8] * x2 * x2;
    out->c_th = 1.0 / out->q_prime;
    out->c_m = 0.8; /* ISO's value for solid discs */
    out->c_r = 1.0; /* solid gear blanks */
    out->c_b = (1.0 + 0.5 * (1.2 - p->dedendum_coefficient)) *
               (1.0 - 0.02 * (20.0 - p->pressure_angle_deg));
    double c_prime = out->c_th * out->c_m * out->c_r * out->c_b; /* N/(mm um), spur: cos(beta) = 1 */
    /* below 100 N/mm of line load ISO reduces c' by (F_t/b / 100)^0.25 */
    double ft_per_b = p->torque_pinion_nm / g->r_pitch_m[0] / p->face_width_mm;
    if (ft_per_b < 100.0)
        c_prime *= pow(ft_per_b / 100.0, 0.25);
    double c_gamma = c_prime * (0.75 * g->contact_ratio + 0.25);
    /* N/(mm um) times face width in mm = N/um = 1e6 N/m */
    out->c_prime_n_per_m = c_prime * p->face_width_mm * 1e6;
    out->c_gamma_n_per_m = c_gamma * p->face_width_mm * 1e6;
}

/* ISO gives two numbers, not a curve. Along the path we use a parabola in
 * the roll position, largest (= c') at mid-path, scaled so that the mean of
 * the summed stiffness over a cycle equals c_gamma_alpha:
 * k(xi) = c' [1 - a (2 xi/eps - 1)^2], mean = c' eps (1 - a/3). */
static double iso6336_pair(const td_gear *g, const td_params *p, double s)
{
    td_iso6336 iso;
    td_iso6336_stiffness(g, p, &iso);
    double eps = g->contact_ratio;
    double a = 3.0 * (1.0 - iso.c_gamma_n_per_m / (iso.c_prime_n_per_m * eps));
    double xi = (s - g->s_a_m) / g->base_pitch_m;
    double u = 2.0 * xi / eps - 1.0;
    return iso.c_prime_n_per_m * (1.0 - a * u * u);
}

/* ---- potential energy ---- */

static const double gl16_x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                 0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                 0.9445750230732326, 0.9894009349916499};
static const double gl16_w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                 0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                 0.0622535239386479, 0.0271524594117541};

typedef struct {
    double u, y, du; /* height above the root chord, half thickness, d(height)/d(parameter) */
} profile_point;

/* Fillet (t in [0, 1]) or involute (t: radius from r_form to r_top) point. */
static profile_point fillet_at(const td_gear *g, int i, double t, double base)
{
    const double h = 1e-6;
    double r, a, r2, a2;
    td_gear_fillet_point(g, i, t, &r, &a);
    td_gear_fillet_point(g, i, t + h, &r2, &a2);
    profile_point q = {r * cos(a) - base, r * sin(a), (r2 * cos(a2) - r * cos(a)) / h};
    return q;
}

static profile_point involute_at(const td_gear *g, int i, double r, double base)
{
    const double h = 1e-9;
    double b = half_angle(g, i, r), b2 = half_angle(g, i, r + h);
    profile_point q = {r * cos(b) - base, r * sin(b), ((r + h) * cos(b2) - r * cos(b)) / h};
    return q;
}

double td_potential_tooth_compliance(const td_gear *g, const td_params *p, int i, double r_contact_m,
                                     td_potential_terms *terms)
{
    const double nu = p->poisson_ratio, e = young_modulus(p), gm = e / (2.0 * (1.0 + nu));
    const double b = g->face_width_m;
    const double theta_f = g->root_half_angle_rad[i], rf = g->r_root_m[i];
    const double base = rf * cos(theta_f); /* the root chord: the beam is clamped there */
    double beta = half_angle(g, i, r_contact_m);
    double w = acos(g->r_base_m[i] / r_contact_m) - beta;
    double d = r_contact_m * cos(beta) - base;                           /* contact height */
    double hx = r_contact_m * (cos(beta) - sin(beta) * tan(w)) - base;  /* load line meets the centre line */
    double cw = cos(w), sw = sin(w);

    /* U = int M^2/(2EI) + 1.2 V^2/(2GA) + N^2/(2EA) over the tooth up to the
     * contact height, M = F cos(w) (h_x - u), V = F cos(w), N = F sin(w) */
    double bend = 0.0, shear = 0.0, axial = 0.0;
    double r_form = g->r_form_m[i];
    for (int part = 0; part < 2; part++) {
        double lo = part == 0 ? 0.0 : r_form, hi = part == 0 ? 1.0 : r_contact_m;
        double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
        for (int k = 0; k < 16; k++) {
            double x = k < 8 ? -gl16_x[7 - k] : gl16_x[k - 8];
            double wt = k < 8 ? gl16_w[7 - k] : gl16_w[k - 8];
            double t = mid + half * x;
            profile_point q = part == 0 ? fillet_at(g, i, t, base) : involute_at(g, i, t, base);
            double area = 2.0 * q.y * b, inertia = pow(2.0 * q.y, 3) * b / 12.0;
            double arm = hx - q.u;
            double dl = wt * half * q.du;
            bend += dl * cw * cw * arm * arm / (e * inertia);
            shear += dl * 1.2 * cw * cw / (gm * area);
            axial += dl * sw * sw / (e * area);
        }
    }
    (void)d;

    /* Sainsot, Velex & Duverger (2004): fillet-foundation deflection */
    static const double coef[4][6] = {
        {-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045},
        {60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086},
        {-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236},
        {-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904},
    };
    double bore = (i == 0 ? p->bore_radius_pinion_mm : p->bore_radius_gear_mm) * 1e-3;
    double hfi = rf / bore, xs[4];
    for (int k = 0; k < 4; k++)
        xs[k] = coef[k][0] / (theta_f * theta_f) + coef[k][1] * hfi * hfi + coef[k][2] * hfi / theta_f +
                coef[k][3] / theta_f + coef[k][4] * hfi + coef[k][5];
    double sf = 2.0 * rf * sin(theta_f), uf = hx;
    double found = cw * cw / (e * b) *
                   (xs[0] * (uf / sf) * (uf / sf) + xs[1] * (uf / sf) + xs[2] * (1.0 + xs[3] * tan(w) * tan(w)));
    if (terms) {
        terms->bending = bend;
        terms->shear = shear;
        terms->axial = axial;
        terms->foundation = found;
        terms->load_angle_rad = w;
        terms->load_height_m = hx;
        terms->contact_height_m = d;
        for (int k = 0; k < 4; k++)
            terms->sainsot[k] = xs[k];
    }
    return bend + shear + axial + found;
}

static double potential_pair(const td_gear *g, const td_params *p, double s)
{
    double e = young_modulus(p), nu = p->poisson_ratio;
    td_kinematics k;
    td_gear_kinematics(g, s, &k);
    double compliance = 4.0 * (1.0 - nu * nu) / (M_PI * e * g->face_width_m); /* Hertz, Yang & Sun */
    for (int i = 0; i < 2; i++)
        compliance += td_potential_tooth_compliance(g, p, i, k.r_contact_m[i], NULL);
    return 1.0 / compliance;
}

double td_mesh_pair_stiffness(const td_gear *g, const td_params *p, td_stiffness_model model,
                              double s_m)
{
    switch (model) {
    case TD_STIFFNESS_ISHIKAWA: return ishikawa_pair(g, p, s_m);
    case TD_STIFFNESS_ISO6336: return iso6336_pair(g, p, s_m);
    case TD_STIFFNESS_POTENTIAL: return potential_pair(g, p, s_m);
    }
    return NAN;
}

double td_mesh_mean_stiffness(const td_gear *g, const td_params *p, td_stiffness_model model)
{
    /* (1/pb) * integral over A..E of the pair stiffness: each pair spends
     * the whole path once per cycle-length of roll. 5-point Gauss-Legendre
     * on 32 panels. */
    static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                0.9061798459386640};
    static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                0.4786286704993665, 0.2369268850561891};
    const int panels = 32;
    double a = g->s_a_m, h = (g->s_e_m - g->s_a_m) / panels, sum = 0.0;
    for (int k = 0; k < panels; k++) {
        double mid = a + (k + 0.5) * h;
        for (int q = 0; q < 5; q++)
            sum += w[q] * td_mesh_pair_stiffness(g, p, model, mid + 0.5 * h * x[q]);
    }
    return sum * 0.5 * h / g->base_pitch_m;
}

void td_path_free(td_path *path)
{
    td_pwgrid_free(&path->grid);
    free(path->pairs);
    free(path->k_g);
    path->pairs = NULL;
    path->k_g = NULL;
}

double td_path_eval(const td_path *path, const double *field, const double *slope, int zone,
                    double s_m)
{
    return td_pwgrid_eval(&path->grid, field, slope, zone, s_m);
}

td_status td_path_build(td_path *path, const td_gear *g, const td_params *p, td_error *err)
{
    memset(path, 0, sizeof *path);
    double edges[TD_PW_MAX_ZONES + 1];
    edges[0] = g->s_a_m;
    int nb = td_gear_path_breaks(g, edges + 1, TD_PW_MAX_ZONES - 1);
    edges[nb + 1] = g->s_e_m;
    td_status st = td_pwgrid_init(&path->grid, nb + 1, edges, p->path_positions, err);
    if (st != TD_OK)
        return st;
    int n = path->grid.nodes;
    path->pairs = malloc((size_t)n * sizeof *path->pairs);
    path->k_g = malloc((size_t)n * 8 * sizeof *path->k_g); /* one block for the 8 double fields */
    if (!path->pairs || !path->k_g) {
        td_path_free(path);
        return td_fail(err, TD_ERR_NOMEM, "out of memory for the path table (%d positions)", n);
    }
    path->load_n = path->k_g + n;
    path->c_g = path->k_g + 2 * n;
    path->mu = path->k_g + 3 * n;
    path->dk_g = path->k_g + 4 * n;
    path->dload_n = path->k_g + 5 * n;
    path->dc_g = path->k_g + 6 * n;
    path->dmu = path->k_g + 7 * n;

    const double pb = g->base_pitch_m, w_total = g->mesh_force_n;
    const double tiny = 1e-9 * pb;
    for (int z = 0; z < path->grid.zones; z++) {
        /* partners of a pair in this zone: offsets j pb that stay on the path
         * (judged at the zone middle, so end nodes take the zone's side) */
        double mid = 0.5 * (path->grid.edge[z] + path->grid.edge[z + 1]);
        int offsets[2 * TD_MAX_PAIRS], no = 0;
        for (int j = -TD_MAX_PAIRS; j <= TD_MAX_PAIRS; j++) {
            double s = mid + j * pb;
            if (j != 0 && s >= g->s_a_m - tiny && s <= g->s_e_m + tiny)
                offsets[no++] = j;
        }
        for (int i = path->grid.first[z]; i < path->grid.first[z + 1]; i++) {
            double s = path->grid.x[i];
            double k_self = td_mesh_pair_stiffness(g, p, p->mesh_stiffness, s);
            double k_sum = k_self;
            for (int q = 0; q < no; q++) {
                /* cppcheck-suppress uninitvar ; offsets[0 .. no-1] were set above */
                double sp = s + offsets[q] * pb;
                sp = fmin(fmax(sp, g->s_a_m), g->s_e_m);
                k_sum += td_mesh_pair_stiffness(g, p, p->mesh_stiffness, sp);
            }
            td_kinematics kin;
            td_gear_kinematics(g, s, &kin);
            path->pairs[i] = no + 1;
            path->k_g[i] = k_self;
            path->load_n[i] = w_total * k_self / k_sum;
            /* c_g of the whole mesh from Eq. (12), shared like the load */
            path->c_g[i] = 2.0 * p->mesh_damping_ratio * sqrt(k_sum * g->equivalent_mass_kg) * k_self / k_sum;
            path->mu[i] = kin.mu;
        }
    }
    td_pwgrid_slopes(&path->grid, path->k_g, path->dk_g);
    td_pwgrid_slopes(&path->grid, path->load_n, path->dload_n);
    td_pwgrid_slopes(&path->grid, path->c_g, path->dc_g);
    td_pwgrid_slopes(&path->grid, path->mu, path->dmu);

    path->k_mean_n_per_m = td_mesh_mean_stiffness(g, p, p->mesh_stiffness);
    return TD_OK;
}
