/* The explorer's parameter pane: the preset keys, edited in place with the
 * same validation as a preset file, and presets loaded and saved. */
#include <stdarg.h>
#include <stdio.h>
#include <sys/stat.h>
#include <string.h>

#include "cli.h"
#include "td_preset.h"
#include "tui.h"

int tui_param_count(void)
{
    size_t n;
    td_param_keys(&n);
    return (int)n;
}

const td_param_key *tui_param_key(int i)
{
    size_t n;
    const td_param_key *k = td_param_keys(&n);
    return i >= 0 && (size_t)i < n ? &k[i] : NULL;
}

void tui_set_message(tui *t, bool error, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->message, sizeof t->message, fmt, ap);
    va_end(ap);
    t->message_error = error;
    t->message_sticky = false;
}

void tui_set_note(tui *t, const char *fmt, ...)
{
    if (t->message_sticky)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->message, sizeof t->message, fmt, ap);
    va_end(ap);
    t->message_error = false;
}

bool tui_same_params(const td_params *a, const td_params *b)
{
    size_t n;
    const td_param_key *k = td_param_keys(&n);
    for (size_t i = 0; i < n; i++)
        if (td_param_get(a, &k[i]) != td_param_get(b, &k[i]))
            return false;
    return true;
}

void tui_model_label(const td_params *p, char *buf, size_t size)
{
    const char *name = td_model_name(p);
    if (strcmp(name, "custom") != 0) {
        snprintf(buf, size, "%s", name);
        return;
    }
    /* two of the three switches (one or three have names of their own) */
    snprintf(buf, size, "custom %s%s%s%s%s", p->film_stiffness ? "S" : "",
             p->film_stiffness && (p->normal_damping || p->tangential_damping) ? "+" : "", p->normal_damping ? "N" : "",
             p->normal_damping && p->tangential_damping ? "+" : "", p->tangential_damping ? "T" : "");
}

void tui_model_tag(const td_params *p, char *buf, size_t size)
{
    const char *name = td_model_name(p);
    if (strcmp(name, "custom") != 0) {
        snprintf(buf, size, "%s", name);
        return;
    }
    snprintf(buf, size, "custom%s%s%s", p->film_stiffness ? "-stiffness" : "", p->normal_damping ? "-normal" : "",
             p->tangential_damping ? "-tangential" : "");
}

bool tui_params_dirty(const tui *t)
{
    return !tui_same_params(&t->params, &t->saved);
}

/* A new value for key k, checked like a preset (range, relations, the gear
 * pair): refused with the reason, the old value kept. */
static bool apply_value(tui *t, const td_param_key *k, double v)
{
    td_params q = t->params;
    td_param_set(&q, k, v);
    td_error err;
    if (td_preset_validate(&q, NULL, &err) != TD_OK) {
        char old[64];
        td_param_format(&t->params, k, old, sizeof old);
        tui_set_message(t, true, "%s: refused, kept %s: %s", k->key, old, err.msg);
        return false;
    }
    t->params = q;
    char now[64];
    td_param_format(&t->params, k, now, sizeof now);
    tui_set_message(t, false, "[%s] %s = %s", k->section, k->key, now);
    tui_request_run(t);
    return true;
}

void tui_param_activate(tui *t)
{
    const td_param_key *k = tui_param_key(t->cursor);
    if (!k)
        return;
    double v = td_param_get(&t->params, k);
    if (k->type == TD_KEY_BOOL) {
        apply_value(t, k, v != 0.0 ? 0.0 : 1.0);
        return;
    }
    if (k->type == TD_KEY_ENUM) {
        int n = 0;
        while (k->choices[n])
            n++;
        /* NOLINTNEXTLINE(clang-analyzer-core.DivideZero): every enum key has choices (td_params.c) */
        apply_value(t, k, (double)(((int)v + 1) % n));
        return;
    }
    t->prompt = PROMPT_EDIT;
    td_param_format(&t->params, k, t->input, sizeof t->input);
    t->input_len = (int)strlen(t->input);
}

