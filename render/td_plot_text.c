/* The label markup (see td_plot.h): parsed into runs of UTF-8 text, each at
 * a script depth (size) and baseline shift, then measured and shown with
 * Cairo's toy text API. Labels are short, so the parse lives on the stack
 * and is simply redone for each measure and draw. */
#include "td_plot_internal.h"

#include <math.h>
#include <string.h>

#define MAX_RUNS 64
#define MAX_BYTES 1024
#define MAX_DEPTH 3

/* size of a script relative to its parent, and the shifts in parent sizes */
#define SCRIPT_SCALE 0.7
#define SUP_RAISE 0.38
#define SUB_DROP 0.17

static const char font_family[] = "DejaVu Sans";

typedef struct {
    int start;    /* into pool, NUL-terminated */
    int depth;    /* 0 = base size */
    double shift; /* baseline raise in units of the base size */
} run;

typedef struct {
    run runs[MAX_RUNS];
    int nruns;
    char pool[MAX_BYTES + MAX_RUNS + 8];
    int used;
    bool full;
} markup;

typedef struct {
    const char *name, *utf8, *plain;
} command;

/* operators keep the space after them ("a \\times b"); letters glue to the
 * next word ("\\mu m" is "μm") */
static bool is_operator(const command *c)
{
    static const char *const ops[] = {"cdot", "times", "pm", "approx", "le", "ge", "minus"};
    for (size_t i = 0; i < sizeof ops / sizeof ops[0]; i++)
        if (strcmp(c->name, ops[i]) == 0)
            return true;
    return false;
}

static const command commands[] = {
    {"alpha", "\xce\xb1", "alpha"},    {"beta", "\xce\xb2", "beta"},       {"gamma", "\xce\xb3", "gamma"},
    {"delta", "\xce\xb4", "delta"},    {"epsilon", "\xce\xb5", "epsilon"}, {"zeta", "\xce\xb6", "zeta"},
    {"eta", "\xce\xb7", "eta"},        {"theta", "\xce\xb8", "theta"},     {"kappa", "\xce\xba", "kappa"},
    {"lambda", "\xce\xbb", "lambda"},  {"mu", "\xce\xbc", "mu"},            {"nu", "\xce\xbd", "nu"},
    {"xi", "\xce\xbe", "xi"},          {"pi", "\xcf\x80", "pi"},           {"rho", "\xcf\x81", "rho"},
    {"sigma", "\xcf\x83", "sigma"},    {"tau", "\xcf\x84", "tau"},         {"phi", "\xcf\x86", "phi"},
    {"chi", "\xcf\x87", "chi"},        {"psi", "\xcf\x88", "psi"},         {"omega", "\xcf\x89", "omega"},
    {"Gamma", "\xce\x93", "Gamma"},    {"Delta", "\xce\x94", "Delta"},     {"Theta", "\xce\x98", "Theta"},
    {"Lambda", "\xce\x9b", "Lambda"},  {"Sigma", "\xce\xa3", "Sigma"},     {"Phi", "\xce\xa6", "Phi"},
    {"Psi", "\xce\xa8", "Psi"},        {"Omega", "\xce\xa9", "Omega"},     {"cdot", "\xc2\xb7", "_"},
    {"times", "\xc3\x97", "x"},        {"deg", "\xc2\xb0", "deg"},         {"pm", "\xc2\xb1", "pm"},
    {"infty", "\xe2\x88\x9e", "inf"},  {"partial", "\xe2\x88\x82", "d"},   {"approx", "\xe2\x89\x88", "approx"},
    {"le", "\xe2\x89\xa4", "le"},      {"ge", "\xe2\x89\xa5", "ge"},       {"minus", "\xe2\x88\x92", "-"},
};

static const command *find_command(const char *name, size_t n)
{
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strlen(commands[i].name) == n && memcmp(commands[i].name, name, n) == 0)
            return &commands[i];
    return NULL;
}

