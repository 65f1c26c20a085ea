/* The study's analysis parts on disk (td_study_cache.h). */
#include "td_study_cache.h"

#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "td_atomic.h"
#include "td_map_pack.h"
#include "td_sweep_internal.h"

static const char *const part_names[TD_STUDY_PART_COUNT] = {"sweep", "basin", "compare", "map"};

const char *td_study_part_name(td_study_part part)
{
    return part >= 0 && part < TD_STUDY_PART_COUNT ? part_names[part] : "?";
}

/* ---- the key ---- */

typedef struct {
    char *buf;
    size_t len, cap;
    bool oom;
} text;

static void add(text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void add(text *t, const char *fmt, ...)
{
    if (t->oom)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(t->buf + t->len, t->cap - t->len, fmt, ap);
        va_end(ap);
        if (n < 0) {
            t->oom = true;
            return;
        }
        if ((size_t)n < t->cap - t->len) {
            t->len += (size_t)n;
            return;
        }
        char *grown = realloc(t->buf, 2 * t->cap + (size_t)n);
        if (!grown) {
            t->oom = true;
            return;
        }
        t->buf = grown;
        t->cap = 2 * t->cap + (size_t)n;
    }
}

void td_study_cache_sweep_options(const td_sweep_opts *o, char *buf, size_t size)
{
    snprintf(buf, size,
             "direction=%d continuation=%d transient=%d sampled=%d samples=%d lyapunov=%d threads=%d x0=%.17g "
             "v0=%.17g compare=%d",
             (int)o->direction, (int)o->continuation, o->transient_periods, o->sampled_periods,
             o->samples_per_period, (int)o->lyapunov, o->threads, o->x0, o->v0, (int)o->compare);
}

char *td_study_cache_key(td_study_part part, const td_params *p, const char *options)
{
    text t = {malloc(4096), 0, 4096, false};
    if (!t.buf)
        return NULL;
    t.buf[0] = '\0';
    /* cores: a result records the threads it ran on (auto resolved), so a
     * file from another thread count would not be the same bytes */
    add(&t, "tribodyn=%s study-cache=%d film=%d part=%s cores=%d\n%s\n", TD_VERSION, TD_STUDY_CACHE_VERSION,
        TD_FILM_ALGORITHM, td_study_part_name(part), sweep_cores(), options);
    /* Every key of the preset through the preset's own formatting (exact
     * numbers), so that a key added later enters the key by itself. Left
     * out: [output] (the figures' format and dpi, read only when drawing)
     * and solver.cache_max_mb (the cap of this very cache): neither
     * changes a number of any part. */
    size_t n;
    const td_param_key *keys = td_param_keys(&n);
    for (size_t i = 0; i < n; i++) {
        if (strcmp(keys[i].section, "output") == 0 ||
            (strcmp(keys[i].section, "solver") == 0 && strcmp(keys[i].key, "cache_max_mb") == 0))
            continue;
        char value[64];
        td_param_format(p, &keys[i], value, sizeof value);
        add(&t, "%s.%s=%s\n", keys[i].section, keys[i].key, value);
    }
    size_t nl;
    const td_param_list_key *lists = td_param_list_keys(&nl);
    for (size_t i = 0; i < nl; i++) {
        char value[TD_OSC_MAX_HARMONICS * 26 + 8];
        td_param_list_format(p, &lists[i], value, sizeof value);
        add(&t, "%s.%s=%s\n", lists[i].section, lists[i].key, value);
    }
    if (t.oom) {
        free(t.buf);
        return NULL;
    }
    return t.buf;
}

void td_study_cache_path(const td_film_cache *c, td_study_part part, const char *key, char *path, size_t size)
{
    const char *dir = td_film_cache_dir(c);
    if (!dir[0]) {
        path[0] = '\0';
        return;
    }
    snprintf(path, size, "%s/" TD_STUDY_CACHE_PREFIX "%d-%s-%016llx.bin", dir, TD_STUDY_CACHE_VERSION,
             td_study_part_name(part), (unsigned long long)td_fnv_add(TD_FNV_START, key, strlen(key)));
}

/* ---- the file ----
 * magic "TDPART\r\n" (catches text-mode mangling), u32 format version,
 * u32 0x01020304 (byte order), u32 sizeof(double), u32 part, u32 key
 * length, u64 payload length, the key, the payload, and u64 FNV-1a of
 * everything before. */
