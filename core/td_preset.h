/* Presets: INI files (read with inih) holding a td_params, and the
 * "section.key=value" overrides of --set.
 *
 * Format: `version = 1` before the first section, then the sections [gear],
 * [operating], [lubricant], [model], [solver], [output], [oscillator] with
 * the keys of the key table and the list keys (td_params.h; a list is
 * comma-separated numbers, possibly empty). Keys left out keep their defaults (Table 1).
 * Comments start with ';' or '#'. Numbers are C-locale decimals. */
#ifndef TD_PRESET_H
#define TD_PRESET_H

#include "td_params.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TD_PRESET_NAME_MAX 512

/* Where each key's value came from, for error messages. */
typedef struct {
    char file[TD_PRESET_NAME_MAX]; /* empty when no file was read */
    int *line;                     /* per key (td_param_keys order): line, 0 = default, -1 = --set */
    size_t count;
} td_preset_origin;

td_status td_preset_origin_init(td_preset_origin *o);
void td_preset_origin_free(td_preset_origin *o);

/* Resets p to the defaults, then reads the file over them. On error p holds
 * the defaults plus what was read before the error, and err names file, line,
 * key, value and what would be valid. origin may be NULL. */
td_status td_preset_load(const char *path, td_params *p, td_preset_origin *origin, td_error *err);

/* Same, from text in memory; name is used in messages. */
td_status td_preset_load_string(const char *text, const char *name, td_params *p,
                                td_preset_origin *origin, td_error *err);

/* Applies one "section.key=value" override. On error p is unchanged. */
td_status td_preset_apply_set(td_params *p, const char *assignment, td_preset_origin *origin,
                              td_error *err);

/* Checks the relations between keys and the gear geometry (td_gear_init),
 * adding to the message where the key to blame was set. */
td_status td_preset_validate(const td_params *p, const td_preset_origin *origin, td_error *err);

/* Writes every key (atomically: temporary file + rename). title goes into
 * the header comment (may be NULL). */
td_status td_preset_write(const char *path, const td_params *p, const char *title, td_error *err);

/* The preset text td_preset_write would write; caller frees. NULL if out of memory. */
char *td_preset_format(const td_params *p, const char *title);

/* The known key closest to `key` (edit distance), searching `section` first
 * and then all sections; NULL if nothing is close. *found_section receives
 * the section of the suggestion. */
const char *td_preset_suggest(const char *section, const char *key, const char **found_section);

#ifdef __cplusplus
}
#endif

#endif
