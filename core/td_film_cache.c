#include "td_film_cache.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "td_atomic.h"

const char *td_film_origin_name(td_film_origin o)
{
    switch (o) {
    case TD_FILM_BUILT: return "built";
    case TD_FILM_MEMORY: return "memory";
    case TD_FILM_DISK: return "disk";
    }
    return "?";
}

/* ---- the file format ----
 * magic "TDFILM\r\n" (catches text-mode mangling), then u32 version,
 * u32 0x01020304 (byte order), u32 sizeof(double), i32 positions,
 * i32 nodes, u32 key length, the key, f64 increment, f64 table_ms,
 * i32 k_o_solved, f64 k_o_error, the double block, the converged flags,
 * and u64 FNV-1a of everything before. */
static const char magic[8] = {'T', 'D', 'F', 'I', 'L', 'M', '\r', '\n'};
static const uint32_t byte_order = 0x01020304u;

typedef struct {
    uint64_t h;
} fnv;

/* FNV-1a, on 64-bit words where it can (the table is megabytes; the bytes
 * of a word go in at once, which is as good at catching damage) */
uint64_t td_fnv_add(uint64_t h, const void *data, size_t n)
{
    const unsigned char *b = data;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        uint64_t w;
        memcpy(&w, b + i, 8);
        h ^= w;
        h *= 1099511628211ull;
    }
    for (; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

static void fnv_add(fnv *f, const void *data, size_t n)
{
    f->h = td_fnv_add(f->h, data, n);
}

static uint64_t fnv_text(const char *s)
{
    fnv f = {14695981039346656037ull};
    fnv_add(&f, s, strlen(s));
    return f.h;
}

typedef struct {
    FILE *f;
    fnv sum;
    bool ok;
} writer;

static void put(writer *w, const void *data, size_t n)
{
    if (w->ok && fwrite(data, 1, n, w->f) != n)
        w->ok = false;
    fnv_add(&w->sum, data, n);
}

td_status td_film_table_write(const td_film_table *t, const char *path, td_error *err)
{
    td_atomic_file af;
    td_status st = td_atomic_open_flags(&af, path, TD_ATOMIC_PRIVATE, err);
    if (st != TD_OK)
        return st;
    writer w = {af.f, {14695981039346656037ull}, true};
    uint32_t version = TD_FILM_CACHE_VERSION, dsize = sizeof(double), klen = (uint32_t)strlen(t->key);
    int32_t positions = t->positions, nodes = t->nodes;
    put(&w, magic, sizeof magic);
    put(&w, &version, sizeof version);
    put(&w, &byte_order, sizeof byte_order);
    put(&w, &dsize, sizeof dsize);
    put(&w, &positions, sizeof positions);
    put(&w, &nodes, sizeof nodes);
    put(&w, &klen, sizeof klen);
    put(&w, t->key, klen);
    put(&w, &t->increment, sizeof t->increment);
    put(&w, &t->table_ms, sizeof t->table_ms);
    int32_t solved = t->k_o_solved;
    put(&w, &solved, sizeof solved);
    put(&w, &t->k_o_error, sizeof t->k_o_error);
    put(&w, t->s_m, td_film_table_block(t->positions, t->nodes) * sizeof *t->s_m);
    put(&w, t->converged, (size_t)t->positions);
    uint64_t sum = w.sum.h;
    put(&w, &sum, sizeof sum);
    if (!w.ok) {
        td_atomic_abort(&af);
        return td_fail(err, TD_ERR_IO, "cannot write the film cache file %s: %s", path, strerror(errno));
    }
    return td_atomic_commit(&af, err);
}

typedef struct {
    FILE *f;
    fnv sum;
    bool ok;
} reader;

static void get(reader *r, void *data, size_t n)
{
    if (r->ok && fread(data, 1, n, r->f) != n)
        r->ok = false;
    if (r->ok)
        fnv_add(&r->sum, data, n);
}

/* Damaged sizes must not make the reader map gigabytes (prefaulted) only to
 * find the file short: the header's sizes have to add up to the file's. */
static bool length_fits(FILE *f, uint32_t klen, int32_t positions, int32_t nodes)
{
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode))
        return false;
    uint64_t expect = sizeof magic + 7 * sizeof(uint32_t) + (uint64_t)klen + 3 * sizeof(double) +
                      (uint64_t)td_film_table_block(positions, nodes) * sizeof(double) + (uint64_t)positions +
                      sizeof(uint64_t);
    return (uint64_t)st.st_size == expect;
}

