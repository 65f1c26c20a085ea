#include "minijson.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *s;
    size_t i;
    int failed;
} parser;

static void skip(parser *p)
{
    while (p->s[p->i] == ' ' || p->s[p->i] == '\n' || p->s[p->i] == '\t' || p->s[p->i] == '\r')
        p->i++;
}

static int parse_value(parser *p, mj_value *out, int depth);

static char *parse_string(parser *p)
{
    if (p->s[p->i] != '"')
        return NULL;
    p->i++;
    size_t cap = 16, n = 0;
    char *buf = malloc(cap);
    if (!buf)
        return NULL;
    while (p->s[p->i] && p->s[p->i] != '"') {
        char c = p->s[p->i++];
        if ((unsigned char)c < 0x20) {
            free(buf);
            return NULL;
        }
        if (c == '\\') {
            char e = p->s[p->i++];
            switch (e) {
            case '"': c = '"'; break;
            case '\\': c = '\\'; break;
            case '/': c = '/'; break;
            case 'n': c = '\n'; break;
            case 't': c = '\t'; break;
            case 'r': c = '\r'; break;
            case 'b': c = '\b'; break;
            case 'f': c = '\f'; break;
            case 'u':
                for (int k = 0; k < 4; k++)
                    if (!isxdigit((unsigned char)p->s[p->i++])) {
                        free(buf);
                        return NULL;
                    }
                c = '?';
                break;
            default: free(buf); return NULL;
            }
        }
        if (n + 2 > cap) {
            cap *= 2;
            char *nb = realloc(buf, cap);
            if (!nb) {
                free(buf);
                return NULL;
            }
            buf = nb;
        }
        buf[n++] = c;
    }
    if (p->s[p->i] != '"') {
        free(buf);
        return NULL;
    }
    p->i++;
    buf[n] = '\0';
    return buf;
}

static int parse_number(parser *p, mj_value *out)
{
    const char *start = p->s + p->i;
    const char *c = start;
    if (*c == '-')
        c++;
    if (*c == '0')
        c++;
    else if (isdigit((unsigned char)*c))
        while (isdigit((unsigned char)*c))
            c++;
    else
        return 0;
    if (*c == '.') {
        c++;
        if (!isdigit((unsigned char)*c))
            return 0;
        while (isdigit((unsigned char)*c))
            c++;
    }
    if (*c == 'e' || *c == 'E') {
        c++;
        if (*c == '+' || *c == '-')
            c++;
        if (!isdigit((unsigned char)*c))
            return 0;
        while (isdigit((unsigned char)*c))
            c++;
    }
    out->type = MJ_NUMBER;
    out->number = strtod(start, NULL);
    p->i += (size_t)(c - start);
    return 1;
}

static int parse_container(parser *p, mj_value *out, int depth, int object)
{
    char close = object ? '}' : ']';
    p->i++;
    out->type = object ? MJ_OBJECT : MJ_ARRAY;
    size_t cap = 0;
    skip(p);
    if (p->s[p->i] == close) {
        p->i++;
        return 1;
    }
    for (;;) {
        skip(p);
        char *key = NULL;
        if (object) {
            key = parse_string(p);
            if (!key)
                return 0;
            skip(p);
            if (p->s[p->i] != ':') {
                free(key);
                return 0;
            }
            p->i++;
        }
        if (out->count == cap) {
            cap = cap ? cap * 2 : 8;
            mj_value *ni = realloc(out->items, cap * sizeof *ni);
            char **nk = object ? realloc(out->keys, cap * sizeof *nk) : NULL;
            if (!ni || (object && !nk)) {
                free(key);
                if (ni)
                    out->items = ni;
                if (nk)
                    out->keys = nk;
                return 0;
            }
            out->items = ni;
            if (object)
                out->keys = nk;
        }
        memset(&out->items[out->count], 0, sizeof out->items[0]);
        if (object)
            out->keys[out->count] = key;
        out->count++;
        skip(p);
        if (!parse_value(p, &out->items[out->count - 1], depth + 1))
            return 0;
        skip(p);
        if (p->s[p->i] == ',') {
            p->i++;
            continue;
        }
        if (p->s[p->i] == close) {
            p->i++;
            return 1;
        }
        return 0;
    }
}

static int parse_value(parser *p, mj_value *out, int depth)
{
    if (depth > 64)
        return 0;
    skip(p);
    const char *s = p->s + p->i;
    switch (*s) {
    case '{': return parse_container(p, out, depth, 1);
    case '[': return parse_container(p, out, depth, 0);
    case '"':
        out->type = MJ_STRING;
        out->string = parse_string(p);
        return out->string != NULL;
    case 't':
        if (strncmp(s, "true", 4) != 0)
            return 0;
        p->i += 4;
        out->type = MJ_BOOL;
        out->number = 1;
        return 1;
    case 'f':
        if (strncmp(s, "false", 5) != 0)
            return 0;
        p->i += 5;
        out->type = MJ_BOOL;
        out->number = 0;
        return 1;
    case 'n':
        if (strncmp(s, "null", 4) != 0)
            return 0;
        p->i += 4;
        out->type = MJ_NULL;
        return 1;
    default: return parse_number(p, out);
    }
}

static void free_inner(mj_value *v)
{
    free(v->string);
    for (size_t i = 0; i < v->count; i++) {
        free_inner(&v->items[i]);
        if (v->keys)
            free(v->keys[i]);
    }
    free(v->items);
    free(v->keys);
}

void mj_free(mj_value *v)
{
    if (!v)
        return;
    free_inner(v);
    free(v);
}

mj_value *mj_parse(const char *text, size_t *error_at)
{
    parser p = {text, 0, 0};
    mj_value *v = calloc(1, sizeof *v);
    if (!v)
        return NULL;
    int ok = parse_value(&p, v, 0);
    skip(&p);
    if (!ok || p.s[p.i] != '\0') {
        if (error_at)
            *error_at = p.i;
        mj_free(v);
        return NULL;
    }
    return v;
}

const mj_value *mj_get(const mj_value *obj, const char *key)
{
    if (!obj || obj->type != MJ_OBJECT)
        return NULL;
    for (size_t i = 0; i < obj->count; i++)
        if (strcmp(obj->keys[i], key) == 0)
            return &obj->items[i];
    return NULL;
}

double mj_num(const mj_value *obj, const char *key)
{
    const mj_value *v = mj_get(obj, key);
    return v && (v->type == MJ_NUMBER || v->type == MJ_BOOL) ? v->number : NAN;
}

const char *mj_str(const mj_value *obj, const char *key)
{
    const mj_value *v = mj_get(obj, key);
    return v && v->type == MJ_STRING ? v->string : NULL;
}