static bool is_letter(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

/* Length of the valid UTF-8 sequence at s, or 0 when it is not one (so that
 * Cairo, which rejects invalid UTF-8 by failing the whole context, never
 * sees it). */
static int utf8_len(const unsigned char *s)
{
    unsigned char c = s[0];
    if (c < 0x80)
        return 1;
    int n;
    unsigned char lo = 0x80, hi = 0xbf;
    if (c >= 0xc2 && c <= 0xdf)
        n = 2;
    else if (c >= 0xe0 && c <= 0xef) {
        n = 3;
        if (c == 0xe0)
            lo = 0xa0;
        if (c == 0xed)
            hi = 0x9f; /* no surrogates */
    } else if (c >= 0xf0 && c <= 0xf4) {
        n = 4;
        if (c == 0xf0)
            lo = 0x90;
        if (c == 0xf4)
            hi = 0x8f;
    } else
        return 0;
    if (s[1] < lo || s[1] > hi)
        return 0;
    for (int i = 2; i < n; i++)
        if (s[i] < 0x80 || s[i] > 0xbf)
            return 0;
    return n;
}

/* As in TeX, the space ending a letter command goes when a letter follows
 * ("\mu m" is "μm", a unit); unlike TeX it stays before anything else
 * ("\omega = 3"), after operators ("a \times b") and after an unknown
 * command (shown as written). */
static int space_eaten(const command *cmd, const char *after)
{
    return cmd && !is_operator(cmd) && after[0] == ' ' && is_letter(after[1]) ? 1 : 0;
}

/* ---- parsing into runs ---- */

typedef struct {
    const char *s;
    markup *m;
    int groups; /* open braces: bounded, so that "{{{{..." cannot exhaust the stack */
} parser;

static void emit(markup *m, const char *bytes, int n, int depth, double shift)
{
    if (m->full || n <= 0)
        return;
    run *r = m->nruns > 0 ? &m->runs[m->nruns - 1] : NULL;
    if (!r || r->depth != depth || r->shift != shift) {
        if (m->nruns == MAX_RUNS || m->used + 1 > (int)sizeof m->pool) {
            m->full = true;
            return;
        }
        if (r)
            m->pool[m->used++] = '\0';
        r = &m->runs[m->nruns++];
        r->start = m->used;
        r->depth = depth;
        r->shift = shift;
    }
    if (m->used + n > MAX_BYTES + m->nruns) {
        m->full = true; /* the text is truncated at a whole character */
        return;
    }
    memcpy(m->pool + m->used, bytes, (size_t)n);
    m->used += n;
}

static void parse_seq(parser *p, int depth, double shift, bool in_group);

/* One character, escape or command at p->s (plain text, or a script
 * without braces). */
static void parse_atom(parser *p, int depth, double shift)
{
    const char *s = p->s;
    if (*s == '\\') {
        char c = s[1];
        if (c == '\\' || c == '_' || c == '^' || c == '{' || c == '}') {
            emit(p->m, &s[1], 1, depth, shift);
            p->s += 2;
            return;
        }
        if (is_letter(c)) {
            size_t n = 0;
            while (is_letter(s[1 + n]))
                n++;
            const command *cmd = find_command(s + 1, n);
            if (cmd)
                emit(p->m, cmd->utf8, (int)strlen(cmd->utf8), depth, shift);
            else
                emit(p->m, s, (int)n + 1, depth, shift); /* shown as written: a typo stays visible */
            p->s += 1 + n + space_eaten(cmd, s + 1 + n);
            return;
        }
        emit(p->m, "\\", 1, depth, shift);
        p->s += 1;
        return;
    }
    int n = utf8_len((const unsigned char *)s);
    if (n == 0) {
        emit(p->m, "?", 1, depth, shift);
        p->s += 1;
    } else {
        emit(p->m, s, n, depth, shift);
        p->s += n;
    }
}

static void parse_script(parser *p, int depth, double shift, bool sup)
{
    double parent = pow(SCRIPT_SCALE, depth);
    int d = depth < MAX_DEPTH ? depth + 1 : depth;
    double sh = shift + (sup ? SUP_RAISE : -SUB_DROP) * parent;
    if (*p->s == '{' && p->groups < 16) {
        p->s++;
        p->groups++;
        parse_seq(p, d, sh, true);
        p->groups--;
    } else
        parse_atom(p, d, sh);
}

static void parse_seq(parser *p, int depth, double shift, bool in_group)
{
    while (*p->s) {
        char c = *p->s;
        if (c == '}') {
            if (in_group) {
                p->s++;
                return;
            }
            emit(p->m, "}", 1, depth, shift);
            p->s++;
        } else if (c == '{') {
            p->s++;
            if (p->groups < 16) {
                p->groups++;
                parse_seq(p, depth, shift, true);
                p->groups--;
            }
        } else if ((c == '_' || c == '^') && p->s[1] && p->s[1] != '}') {
            p->s++;
            parse_script(p, depth, shift, c == '^');
        } else
            parse_atom(p, depth, shift);
    }
}

static void parse(const char *text, markup *m)
{
    m->nruns = 0;
    m->used = 0;
    m->full = false;
    if (!text)
        return;
    parser p = {text, m, 0};
    parse_seq(&p, 0, 0.0, false);
    if (m->nruns > 0)
        m->pool[m->used] = '\0';
}

/* ---- measuring and drawing ---- */

static void select_font(cairo_t *cr, double size, bool bold)
{
    cairo_select_font_face(cr, font_family, CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
}

/* td_plot_text_bounds hangs a plot_ink on the context: every text drawn
 * then adds its ink, in device space, to it */
static const cairo_user_data_key_t ink_key;

void plot_ink_begin(cairo_t *cr, plot_ink *ink)
{
    ink->any = false;
    ink->box[0] = ink->box[1] = ink->box[2] = ink->box[3] = 0;
    cairo_set_user_data(cr, &ink_key, ink, NULL);
}

void plot_ink_end(cairo_t *cr)
{
    cairo_set_user_data(cr, &ink_key, NULL, NULL);
}

static void ink_add(cairo_t *cr, const cairo_text_extents_t *te, double x, double y)
{
    plot_ink *ink = cairo_get_user_data(cr, &ink_key);
    if (!ink || !(te->width > 0 && te->height > 0))
        return;
    double cx[4] = {x + te->x_bearing, x + te->x_bearing + te->width, x + te->x_bearing,
                    x + te->x_bearing + te->width};
    double cy[4] = {y + te->y_bearing, y + te->y_bearing, y + te->y_bearing + te->height,
                    y + te->y_bearing + te->height};
    for (int i = 0; i < 4; i++) {
        double dx = cx[i], dy = cy[i];
        cairo_user_to_device(cr, &dx, &dy);
        if (!isfinite(dx) || !isfinite(dy))
            continue;
        if (!ink->any) {
            ink->box[0] = ink->box[2] = dx;
            ink->box[1] = ink->box[3] = dy;
            ink->any = true;
        } else {
            ink->box[0] = fmin(ink->box[0], dx);
            ink->box[1] = fmin(ink->box[1], dy);
            ink->box[2] = fmax(ink->box[2], dx);
            ink->box[3] = fmax(ink->box[3], dy);
        }
    }
}

static bool usable_size(double size_pt)
{
    return isfinite(size_pt) && size_pt > 0.01 && size_pt < 1e4;
}

/* Advances and ink of each run; returns the total advance. */
static double layout(cairo_t *cr, const markup *m, double size, bool bold, double *adv, td_text_extent *e)
{
    double x = 0, top = 0, bottom = 0;
    bool ink = false;
    for (int i = 0; i < m->nruns; i++) {
        const run *r = &m->runs[i];
        double rs = size * pow(SCRIPT_SCALE, r->depth);
        select_font(cr, rs, bold);
        cairo_text_extents_t te;
        cairo_text_extents(cr, m->pool + r->start, &te);
        adv[i] = isfinite(te.x_advance) ? te.x_advance : 0;
        if (te.width > 0 && te.height > 0 && isfinite(te.y_bearing)) {
            double raise = r->shift * size;
            double t = -te.y_bearing + raise, b = te.y_bearing + te.height - raise;
            if (!ink || t > top)
                top = t;
            if (!ink || b > bottom)
                bottom = b;
            ink = true;
        }
        x += adv[i];
    }
    e->width = x;
    e->ascent = ink && top > 0 ? top : 0;
    e->descent = ink && bottom > 0 ? bottom : 0;
    return x;
}

static void measure(cairo_t *cr, const char *markup_text, double size_pt, bool bold, td_text_extent *e)
{
    e->width = e->ascent = e->descent = 0;
    if (!cr || !markup_text || !*markup_text || !usable_size(size_pt))
        return;
    markup m;
    parse(markup_text, &m);
    double adv[MAX_RUNS];
    cairo_save(cr);
    layout(cr, &m, size_pt, bold, adv, e);
    cairo_restore(cr);
}

void td_text_measure(cairo_t *cr, const char *markup_text, double size_pt, td_text_extent *e)
{
    measure(cr, markup_text, size_pt, false, e);
}

void plot_text_measure_bold(cairo_t *cr, const char *markup_text, double size_pt, td_text_extent *e)
{
    measure(cr, markup_text, size_pt, true, e);
}

static void draw(cairo_t *cr, const char *markup_text, double size_pt, double x, double y, double angle_rad,
                 double halign, td_text_valign valign, bool bold)
{
    if (!cr || !markup_text || !*markup_text || !usable_size(size_pt) || !isfinite(x) || !isfinite(y))
        return;
    if (!isfinite(angle_rad))
        angle_rad = 0;
    if (!isfinite(halign))
        halign = 0;
    markup m;
    parse(markup_text, &m);
    if (m.nruns == 0)
        return;
    double adv[MAX_RUNS];
    td_text_extent e;
    cairo_save(cr);
    layout(cr, &m, size_pt, bold, adv, &e);
    double base;
    switch (valign) {
    case TD_TEXT_TOP: base = e.ascent; break;
    case TD_TEXT_MIDDLE: base = (e.ascent - e.descent) / 2; break;
    case TD_TEXT_BOTTOM: base = -e.descent; break;
    case TD_TEXT_BASELINE:
    default: base = 0; break;
    }
    cairo_translate(cr, x, y);
    if (angle_rad != 0)
        cairo_rotate(cr, angle_rad);
    double pen = -halign * e.width;
    for (int i = 0; i < m.nruns; i++) {
        const run *r = &m.runs[i];
        select_font(cr, size_pt * pow(SCRIPT_SCALE, r->depth), bold);
        double by = base - r->shift * size_pt;
        if (cairo_get_user_data(cr, &ink_key)) {
            cairo_text_extents_t te;
            cairo_text_extents(cr, m.pool + r->start, &te);
            ink_add(cr, &te, pen, by);
        }
        cairo_move_to(cr, pen, by);
        cairo_show_text(cr, m.pool + r->start);
        pen += adv[i];
    }
    cairo_new_path(cr);
    cairo_restore(cr);
}

void td_text_draw(cairo_t *cr, const char *markup_text, double size_pt, double x, double y, double angle_rad,
                  double halign, td_text_valign valign)
{
    draw(cr, markup_text, size_pt, x, y, angle_rad, halign, valign, false);
}

void plot_text_draw_bold(cairo_t *cr, const char *markup_text, double size_pt, double x, double y,
                         double halign, td_text_valign valign)
{
    draw(cr, markup_text, size_pt, x, y, 0, halign, valign, true);
}

/* ---- flattened text ---- */

void td_text_utf8(const char *markup_text, char *buf, size_t size)
{
    if (!buf || size == 0)
        return;
    buf[0] = '\0';
    markup m;
    parse(markup_text, &m);
    size_t n = 0;
    double prev = 0;
    for (int i = 0; i < m.nruns && n + 1 < size; i++) {
        const run *r = &m.runs[i];
        if (r->shift != prev && r->shift != 0 && n + 2 < size)
            buf[n++] = r->shift > prev ? '^' : '_';
        prev = r->shift;
        const char *t = m.pool + r->start;
        size_t len = strlen(t);
        /* whole characters only */
        while (n + len + 1 > size && len > 0) {
            len--;
            while (len > 0 && ((unsigned char)t[len] & 0xc0) == 0x80)
                len--;
        }
        memcpy(buf + n, t, len);
        n += len;
    }
    buf[n] = '\0';
}

/* ---- plain names for CSV columns ---- */

typedef struct {
    char *buf;
    size_t size, n;
} sink;

static void put_char(sink *k, char c)
{
    if (c == '_' && (k->n == 0 || k->buf[k->n - 1] == '_'))
        return; /* no leading or doubled separators */
    if (k->n + 1 < k->size)
        k->buf[k->n++] = c;
}

static void put_str(sink *k, const char *s)
{
    for (; *s; s++)
        put_char(k, *s);
}

void td_text_plain(const char *markup_text, char *buf, size_t size)
{
    if (!buf || size == 0)
        return;
    buf[0] = '\0';
    if (!markup_text)
        return;
    sink k = {buf, size, 0};
    int parens = 0; /* inside (), \mu is the micro of a unit: "h (\mu m)" -> "h_um" */
    for (const char *s = markup_text; *s;) {
        unsigned char c = (unsigned char)*s;
        if (c == '(')
            parens++;
        else if (c == ')' && parens > 0)
            parens--;
        if (c == '\\') {
            char d = s[1];
            if (is_letter(d)) {
                size_t n = 0;
                while (is_letter(s[1 + n]))
                    n++;
                const command *cmd = find_command(s + 1, n);
                if (cmd && parens > 0 && strcmp(cmd->name, "mu") == 0)
                    put_char(&k, 'u');
                else if (cmd)
                    put_str(&k, cmd->plain);
                else
                    for (size_t i = 0; i < n; i++)
                        put_char(&k, s[1 + i]);
                s += 1 + n + space_eaten(cmd, s + 1 + n);
            } else {
                if (d == '_')
                    put_char(&k, '_');
                s += d ? 2 : 1;
            }
        } else if (c == '_') { /* NOLINT(bugprone-branch-clone): '_' stays; the last branch maps the rest to it */
            put_char(&k, '_');
            s++;
        } else if (c == '/') {
            put_str(&k, "_per_");
            s++;
        } else if (c == '%') {
            put_str(&k, "_pct");
            s++;
        } else if (c == '^' || c == '{' || c == '}') {
            s++; /* x^2 -> x2, m^{-1} -> m-1 */
        } else if ((c >= '0' && c <= '9') || is_letter((char)c) || c == '.' || c == '-') {
            put_char(&k, (char)c);
            s++;
        } else if (c >= 0x80) {
            int n = utf8_len((const unsigned char *)s);
            /* the few non-ASCII characters a label is likely to hold directly */
            if (n == 2 && (unsigned char)s[0] == 0xc2 && (unsigned char)s[1] == 0xb0)
                put_str(&k, "deg");
            else if (n == 2 && (((unsigned char)s[0] == 0xce && (unsigned char)s[1] == 0xbc) ||
                               ((unsigned char)s[0] == 0xc2 && (unsigned char)s[1] == 0xb5)))
                put_str(&k, parens > 0 ? "u" : "mu");
            else
                put_char(&k, '_');
            s += n > 0 ? n : 1;
        } else {
            put_char(&k, '_'); /* spaces, brackets, commas, quotes */
            s++;
        }
    }
    while (k.n > 0 && k.buf[k.n - 1] == '_')
        k.n--;
    k.buf[k.n] = '\0';
}