td_status td_film_cache_open_read(const char *path, const char *what, FILE **out, td_error *err)
{
    *out = NULL;
    /* not through a link (it could name another user's file), and not
     * waiting on a FIFO put in the file's place */
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    struct stat fst;
    if (fd < 0)
        return td_fail(err, TD_ERR_IO, "cannot open %s: %s", path,
                       errno == ELOOP ? "it is a symbolic link, which the cache never follows" : strerror(errno));
    if (fstat(fd, &fst) != 0 || !S_ISREG(fst.st_mode)) {
        close(fd);
        return td_fail(err, TD_ERR_PARSE, "%s file %s is not usable: it is not a regular file", what, path);
    }
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    *out = fdopen(fd, "rb");
    if (!*out) {
        close(fd);
        return td_fail(err, TD_ERR_NOMEM, "cannot read %s: %s", path, strerror(errno));
    }
    return TD_OK;
}

td_status td_film_table_read(td_film_table *t, const char *path, const char *expect_key, td_error *err)
{
    memset(t, 0, sizeof *t);
    FILE *f;
    td_status opened = td_film_cache_open_read(path, "film cache", &f, err);
    if (opened != TD_OK)
        return opened;
    reader r = {f, {14695981039346656037ull}, true};
    char m[sizeof magic];
    uint32_t version = 0, order = 0, dsize = 0, klen = 0;
    int32_t positions = 0, nodes = 0;
    get(&r, m, sizeof m);
    get(&r, &version, sizeof version);
    get(&r, &order, sizeof order);
    get(&r, &dsize, sizeof dsize);
    get(&r, &positions, sizeof positions);
    get(&r, &nodes, sizeof nodes);
    get(&r, &klen, sizeof klen);
    const char *why = NULL;
    if (!r.ok)
        why = "it is truncated";
    else if (memcmp(m, magic, sizeof magic) != 0)
        why = "it is not a tribodyn film table";
    else if (version != TD_FILM_CACHE_VERSION)
        why = "it was written by another format version";
    else if (order != byte_order || dsize != sizeof(double))
        why = "it was written on a machine with another byte order";
    else if (positions < 2 || positions > 1000000 || nodes < 3 || nodes > 1000000 || klen >= sizeof t->key)
        why = "its sizes are out of range";
    else if (!length_fits(f, klen, positions, nodes))
        why = "its length does not match the sizes in its header (truncated or damaged)";
    char key[sizeof t->key];
    if (!why) {
        get(&r, key, klen);
        key[r.ok ? klen : 0] = '\0';
        if (!r.ok)
            why = "it is truncated";
        else if (expect_key && strcmp(key, expect_key) != 0)
            why = "it holds a table for other inputs";
    }
    td_status st = TD_OK;
    if (!why && (st = td_film_table_alloc(t, positions, nodes, err)) != TD_OK) {
        fclose(f);
        return st;
    }
    if (!why) {
        memcpy(t->key, key, klen + 1);
        get(&r, &t->increment, sizeof t->increment);
        get(&r, &t->table_ms, sizeof t->table_ms);
        int32_t solved = 0;
        get(&r, &solved, sizeof solved);
        t->k_o_solved = solved;
        get(&r, &t->k_o_error, sizeof t->k_o_error);
        get(&r, t->s_m, td_film_table_block(positions, nodes) * sizeof *t->s_m);
        get(&r, t->converged, (size_t)positions);
        uint64_t expect = r.sum.h, sum = 0;
        get(&r, &sum, sizeof sum);
        int extra = fgetc(f);
        if (!r.ok)
            why = "it is truncated";
        else if (sum != expect)
            why = "its checksum does not match (the file is damaged)";
        else if (extra != EOF)
            why = "it has trailing data";
    }
    fclose(f);
    if (why) {
        td_film_table_free(t);
        return td_fail(err, TD_ERR_PARSE, "film cache file %s is not usable: %s", path, why);
    }
    return TD_OK;
}

