/* The film table cache, in memory and on disk.
 *
 * A film table depends only on geometry, load (with the stiffness model's
 * load sharing), speed, lubricant, the EHL settings and the program's
 * version (td_film_key); a switch of the model or a dynamics-only
 * parameter never rebuilds it. The memory cache holds the last few tables;
 * the disk cache one file per key under $TRIBODYN_CACHE_DIR, else
 * $XDG_CACHE_HOME/tribodyn, else ~/.cache/tribodyn. A file is trusted only
 * if its magic, format version, byte order, sizes, full key text and
 * checksum all match: anything else is rebuilt and replaced (atomically). */
#ifndef TD_FILM_CACHE_H
#define TD_FILM_CACHE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "td_film.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TD_FILM_CACHE_VERSION 2

typedef enum {
    TD_FILM_BUILT,   /* computed now (and stored) */
    TD_FILM_MEMORY,  /* from the memory cache */
    TD_FILM_DISK     /* read from the disk cache */
} td_film_origin;

const char *td_film_origin_name(td_film_origin o);

typedef struct td_film_cache td_film_cache;

/* The disk cache's default cap, in MiB ($TRIBODYN_CACHE_MAX_MB overrides
 * it): over it, the least recently used tables are removed. */
#define TD_FILM_CACHE_MAX_MB 512.0

double td_film_cache_default_max_mb(void);

/* dir: the disk cache directory; NULL for the default above, "" for memory
 * only. capacity: tables kept in memory (0: none, a one-shot command that
 * reads the disk once). max_mb: the disk cap (0: the default). NULL with
 * the reason: out of memory, or a directory name too long to use.
 * The directory is made 0700; one that another user owns or may write in
 * is not used (the note of td_film_cache_get says so). */
td_film_cache *td_film_cache_open(const char *dir, int capacity, double max_mb, td_error *err);
/* td_film_cache_open with the default cap and no report; NULL: out of memory */
td_film_cache *td_film_cache_create(const char *dir, int capacity);
void td_film_cache_free(td_film_cache *c);

/* The table for p on the path of g: from memory, disk, or built. On
 * success *out is the caller's copy (free with td_film_table_free).
 * A disk file that cannot be read or written is not an error: the table
 * is built and the reason, if any, is in *note (may be NULL). Thread-safe. */
td_status td_film_cache_get(td_film_cache *c, const td_gear *g, const td_path *path, const td_params *p,
                            const td_progress *progress, td_film_table *out, td_film_origin *origin,
                            char *note, size_t note_size, td_error *err);

/* Would td_film_cache_get find the table for p without building it: in
 * memory, or a file for its key on disk (not read: a damaged file is found
 * out only by td_film_cache_get)? For estimates such as a sweep's progress
 * weights, never for correctness. Thread-safe. */
bool td_film_cache_holds(td_film_cache *c, const td_params *p);

/* The file the cache uses for p (empty when there is no disk cache). */
void td_film_cache_path(const td_film_cache *c, const td_params *p, char *path, size_t size);

/* Disk format, exposed for tests. */
td_status td_film_table_write(const td_film_table *t, const char *path, td_error *err);
td_status td_film_table_read(td_film_table *t, const char *path, const char *expect_key, td_error *err);

/* Deep copy. */
td_status td_film_table_copy(td_film_table *dst, const td_film_table *src, td_error *err);

/* ---- what other caches in the same directory share (td_study_cache) ----
 * Their files are named with one of the prefixes below, live under the
 * same rules (a private directory, written atomically with
 * TD_ATOMIC_PRIVATE, read through td_film_cache_open_read) and count
 * towards the same cap. */
#define TD_FILM_CACHE_PREFIX "film-v"
#define TD_STUDY_CACHE_PREFIX "study-v"

/* The disk cache directory; "" when there is none (memory only, --no-cache). */
const char *td_film_cache_dir(const td_film_cache *c);
/* Why the directory must not be used (another user's, writable by others,
 * not a directory), or NULL when it may be (also when it is not there yet). */
const char *td_film_cache_dir_problem(const td_film_cache *c);
/* Makes the directory (and its parents) 0700; false if it cannot. */
bool td_film_cache_make_dir(const td_film_cache *c);
/* Removes the least recently used files of every prefix above until the
 * cap is met, never `keep` (the file just written), and temporaries left
 * an hour ago. */
void td_film_cache_trim(const td_film_cache *c, const char *keep);
/* Marks a file just read as used now (its mtime: the LRU order). */
void td_film_cache_mark_used(const char *file);
/* The file, opened for reading into *out without following a link or
 * blocking on a FIFO, only if it is a regular file; what names the kind of
 * file in the message ("film cache"). */
td_status td_film_cache_open_read(const char *path, const char *what, FILE **out, td_error *err);
/* FNV-1a over n bytes, continuing from h (start: TD_FNV_START). */
#define TD_FNV_START 14695981039346656037ull
uint64_t td_fnv_add(uint64_t h, const void *data, size_t n);

#ifdef __cplusplus
}
#endif

#endif