void tui_param_accept(tui *t)
{
    const td_param_key *k = tui_param_key(t->cursor);
    t->prompt = PROMPT_NONE;
    if (!k)
        return;
    double v;
    td_error err;
    if (td_param_parse(k, t->input, &v, &err) != TD_OK) {
        char old[64];
        td_param_format(&t->params, k, old, sizeof old);
        tui_set_message(t, true, "%s = '%s' refused, kept %s: %s", k->key, t->input, old, err.msg);
        return;
    }
    apply_value(t, k, v);
}

void tui_preset_save(tui *t, const char *path)
{
    td_error err;
    if (!path[0]) {
        tui_set_message(t, true, "save: no file name given; nothing written");
        return;
    }
    if (td_preset_write(path, &t->params, "saved from the tribodyn explorer", &err) != TD_OK) {
        tui_set_message(t, true, "save: %s", err.msg);
        return;
    }
    t->saved = t->params;
    snprintf(t->saved_path, sizeof t->saved_path, "%s", path);
    snprintf(t->preset_path, sizeof t->preset_path, "%s", path);
    snprintf(t->preset_label, sizeof t->preset_label, "%s", path);
    tui_set_message(t, false, "saved %s", path);
}

void tui_preset_load(tui *t, const char *name)
{
    /* a name finds a preset as --preset does (rattle: presets/rattle.ini) */
    char resolved[1100];
    const char *path = cli_resolve_preset(name, resolved, sizeof resolved);
    if (!path[0]) {
        tui_set_message(t, true, "load: no name given; Tab lists the presets (nothing changed)");
        return;
    }
    td_params q;
    td_error err;
    td_preset_origin origin;
    /* td_preset_load waits a moment for a FIFO's writer: the screen would freeze meanwhile */
    struct stat fst;
    if (stat(path, &fst) == 0 && S_ISFIFO(fst.st_mode)) {
        tui_set_message(t, true, "load: %s is a FIFO; the explorer loads preset files (nothing changed)", path);
        return;
    }
    if (td_preset_origin_init(&origin) != TD_OK) {
        tui_set_message(t, true, "load: out of memory");
        return;
    }
    td_status st = td_preset_load(path, &q, &origin, &err);
    if (st == TD_OK)
        st = td_preset_validate(&q, &origin, &err);
    td_preset_origin_free(&origin);
    if (st != TD_OK) {
        tui_set_message(t, true, "load: %s (nothing changed)", err.msg);
        return;
    }
    t->params = t->saved = q;
    snprintf(t->preset_path, sizeof t->preset_path, "%s", path);
    snprintf(t->preset_label, sizeof t->preset_label, "%s", path);
    tui_set_message(t, false, "loaded %s", path);
    tui_param_cursor_to_mode(t);
    tui_request_run(t);
}

void tui_param_cursor_to_mode(tui *t)
{
    if (!t->params.osc_enabled) {
        /* a gear preset after an oscillator one: back to the gear sections */
        if (strcmp(tui_param_key(t->cursor)->section, "oscillator") == 0)
            t->cursor = t->scroll = 0;
        return;
    }
    for (int i = 0; i < tui_param_count(); i++)
        if (strcmp(tui_param_key(i)->section, "oscillator") == 0) {
            t->cursor = i;
            t->scroll = 1 << 20; /* the pane then scrolls the section's header to its top */
            return;
        }
}

void tui_param_search(tui *t, const char *text)
{
    int n = tui_param_count();
    for (int k = 1; k <= n && text[0]; k++) {
        int i = (t->cursor + k) % n;
        const td_param_key *key = tui_param_key(i);
        if (strstr(key->key, text) || strstr(key->section, text)) {
            t->cursor = i;
            char value[64];
            td_param_format(&t->params, key, value, sizeof value);
            /* (in the map view with a map, Enter runs the map's cell) */
            tui_set_note(t, "[%s] %s = %s%s", key->section, key->key, value,
                            t->view == VIEW_MAP && t->have_map ? "" : " (Enter edits)");
            return;
        }
    }
    tui_set_message(t, true, "no key matches '%s'", text);
}