td_status td_film_table_copy(td_film_table *dst, const td_film_table *src, td_error *err)
{
    td_status st = td_film_table_alloc(dst, src->positions, src->nodes, err);
    if (st != TD_OK)
        return st;
    memcpy(dst->s_m, src->s_m, td_film_table_block(src->positions, src->nodes) * sizeof *src->s_m);
    memcpy(dst->converged, src->converged, (size_t)src->positions);
    dst->increment = src->increment;
    dst->table_ms = src->table_ms;
    dst->k_o_solved = src->k_o_solved;
    dst->k_o_error = src->k_o_error;
    memcpy(dst->key, src->key, sizeof dst->key);
    return TD_OK;
}

/* ---- the cache ---- */

/* room for the directory and a file name in it */
enum { DIR_MAX = PATH_MAX - 64 };

struct td_film_cache {
    pthread_mutex_t lock;
    char dir[DIR_MAX];   /* empty: no disk cache */
    double max_bytes;    /* the disk cache's cap */
    int capacity, used;
    td_film_table *tables; /* most recently used first */
};

/* the directory from the environment; false when it names a path too long
 * to be used (refused, not cut to another directory) */
static bool default_dir(char *dir, size_t size, const char **source)
{
    const char *env = getenv("TRIBODYN_CACHE_DIR");
    int n = 0;
    *source = "TRIBODYN_CACHE_DIR";
    if (env && *env) {
        n = snprintf(dir, size, "%s", env);
    } else if ((env = getenv("XDG_CACHE_HOME")) && *env == '/') {
        *source = "XDG_CACHE_HOME";
        n = snprintf(dir, size, "%s/tribodyn", env);
    } else if ((env = getenv("HOME")) && *env == '/') {
        *source = "HOME";
        n = snprintf(dir, size, "%s/.cache/tribodyn", env);
    } else {
        dir[0] = '\0';
    }
    return n >= 0 && (size_t)n < size;
}

double td_film_cache_default_max_mb(void)
{
    const char *env = getenv("TRIBODYN_CACHE_MAX_MB");
    char *end;
    double mb = env && *env ? strtod(env, &end) : 0.0;
    return env && *env && *end == '\0' && mb >= 0.0 && mb <= 1e9 ? mb : TD_FILM_CACHE_MAX_MB;
}

td_film_cache *td_film_cache_open(const char *dir, int capacity, double max_mb, td_error *err)
{
    char path[DIR_MAX];
    const char *source = "the directory";
    bool fits = dir ? snprintf(path, sizeof path, "%s", dir) < (int)sizeof path
                    : default_dir(path, sizeof path, &source);
    if (!fits) {
        td_fail(err, TD_ERR_INVALID,
                "the film cache directory from %s is too long (at most %d characters); set TRIBODYN_CACHE_DIR "
                "to a shorter path, or use --no-cache",
                source, DIR_MAX - 1);
        return NULL;
    }
    td_film_cache *c = calloc(1, sizeof *c);
    if (c)
        c->tables = calloc((size_t)(capacity < 0 ? 0 : capacity) + 1, sizeof *c->tables);
    if (!c || !c->tables) {
        free(c);
        td_fail(err, TD_ERR_NOMEM, "out of memory for the film cache");
        return NULL;
    }
    c->capacity = capacity < 0 ? 0 : capacity;
    memcpy(c->dir, path, sizeof path);
    c->max_bytes = (max_mb > 0.0 ? max_mb : td_film_cache_default_max_mb()) * 1048576.0;
    pthread_mutex_init(&c->lock, NULL);
    return c;
}

td_film_cache *td_film_cache_create(const char *dir, int capacity)
{
    return td_film_cache_open(dir, capacity, 0.0, NULL);
}

void td_film_cache_free(td_film_cache *c)
{
    if (!c)
        return;
    for (int i = 0; i < c->used; i++)
        td_film_table_free(&c->tables[i]);
    free(c->tables);
    pthread_mutex_destroy(&c->lock);
    free(c);
}

static void file_for_key(const td_film_cache *c, const char *key, char *path, size_t size)
{
    if (!c->dir[0]) {
        path[0] = '\0';
        return;
    }
    snprintf(path, size, "%s/" TD_FILM_CACHE_PREFIX "%d-%016llx.bin", c->dir, TD_FILM_CACHE_VERSION,
             (unsigned long long)fnv_text(key));
}

void td_film_cache_path(const td_film_cache *c, const td_params *p, char *path, size_t size)
{
    char key[sizeof ((td_film_table *)0)->key];
    td_film_key(p, key, sizeof key);
    file_for_key(c, key, path, size);
}