static const char magic[8] = {'T', 'D', 'P', 'A', 'R', 'T', '\r', '\n'};
static const uint32_t byte_order = 0x01020304u;
enum { HEADER = sizeof magic + 5 * sizeof(uint32_t) + sizeof(uint64_t) };
/* bounds that no sound file comes near: damaged sizes are refused before
 * anything is allocated */
#define KEY_MAX (1u << 20)
#define PAYLOAD_MAX ((uint64_t)1 << 32)

td_status td_study_part_write(const char *path, td_study_part part, const char *key, const void *payload,
                              size_t size, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open_flags(&af, path, TD_ATOMIC_PRIVATE, err);
    if (st != TD_OK)
        return st;
    unsigned char head[HEADER];
    const uint32_t words[5] = {TD_STUDY_CACHE_VERSION, byte_order, sizeof(double), (uint32_t)part,
                               (uint32_t)strlen(key)};
    const uint64_t plen = size;
    memcpy(head, magic, sizeof magic);
    memcpy(head + sizeof magic, words, sizeof words);
    memcpy(head + sizeof magic + sizeof words, &plen, sizeof plen);
    uint64_t sum = td_fnv_add(TD_FNV_START, head, sizeof head);
    sum = td_fnv_add(sum, key, words[4]);
    sum = td_fnv_add(sum, payload, size);
    bool ok = fwrite(head, 1, sizeof head, af.f) == sizeof head && fwrite(key, 1, words[4], af.f) == words[4] &&
              fwrite(payload, 1, size, af.f) == size && fwrite(&sum, 1, sizeof sum, af.f) == sizeof sum;
    if (!ok) {
        td_atomic_abort(&af);
        return td_fail(err, TD_ERR_IO, "cannot write the study cache file %s: %s", path, strerror(errno));
    }
    return td_atomic_commit(&af, err);
}

td_status td_study_part_read(const char *path, td_study_part part, const char *key, void **payload, size_t *size,
                             td_error *err)
{
    *payload = NULL;
    *size = 0;
    FILE *f;
    td_status st = td_film_cache_open_read(path, "study cache", &f, err);
    if (st != TD_OK)
        return st;
    unsigned char head[HEADER];
    uint32_t words[5] = {0};
    uint64_t plen = 0;
    struct stat sb;
    const char *why = NULL;
    if (fread(head, 1, sizeof head, f) != sizeof head) {
        why = "it is truncated";
    } else {
        memcpy(words, head + sizeof magic, sizeof words);
        memcpy(&plen, head + sizeof magic + sizeof words, sizeof plen);
        if (memcmp(head, magic, sizeof magic) != 0)
            why = "it is not a tribodyn study part";
        else if (words[0] != TD_STUDY_CACHE_VERSION)
            why = "it was written by another format version";
        else if (words[1] != byte_order || words[2] != sizeof(double))
            why = "it was written on a machine with another byte order";
        else if (words[3] != (uint32_t)part)
            why = "it holds another part of the study";
        else if (words[4] != strlen(key) || words[4] > KEY_MAX || plen > PAYLOAD_MAX)
            why = words[4] != strlen(key) ? "it holds a part for other inputs" : "its sizes are out of range";
        else if (fstat(fileno(f), &sb) != 0 ||
                 (uint64_t)sb.st_size != sizeof head + (uint64_t)words[4] + plen + sizeof(uint64_t))
            why = "its length does not match the sizes in its header (truncated or damaged)";
    }
    char *k = why ? NULL : malloc((size_t)words[4] + 1);
    unsigned char *data = why ? NULL : malloc(plen ? (size_t)plen : 1);
    if (!why && (!k || !data)) {
        free(k);
        free(data);
        fclose(f);
        return td_fail(err, TD_ERR_NOMEM, "out of memory reading %s", path);
    }
    if (!why) {
        uint64_t sum = 0;
        if (fread(k, 1, words[4], f) != words[4] || fread(data, 1, (size_t)plen, f) != (size_t)plen ||
            fread(&sum, 1, sizeof sum, f) != sizeof sum) {
            why = "it is truncated";
        } else {
            k[words[4]] = '\0';
            uint64_t expect = td_fnv_add(TD_FNV_START, head, sizeof head);
            expect = td_fnv_add(expect, k, words[4]);
            expect = td_fnv_add(expect, data, (size_t)plen);
            if (expect != sum)
                why = "its checksum does not match (the file is damaged)";
            else if (strcmp(k, key) != 0)
                why = "it holds a part for other inputs";
            else if (fgetc(f) != EOF)
                why = "it has trailing data";
        }
    }
    fclose(f);
    free(k);
    if (why) {
        free(data);
        return td_fail(err, TD_ERR_PARSE, "study cache file %s is not usable: %s", path, why);
    }
    *payload = data;
    *size = (size_t)plen;
    return TD_OK;
}

