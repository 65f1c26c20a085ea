/* The disk cache of the study's analysis parts (the conventional sweep,
 * the basin, the compare sweep, the map), beside the film tables.
 *
 * A part depends only on the parameters and its options, yet costs
 * seconds: it is kept in the film cache's directory under the film
 * cache's rules (td_film_cache.h): the directory private, files written
 * atomically and never through a link, read without following one, and
 * trusted only if the magic, format version, byte order, sizes, the full
 * key text and the checksum all match and the payload unpacks into a
 * consistent result; anything else is recomputed and replaced. The files
 * (TD_STUDY_CACHE_PREFIX) count towards the film cache's cap. A film
 * cache without a directory (--no-cache) keeps no part either. */
#ifndef TD_STUDY_CACHE_H
#define TD_STUDY_CACHE_H

#include <stddef.h>

#include "td_film_cache.h"
#include "td_map.h"
#include "td_sweep.h"

#define TD_STUDY_CACHE_VERSION 2 /* 2: p-p, min and max of x from the dense output, not the samples */

typedef enum {
    TD_STUDY_PART_SWEEP = 0,  /* the conventional model's omega_e sweep */
    TD_STUDY_PART_BASIN,      /* the basin where the two directions differ */
    TD_STUDY_PART_COMPARE,    /* the enhanced model against the conventional */
    TD_STUDY_PART_MAP,        /* the map over omega_e and f_m */
    TD_STUDY_PART_COUNT
} td_study_part;

const char *td_study_part_name(td_study_part part);

/* The key of a part: the program and format versions, the part, the
 * threads the result records, `options` (the part's own settings, as text)
 * and every parameter of p but the [output] section and the cache cap,
 * which change no result. Caller frees; NULL: out of memory. */
char *td_study_cache_key(td_study_part part, const td_params *p, const char *options);

/* The options of a sweep as key text (exact numbers). */
void td_study_cache_sweep_options(const td_sweep_opts *o, char *buf, size_t size);

/* The file of a part with this key in c's directory ("" without one). */
void td_study_cache_path(const td_film_cache *c, td_study_part part, const char *key, char *path, size_t size);

/* Looks the part up: true with *out filled (free as usual) when the file
 * is there and sound; false otherwise, with the reason in note when there
 * was a file (or the directory is unsafe). note may be NULL. */
bool td_study_cache_load_sweep(td_film_cache *c, td_study_part part, const char *key, td_sweep_result *out,
                               char *note, size_t note_size);
bool td_study_cache_load_basin(td_film_cache *c, const char *key, td_basin *out, char *note, size_t note_size);
bool td_study_cache_load_map(td_film_cache *c, const char *key, td_map_result *out, char *note, size_t note_size);

/* Stores a computed part (replacing any file for the key), then trims the
 * directory to the cap. A failure is no error: the reason goes to note. */
void td_study_cache_store_sweep(td_film_cache *c, td_study_part part, const char *key, const td_sweep_result *r,
                                char *note, size_t note_size);
void td_study_cache_store_basin(td_film_cache *c, const char *key, const td_basin *b, char *note,
                                size_t note_size);
void td_study_cache_store_map(td_film_cache *c, const char *key, const td_map_result *m, char *note,
                              size_t note_size);

/* The file format around a payload, exposed for tests: write atomically
 * (TD_ATOMIC_PRIVATE); read checks everything and hands back the payload
 * (malloc'd) only if it all matches. */
td_status td_study_part_write(const char *path, td_study_part part, const char *key, const void *payload,
                              size_t size, td_error *err);
td_status td_study_part_read(const char *path, td_study_part part, const char *key, void **payload, size_t *size,
                             td_error *err);

#endif