bool td_film_cache_holds(td_film_cache *c, const td_params *p)
{
    char key[sizeof ((td_film_table *)0)->key];
    td_film_key(p, key, sizeof key);
    bool found = false;
    pthread_mutex_lock(&c->lock);
    for (int i = 0; i < c->used && !found; i++)
        found = strcmp(c->tables[i].key, key) == 0;
    pthread_mutex_unlock(&c->lock);
    if (found)
        return true;
    char file[PATH_MAX];
    file_for_key(c, key, file, sizeof file);
    struct stat sb;
    return file[0] && lstat(file, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* mkdir -p, private to the user as the XDG base directory rules ask */
static bool make_dirs(const char *dir)
{
    char buf[DIR_MAX];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *q = buf + 1; *q; q++) {
        if (*q != '/')
            continue;
        *q = '\0';
        if (mkdir(buf, 0700) != 0 && errno != EEXIST)
            return false;
        *q = '/';
    }
    return mkdir(buf, 0700) == 0 || errno == EEXIST;
}

/* A directory someone else owns or may write in could hold a planted
 * table (the checksum catches damage, not intent): not used. NULL: fine. */
static const char *unsafe_dir(const char *dir)
{
    struct stat st;
    if (stat(dir, &st) != 0)
        return NULL; /* not there yet: made 0700 when written */
    if (!S_ISDIR(st.st_mode))
        return "it is not a directory";
    if (st.st_uid != geteuid())
        return "it belongs to another user";
    if (st.st_mode & 022)
        return "others may write in it (chmod 700 it to use it)";
    return NULL;
}

/* ---- the cap: least recently used tables go first ----
 * A table's mtime is its last use (set when it is read), so that the
 * oldest is the one unused longest. Old format versions and temporaries
 * left by a killed process an hour ago count and go too. */
typedef struct {
    char name[256]; /* NAME_MAX + 1 */
    double when, bytes;
} entry;

static int by_age(const void *a, const void *b)
{
    const entry *x = a, *y = b;
    return (x->when > y->when) - (x->when < y->when);
}

static void mark_used(const char *file)
{
    utimensat(AT_FDCWD, file, NULL, AT_SYMLINK_NOFOLLOW);
}

static void evict(const td_film_cache *c, const char *keep)
{
    DIR *d = opendir(c->dir);
    if (!d)
        return;
    entry *list = NULL;
    size_t n = 0, cap = 0;
    double total = 0.0, now = (double)time(NULL);
    const char *keep_name = strrchr(keep, '/') ? strrchr(keep, '/') + 1 : keep;
    for (struct dirent *e; (e = readdir(d));) {
        struct stat st;
        /* the study's parts count too: one cap for the directory */
        bool ours = strncmp(e->d_name, TD_FILM_CACHE_PREFIX, strlen(TD_FILM_CACHE_PREFIX)) == 0 ||
                    strncmp(e->d_name, TD_STUDY_CACHE_PREFIX, strlen(TD_STUDY_CACHE_PREFIX)) == 0;
        if (!ours || strlen(e->d_name) >= sizeof list->name ||
            fstatat(dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode))
            continue;
        bool temporary = strstr(e->d_name, ".tmp-") != NULL;
        if (temporary && now - (double)st.st_mtime < 3600.0)
            continue; /* perhaps being written now */
        if (n == cap) {
            entry *grown = realloc(list, (cap = cap ? 2 * cap : 64) * sizeof *list);
            if (!grown)
                break;
            list = grown;
        }
        snprintf(list[n].name, sizeof list[n].name, "%s", e->d_name);
        list[n].when = temporary ? -1.0 : (double)st.st_mtime + 1e-9 * (double)st.st_mtim.tv_nsec;
        list[n].bytes = (double)st.st_size;
        total += list[n].bytes;
        n++;
    }
    if (list)
        qsort(list, n, sizeof *list, by_age);
    for (size_t i = 0; i < n && (total > c->max_bytes || list[i].when < 0.0); i++) {
        if (strcmp(list[i].name, keep_name) == 0)
            continue;
        if (unlinkat(dirfd(d), list[i].name, 0) == 0)
            total -= list[i].bytes;
    }
    free(list);
    closedir(d);
}

const char *td_film_cache_dir(const td_film_cache *c)
{
    return c->dir;
}

const char *td_film_cache_dir_problem(const td_film_cache *c)
{
    return c->dir[0] ? unsafe_dir(c->dir) : NULL;
}

bool td_film_cache_make_dir(const td_film_cache *c)
{
    return c->dir[0] && make_dirs(c->dir);
}

void td_film_cache_trim(const td_film_cache *c, const char *keep)
{
    if (c->dir[0])
        evict(c, keep);
}

void td_film_cache_mark_used(const char *file)
{
    mark_used(file);
}

/* A table matches the path it is used on only if it was built on the same
 * positions (the key includes everything that decides them; this guards
 * against a key that misses something). */
static bool fits_path(const td_film_table *t, const td_path *path)
{
    if (t->positions != path->grid.nodes)
        return false;
    for (int i = 0; i < t->positions; i++)
        if (t->s_m[i] != path->grid.x[i])
            return false;
    return true;
}

/* Moves entry i to the front (most recently used). */
static void touch(td_film_cache *c, int i)
{
    td_film_table hit = c->tables[i];
    memmove(c->tables + 1, c->tables, (size_t)i * sizeof *c->tables);
    c->tables[0] = hit;
}

static td_status remember(td_film_cache *c, const td_film_table *t, td_error *err)
{
    if (c->capacity == 0)
        return TD_OK;
    td_film_table copy;
    td_status st = td_film_table_copy(&copy, t, err);
    if (st != TD_OK)
        return st;
    if (c->used == c->capacity)
        td_film_table_free(&c->tables[--c->used]);
    memmove(c->tables + 1, c->tables, (size_t)c->used * sizeof *c->tables);
    c->tables[0] = copy;
    c->used++;
    return TD_OK;
}

static void set_note(char *note, size_t size, const char *text)
{
    if (note && size)
        snprintf(note, size, "%s", text);
}

td_status td_film_cache_get(td_film_cache *c, const td_gear *g, const td_path *path, const td_params *p,
                            const td_progress *progress, td_film_table *out, td_film_origin *origin,
                            char *note, size_t note_size, td_error *err)
{
    set_note(note, note_size, "");
    char key[sizeof out->key];
    td_film_key(p, key, sizeof key);
    pthread_mutex_lock(&c->lock);
    for (int i = 0; i < c->used; i++)
        if (strcmp(c->tables[i].key, key) == 0 && fits_path(&c->tables[i], path)) {
            touch(c, i);
            td_status st = td_film_table_copy(out, &c->tables[0], err);
            pthread_mutex_unlock(&c->lock);
            *origin = TD_FILM_MEMORY;
            return st;
        }
    pthread_mutex_unlock(&c->lock);

    char file[PATH_MAX];
    file_for_key(c, key, file, sizeof file);
    const char *unsafe = file[0] ? unsafe_dir(c->dir) : NULL;
    if (unsafe) {
        char msg[PATH_MAX + 200];
        snprintf(msg, sizeof msg, "the film cache directory %s is not used: %s", c->dir, unsafe);
        set_note(note, note_size, msg);
        file[0] = '\0';
    }
    struct stat sb;
    if (file[0] && lstat(file, &sb) == 0) {
        td_error e;
        if (td_film_table_read(out, file, key, &e) == TD_OK) {
            if (fits_path(out, path)) {
                mark_used(file);
                pthread_mutex_lock(&c->lock);
                td_status st = remember(c, out, err);
                pthread_mutex_unlock(&c->lock);
                if (st != TD_OK) {
                    td_film_table_free(out);
                    return st;
                }
                *origin = TD_FILM_DISK;
                return TD_OK;
            }
            td_film_table_free(out);
            set_note(note, note_size, "the cached table does not fit the path: rebuilt");
        } else {
            /* damaged or stale: say so, rebuild, replace */
            set_note(note, note_size, e.msg);
        }
    }
    td_status st = td_film_table_build(out, g, path, p, progress, err);
    if (st != TD_OK)
        return st;
    *origin = TD_FILM_BUILT;
    if (file[0]) {
        td_error e;
        if (!make_dirs(c->dir))
            set_note(note, note_size, "the cache directory cannot be created: the table is not kept on disk");
        else if (td_film_table_write(out, file, &e) != TD_OK)
            set_note(note, note_size, e.msg);
        else
            evict(c, file);
    }
    pthread_mutex_lock(&c->lock);
    st = remember(c, out, err);
    pthread_mutex_unlock(&c->lock);
    if (st != TD_OK)
        td_film_table_free(out);
    return st;
}