/* ---- the payloads ---- */

typedef struct {
    unsigned char *buf;
    size_t size, pos;
    bool bad;
} buffer;

static void put(buffer *b, const void *p, size_t n)
{
    if (b->bad)
        return;
    if (n > b->size - b->pos) {
        size_t cap = 2 * b->size + n + 256;
        unsigned char *grown = realloc(b->buf, cap);
        if (!grown) {
            b->bad = true;
            return;
        }
        b->buf = grown;
        b->size = cap;
    }
    if (n)
        memcpy(b->buf + b->pos, p, n);
    b->pos += n;
}

static void get(buffer *b, void *p, size_t n)
{
    if (b->bad || n > b->size - b->pos) {
        b->bad = true;
        if (n)
            memset(p, 0, n);
        return;
    }
    if (n)
        memcpy(p, b->buf + b->pos, n);
    b->pos += n;
}

/* A packed sweep with its length before it (a map holds several). */
static void put_sweep(buffer *b, const td_sweep_result *r)
{
    const size_t n = td_sweep_pack_size(r);
    unsigned char *packed = malloc(n ? n : 1);
    if (!packed || td_sweep_pack(r, packed, n, NULL) != TD_OK) {
        free(packed);
        b->bad = true;
        return;
    }
    const uint64_t len = n;
    put(b, &len, sizeof len);
    put(b, packed, n);
    free(packed);
}

static bool get_sweep(buffer *b, td_sweep_result *r)
{
    uint64_t n = 0;
    get(b, &n, sizeof n);
    if (b->bad || n > b->size - b->pos) {
        b->bad = true;
        return false;
    }
    if (td_sweep_unpack(b->buf + b->pos, (size_t)n, r, NULL) != TD_OK) {
        b->bad = true;
        return false;
    }
    b->pos += (size_t)n;
    return true;
}

#define BASIN_MAGIC 0x53424454u /* "TDBS" */
#define MAP_MAGIC 0x4d504454u   /* "TDPM" */

static void pack_basin(buffer *b, const td_basin *bs)
{
    const uint32_t m = BASIN_MAGIC;
    const int32_t ints[3] = {bs->nx, bs->nv, bs->attractors};
    put(b, &m, sizeof m);
    put(b, ints, sizeof ints);
    put(b, &bs->basin_ms, sizeof bs->basin_ms);
    put(b, bs->x0, (size_t)(bs->nx + bs->nv) * sizeof *bs->x0);
    put(b, bs->id, (size_t)bs->nx * (size_t)bs->nv * sizeof *bs->id);
    /* whole structs: padding included, so that the bytes come back as they were */
    put(b, bs->attractor, (size_t)bs->attractors * sizeof *bs->attractor);
}

static bool unpack_basin(buffer *b, td_basin *bs)
{
    memset(bs, 0, sizeof *bs);
    uint32_t m = 0;
    int32_t ints[3] = {0};
    get(b, &m, sizeof m);
    get(b, ints, sizeof ints);
    const int nx = ints[0], nv = ints[1], na = ints[2];
    if (b->bad || m != BASIN_MAGIC || nx < 2 || nv < 2 || nx > 100000 || nv > 100000 ||
        (double)nx * nv > 1e8 || na < 1 || na > nx * nv)
        return false;
    const size_t cells = (size_t)nx * (size_t)nv;
    const double need = (double)b->pos + sizeof bs->basin_ms + (double)(nx + nv) * sizeof(double) +
                        (double)cells * sizeof(int) + (double)na * sizeof(td_attractor);
    if (need != (double)b->size)
        return false;
    bs->x0 = malloc((size_t)(nx + nv) * sizeof *bs->x0);
    bs->id = malloc(cells * sizeof *bs->id);
    bs->attractor = malloc((size_t)na * sizeof *bs->attractor);
    if (!bs->x0 || !bs->id || !bs->attractor) {
        td_basin_free(bs);
        return false;
    }
    bs->nx = nx;
    bs->nv = nv;
    bs->v0 = bs->x0 + nx;
    bs->attractors = na;
    get(b, &bs->basin_ms, sizeof bs->basin_ms);
    get(b, bs->x0, (size_t)(nx + nv) * sizeof *bs->x0);
    get(b, bs->id, cells * sizeof *bs->id);
    get(b, bs->attractor, (size_t)na * sizeof *bs->attractor);
    bool ok = !b->bad && b->pos == b->size;
    for (size_t c = 0; c < cells && ok; c++)
        ok = bs->id[c] >= 0 && bs->id[c] < na;
    for (int a = 0; a < na && ok; a++) {
        const td_attractor *t = &bs->attractor[a];
        ok = t->period >= 0 && t->period <= TD_BASIN_MAX_ORBIT && t->points >= 0 &&
             t->points <= TD_BASIN_MAX_ORBIT && t->cells >= 0 && (size_t)t->cells <= cells && t->first_cell >= 0 &&
             (size_t)t->first_cell < cells;
    }
    if (!ok)
        td_basin_free(bs);
    return ok;
}

