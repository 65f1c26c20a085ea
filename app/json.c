#include "json.h"

#include <math.h>

void json_init(td_json *j, FILE *f)
{
    j->f = f;
    j->depth = 0;
    j->need_comma[0] = false;
    j->after_key = false;
}

static void before_value(td_json *j)
{
    if (j->after_key) {
        j->after_key = false;
        return;
    }
    if (j->need_comma[j->depth])
        fputc(',', j->f);
    j->need_comma[j->depth] = true;
}

static void open(td_json *j, char c)
{
    before_value(j);
    fputc(c, j->f);
    if (j->depth < TD_JSON_MAX_DEPTH - 1)
        j->depth++;
    j->need_comma[j->depth] = false;
}

static void close_(td_json *j, char c)
{
    if (j->depth > 0)
        j->depth--;
    fputc(c, j->f);
}

void json_begin_object(td_json *j) { open(j, '{'); }
void json_end_object(td_json *j) { close_(j, '}'); }
void json_begin_array(td_json *j) { open(j, '['); }
void json_end_array(td_json *j) { close_(j, ']'); }

static void write_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        switch (*c) {
        case '"': fputs("\\\"", f); break;
        case '\\': fputs("\\\\", f); break;
        case '\n': fputs("\\n", f); break;
        case '\r': fputs("\\r", f); break;
        case '\t': fputs("\\t", f); break;
        default:
            if (*c < 0x20)
                fprintf(f, "\\u%04x", *c);
            else
                fputc(*c, f);
        }
    }
    fputc('"', f);
}

void json_key(td_json *j, const char *key)
{
    if (j->need_comma[j->depth])
        fputc(',', j->f);
    j->need_comma[j->depth] = true;
    write_string(j->f, key);
    fputc(':', j->f);
    j->after_key = true;
}

void json_number(td_json *j, double v)
{
    before_value(j);
    if (!isfinite(v))
        fputs("null", j->f);
    else if (v == 0.0)
        fputs("0", j->f); /* no "-0" */
    else
        fprintf(j->f, "%.12g", v);
}

void json_int(td_json *j, long v)
{
    before_value(j);
    fprintf(j->f, "%ld", v);
}

void json_bool(td_json *j, bool v)
{
    before_value(j);
    fputs(v ? "true" : "false", j->f);
}

void json_null(td_json *j)
{
    before_value(j);
    fputs("null", j->f);
}

void json_string(td_json *j, const char *s)
{
    before_value(j);
    write_string(j->f, s);
}

void json_kv_number(td_json *j, const char *key, double v)
{
    json_key(j, key);
    json_number(j, v);
}

void json_kv_int(td_json *j, const char *key, long v)
{
    json_key(j, key);
    json_int(j, v);
}

void json_kv_bool(td_json *j, const char *key, bool v)
{
    json_key(j, key);
    json_bool(j, v);
}

void json_kv_string(td_json *j, const char *key, const char *s)
{
    json_key(j, key);
    json_string(j, s);
}

void json_kv_numbers(td_json *j, const char *key, const double *v, int n)
{
    json_key(j, key);
    json_begin_array(j);
    for (int i = 0; i < n; i++)
        json_number(j, v[i]);
    json_end_array(j);
}

void json_finish(td_json *j)
{
    fputc('\n', j->f); /* flushed, and checked, when the command ends (main.c) */
}