/* A swept parameter as td_sweep_pack writes it */
static void put_param(buffer *b, const td_sweep_param *sp)
{
    unsigned char bytes[TD_SWEEP_PARAM_BYTES];
    td_sweep_param_pack(sp, bytes);
    put(b, bytes, sizeof bytes);
}

static void get_param(buffer *b, td_sweep_param *sp)
{
    unsigned char bytes[TD_SWEEP_PARAM_BYTES] = {0};
    get(b, bytes, sizeof bytes);
    if (!td_sweep_param_unpack(bytes, sp))
        b->bad = true;
}

static void pack_map(buffer *b, const td_map_result *m)
{
    const uint32_t magic_word = MAP_MAGIC;
    put(b, &magic_word, sizeof magic_word);
    /* the spec whole, padding included (it is plain data: names, numbers) */
    put(b, &m->spec, sizeof m->spec);
    put_param(b, &m->x);
    put_param(b, &m->y);
    const int32_t done = m->rows_done;
    put(b, &done, sizeof done);
    put(b, m->model, sizeof m->model);
    put(b, &m->map_ms, sizeof m->map_ms);
    put(b, m->xs, (size_t)m->spec.nx * sizeof *m->xs);
    put(b, m->ys, (size_t)m->spec.ny * sizeof *m->ys);
    for (int j = 0; j < m->spec.ny; j++)
        put_sweep(b, &m->rows[j]);
}

static bool unpack_map(buffer *b, td_map_result *m)
{
    memset(m, 0, sizeof *m);
    uint32_t magic_word = 0;
    td_map_spec spec;
    get(b, &magic_word, sizeof magic_word);
    get(b, &spec, sizeof spec);
    spec.x_name[sizeof spec.x_name - 1] = spec.y_name[sizeof spec.y_name - 1] = '\0';
    if (b->bad || magic_word != MAP_MAGIC || spec.nx < 2 || spec.nx > 10000 || spec.ny < 2 || spec.ny > 10000)
        return false;
    td_sweep_param x, y;
    int32_t done = 0;
    char model[sizeof m->model];
    double map_ms = 0.0;
    get_param(b, &x);
    get_param(b, &y);
    get(b, &done, sizeof done);
    get(b, model, sizeof model);
    get(b, &map_ms, sizeof map_ms);
    model[sizeof model - 1] = '\0';
    /* the arrays the spec claims must be there before they are allocated */
    const double arrays = (double)(spec.nx + spec.ny) * sizeof(double);
    if (b->bad || done != spec.ny || arrays > (double)(b->size - b->pos))
        return false;
    m->xs = malloc((size_t)spec.nx * sizeof *m->xs);
    m->ys = malloc((size_t)spec.ny * sizeof *m->ys);
    m->rows = calloc((size_t)spec.ny, sizeof *m->rows);
    m->spec = spec;
    if (!m->xs || !m->ys || !m->rows) {
        td_map_free(m);
        return false;
    }
    m->x = x;
    m->y = y;
    m->rows_done = done;
    memcpy(m->model, model, sizeof model);
    m->map_ms = map_ms;
    get(b, m->xs, (size_t)spec.nx * sizeof *m->xs);
    get(b, m->ys, (size_t)spec.ny * sizeof *m->ys);
    bool ok = !b->bad;
    for (int j = 0; j < spec.ny && ok; j++)
        ok = get_sweep(b, &m->rows[j]) && m->rows[j].n == spec.nx;
    ok = ok && b->pos == b->size;
    if (!ok)
        td_map_free(m);
    return ok;
}

/* ---- look up, store ---- */

static void set_note(char *note, size_t size, const char *msg)
{
    if (note && size)
        snprintf(note, size, "%s", msg);
}

/* The file for the key, or false (no disk cache, an unsafe directory: said in note). */
static bool usable_file(td_film_cache *c, td_study_part part, const char *key, char *file, size_t size, char *note,
                        size_t note_size)
{
    td_study_cache_path(c, part, key, file, size);
    if (!file[0])
        return false;
    const char *problem = td_film_cache_dir_problem(c);
    if (problem) {
        char msg[PATH_MAX + 200];
        snprintf(msg, sizeof msg, "the cache directory %s is not used: %s", td_film_cache_dir(c), problem);
        set_note(note, note_size, msg);
        return false;
    }
    return true;
}

/* The payload of the part's file, or false (no file: no note; a bad one: why). */
static bool load(td_film_cache *c, td_study_part part, const char *key, buffer *b, char *file, size_t file_size,
                 char *note, size_t note_size)
{
    set_note(note, note_size, "");
    if (!c || !usable_file(c, part, key, file, file_size, note, note_size))
        return false;
    struct stat sb;
    if (lstat(file, &sb) != 0)
        return false;
    td_error e;
    void *data;
    size_t size;
    if (td_study_part_read(file, part, key, &data, &size, &e) != TD_OK) {
        set_note(note, note_size, e.msg);
        return false;
    }
    *b = (buffer){data, size, 0, false};
    return true;
}

static void loaded(bool ok, buffer *b, const char *file, char *note, size_t note_size)
{
    free(b->buf);
    if (ok) {
        td_film_cache_mark_used(file);
    } else {
        char msg[PATH_MAX + 200];
        snprintf(msg, sizeof msg, "study cache file %s is not usable: its contents are inconsistent", file);
        set_note(note, note_size, msg);
    }
}

bool td_study_cache_load_sweep(td_film_cache *c, td_study_part part, const char *key, td_sweep_result *out,
                               char *note, size_t note_size)
{
    char file[PATH_MAX];
    buffer b;
    if (!load(c, part, key, &b, file, sizeof file, note, note_size))
        return false;
    bool ok = td_sweep_unpack(b.buf, b.size, out, NULL) == TD_OK;
    loaded(ok, &b, file, note, note_size);
    return ok;
}

bool td_study_cache_load_basin(td_film_cache *c, const char *key, td_basin *out, char *note, size_t note_size)
{
    char file[PATH_MAX];
    buffer b;
    if (!load(c, TD_STUDY_PART_BASIN, key, &b, file, sizeof file, note, note_size))
        return false;
    bool ok = unpack_basin(&b, out);
    loaded(ok, &b, file, note, note_size);
    return ok;
}

bool td_study_cache_load_map(td_film_cache *c, const char *key, td_map_result *out, char *note, size_t note_size)
{
    char file[PATH_MAX];
    buffer b;
    if (!load(c, TD_STUDY_PART_MAP, key, &b, file, sizeof file, note, note_size))
        return false;
    bool ok = unpack_map(&b, out);
    loaded(ok, &b, file, note, note_size);
    return ok;
}

static void store(td_film_cache *c, td_study_part part, const char *key, buffer *b, char *note, size_t note_size)
{
    char file[PATH_MAX];
    if (!c || b->bad || !usable_file(c, part, key, file, sizeof file, note, note_size)) {
        free(b->buf);
        return;
    }
    td_error e;
    if (!td_film_cache_make_dir(c))
        set_note(note, note_size, "the cache directory cannot be created: the part is not kept on disk");
    else if (td_study_part_write(file, part, key, b->buf, b->pos, &e) != TD_OK)
        set_note(note, note_size, e.msg);
    else
        td_film_cache_trim(c, file);
    free(b->buf);
}

void td_study_cache_store_sweep(td_film_cache *c, td_study_part part, const char *key, const td_sweep_result *r,
                                char *note, size_t note_size)
{
    const size_t n = td_sweep_pack_size(r);
    buffer b = {malloc(n), n, n, false};
    if (!b.buf || td_sweep_pack(r, b.buf, n, NULL) != TD_OK)
        b.bad = true;
    store(c, part, key, &b, note, note_size);
}

void td_study_cache_store_basin(td_film_cache *c, const char *key, const td_basin *bs, char *note,
                                size_t note_size)
{
    buffer b = {NULL, 0, 0, false};
    pack_basin(&b, bs);
    store(c, TD_STUDY_PART_BASIN, key, &b, note, note_size);
}

void td_study_cache_store_map(td_film_cache *c, const char *key, const td_map_result *m, char *note,
                              size_t note_size)
{
    buffer b = {NULL, 0, 0, false};
    pack_map(&b, m);
    store(c, TD_STUDY_PART_MAP, key, &b, note, note_size);
}
