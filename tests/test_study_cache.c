/* The disk cache of the study's parts (td_study_cache.h): a second study
 * with the same parameters reads the sweep, the basin, the compare sweep
 * and the map from disk, and they are the computed ones bit for bit; a
 * dynamics key is a miss, an [output] key a hit; a damaged, short or
 * linked file is never trusted, the part is computed again and the file
 * replaced; a cache without a directory keeps nothing. The study is light
 * (241 EHL nodes, 40 path positions, 60 periods, the compare part at 6
 * values), as in test_figures. */
#include <dirent.h>
#include <fcntl.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "td_study.h"
#include "td_study_cache.h"

static char dir[256], cache_dir[300];
static td_study first; /* computed into an empty cache directory */
static td_params base;

static td_params light(void)
{
    td_params p;
    td_params_default(&p);
    p.ehl_nodes = 241;
    p.path_positions = 40;
    p.periods = 60;
    p.steady_periods = 20;
    return p;
}

static const td_study_parts all_parts = {true, true, 6, true};
static const td_study_parts compare_only = {false, true, 6, false};

static void run(td_study *s, const td_params *p, const char *cdir, const td_study_parts *parts)
{
    td_error err;
    td_film_cache *c = td_film_cache_open(cdir, 1, 0.0, &err);
    if (!c)
        fail_msg("cache: %s", err.msg);
    td_status st = td_study_run_parts(s, p, c, parts, NULL, &err);
    td_film_cache_free(c);
    if (st != TD_OK)
        fail_msg("study: %s", err.msg);
}

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/tribodyn-test-study-cache-XXXXXX");
    if (!mkdtemp(dir))
        return -1;
    snprintf(cache_dir, sizeof cache_dir, "%s/cache", dir);
    base = light();
    td_error err;
    td_film_cache *c = td_film_cache_open(cache_dir, 1, 0.0, &err);
    if (!c || td_study_run_parts(&first, &base, c, &all_parts, NULL, &err) != TD_OK) {
        fprintf(stderr, "study: %s\n", err.msg);
        td_film_cache_free(c);
        return -1;
    }
    td_film_cache_free(c);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    td_study_free(&first);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

/* ---- bit for bit ---- */

static void assert_bytes(const void *a, const void *b, size_t n, const char *what)
{
    if (!a || !b)
        fail_msg("%s: missing", what);
    if (n && memcmp(a, b, n) != 0)
        fail_msg("%s differ", what);
}

static void assert_branch_same(const td_sweep_branch *a, const td_sweep_branch *b, int n, int points)
{
    const size_t un = (size_t)n;
    assert_bytes(a->period, b->period, un * sizeof *a->period, "period");
    assert_bytes(a->regime, b->regime, un * sizeof *a->regime, "regime");
    assert_bytes(a->steps, b->steps, un * sizeof *a->steps, "steps");
    assert_bytes(a->settling, b->settling, un * sizeof *a->settling, "settling");
    /* mean_x heads one block of the 12 double arrays (sweep_branch_alloc) */
    const double *da[] = {a->mean_x, a->rms_x, a->pp_x, a->min_x, a->max_x, a->amplitude, a->dynamic_factor,
                          a->separation_fraction, a->back_contact_fraction, a->lyapunov, a->x_start, a->v_start};
    const double *db[] = {b->mean_x, b->rms_x, b->pp_x, b->min_x, b->max_x, b->amplitude, b->dynamic_factor,
                          b->separation_fraction, b->back_contact_fraction, b->lyapunov, b->x_start, b->v_start};
    for (size_t q = 0; q < sizeof da / sizeof da[0]; q++)
        assert_bytes(da[q], db[q], un * sizeof(double), "a double array of a branch");
    assert_bytes(a->poincare_x, b->poincare_x, un * (size_t)points * sizeof(double), "poincare_x");
    assert_bytes(a->poincare_v, b->poincare_v, un * (size_t)points * sizeof(double), "poincare_v");
    assert_bytes(a->valid, b->valid, un * sizeof *a->valid, "valid");
    assert_bytes(a->validity, b->validity, un * sizeof *a->validity, "validity");
}

static void assert_delta_same(const td_sweep_delta *a, const td_sweep_delta *b, int n)
{
    const size_t un = (size_t)n;
    assert_bytes(a->pp_x_percent, b->pp_x_percent, un * sizeof(double), "delta pp_x_percent");
    assert_bytes(a->mean_x, b->mean_x, un * sizeof(double), "delta mean_x");
    assert_bytes(a->settling_periods, b->settling_periods, un * sizeof(double), "delta settling_periods");
    assert_bytes(a->regime_changed, b->regime_changed, un * sizeof(bool), "delta regime_changed");
}

static void assert_sweep_same(const td_sweep_result *a, const td_sweep_result *b)
{
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->points, b->points);
    assert_true(a->has_up == b->has_up && a->has_down == b->has_down && a->has_compare == b->has_compare);
    assert_string_equal(a->model, b->model);
    assert_true(a->param.key == b->param.key);
    assert_bytes(a->values, b->values, (size_t)a->n * 5 * sizeof(double), "values and groups");
    if (a->has_up)
        assert_branch_same(&a->up, &b->up, a->n, a->points);
    if (a->has_down)
        assert_branch_same(&a->down, &b->down, a->n, a->points);
    if (a->has_compare) {
        assert_string_equal(a->compare_model, b->compare_model);
        if (a->has_up) {
            assert_branch_same(&a->compare_up, &b->compare_up, a->n, a->points);
            assert_delta_same(&a->delta_up, &b->delta_up, a->n);
        }
        if (a->has_down) {
            assert_branch_same(&a->compare_down, &b->compare_down, a->n, a->points);
            assert_delta_same(&a->delta_down, &b->delta_down, a->n);
        }
    }
}

static void assert_basin_same(const td_basin *a, const td_basin *b)
{
    assert_int_equal(a->nx, b->nx);
    assert_int_equal(a->nv, b->nv);
    assert_int_equal(a->attractors, b->attractors);
    assert_bytes(a->x0, b->x0, (size_t)a->nx * sizeof(double), "basin x0");
    assert_bytes(a->v0, b->v0, (size_t)a->nv * sizeof(double), "basin v0");
    assert_bytes(a->id, b->id, (size_t)a->nx * (size_t)a->nv * sizeof(int), "basin ids");
    assert_bytes(a->attractor, b->attractor, (size_t)a->attractors * sizeof(td_attractor), "attractors");
}

static void assert_map_same(const td_map_result *a, const td_map_result *b)
{
    assert_int_equal(a->spec.nx, b->spec.nx);
    assert_int_equal(a->spec.ny, b->spec.ny);
    assert_int_equal(a->rows_done, b->rows_done);
    assert_true(a->x.key == b->x.key && a->y.key == b->y.key);
    assert_string_equal(a->model, b->model);
    assert_bytes(a->xs, b->xs, (size_t)a->spec.nx * sizeof(double), "map xs");
    assert_bytes(a->ys, b->ys, (size_t)a->spec.ny * sizeof(double), "map ys");
    for (int j = 0; j < a->spec.ny; j++)
        assert_sweep_same(&a->rows[j], &b->rows[j]);
}

/* ---- the files ---- */

/* The one file of a part in the cache directory (the test makes one per part). */
static void part_file(const char *part, char *path, size_t size)
{
    char needle[64];
    snprintf(needle, sizeof needle, "-%s-", part);
    DIR *d = opendir(cache_dir);
    assert_non_null(d);
    int found = 0;
    for (struct dirent *e; (e = readdir(d));)
        if (strncmp(e->d_name, TD_STUDY_CACHE_PREFIX, strlen(TD_STUDY_CACHE_PREFIX)) == 0 &&
            strstr(e->d_name, needle) && !strstr(e->d_name, ".tmp")) {
            snprintf(path, size, "%s/%s", cache_dir, e->d_name);
            found++;
        }
    closedir(d);
    if (found != 1)
        fail_msg("%d files of the %s part in %s, expected 1", found, part, cache_dir);
}

static int count_files(const char *prefix)
{
    DIR *d = opendir(cache_dir);
    assert_non_null(d);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));)
        n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return n;
}

static unsigned char *slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    assert_true(n > 0);
    rewind(f);
    unsigned char *buf = malloc((size_t)n);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *size = (size_t)n;
    return buf;
}

static void spill(const char *path, const unsigned char *buf, size_t size)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(buf, 1, size, f), size);
    assert_int_equal(fclose(f), 0);
}

/* ---- the tests ---- */

static void a_second_study_reads_every_part_from_disk(void **state)
{
    (void)state;
    assert_int_equal(first.sweep_origin, TD_FILM_BUILT);
    assert_int_equal(first.basin_origin, TD_FILM_BUILT);
    assert_int_equal(first.compare_origin, TD_FILM_BUILT);
    assert_int_equal(first.map_origin, TD_FILM_BUILT);
    assert_int_equal(count_files(TD_STUDY_CACHE_PREFIX), TD_STUDY_PART_COUNT);
    td_study s;
    run(&s, &base, cache_dir, &all_parts);
    assert_int_equal(s.sweep_origin, TD_FILM_DISK);
    assert_int_equal(s.basin_origin, TD_FILM_DISK);
    assert_int_equal(s.compare_origin, TD_FILM_DISK);
    assert_int_equal(s.map_origin, TD_FILM_DISK);
    assert_string_equal(s.cache_note, "");
    assert_sweep_same(&s.sweep, &first.sweep);
    assert_true(s.basin_omega_e == first.basin_omega_e);
    assert_basin_same(&s.basin, &first.basin);
    assert_sweep_same(&s.compare, &first.compare);
    assert_map_same(&s.map, &first.map);
    td_study_free(&s);
}

/* [output] (the figures' format and dpi) is read only when drawing: it
 * changes no number of any part, and is left out of the key */
static void an_output_key_is_a_hit(void **state)
{
    (void)state;
    td_params p = base;
    p.output_dpi = base.output_dpi == 150 ? 300 : 150;
    td_study s;
    run(&s, &p, cache_dir, &all_parts);
    assert_int_equal(s.sweep_origin, TD_FILM_DISK);
    assert_int_equal(s.basin_origin, TD_FILM_DISK);
    assert_int_equal(s.compare_origin, TD_FILM_DISK);
    assert_int_equal(s.map_origin, TD_FILM_DISK);
    assert_sweep_same(&s.compare, &first.compare);
    td_study_free(&s);
}

/* The compare part's file, damaged by `damage`, must be rejected: the part
 * is computed again (equal to the first) and the file replaced by a sound
 * one, which the next study reads. */
static void damaged_compare_is_recomputed(void (*damage)(const char *path, unsigned char *buf, size_t size))
{
    char path[600];
    part_file("compare", path, sizeof path);
    size_t size;
    unsigned char *buf = slurp(path, &size);
    damage(path, buf, size);
    free(buf);
    td_study s;
    run(&s, &base, cache_dir, &compare_only);
    assert_int_equal(s.compare_origin, TD_FILM_BUILT);
    assert_true(strstr(s.cache_note, "not usable") != NULL);
    assert_sweep_same(&s.compare, &first.compare);
    td_study_free(&s);
    struct stat sb;
    assert_int_equal(lstat(path, &sb), 0);
    assert_true(S_ISREG(sb.st_mode));
    run(&s, &base, cache_dir, &compare_only);
    assert_int_equal(s.compare_origin, TD_FILM_DISK);
    assert_sweep_same(&s.compare, &first.compare);
    td_study_free(&s);
}

static void flip_a_payload_byte(const char *path, unsigned char *buf, size_t size)
{
    /* the middle of the file: well past the header and the key, before the checksum */
    buf[size / 2] ^= 0x10;
    spill(path, buf, size);
}

static void cut_short(const char *path, unsigned char *buf, size_t size)
{
    spill(path, buf, size - 100);
}

static void a_flipped_byte_is_rejected_and_replaced(void **state)
{
    (void)state;
    damaged_compare_is_recomputed(flip_a_payload_byte);
}

static void a_short_file_is_rejected_and_replaced(void **state)
{
    (void)state;
    damaged_compare_is_recomputed(cut_short);
}

/* A link in the file's place (it could name another user's file) is not
 * read, even to a sound file, and not written through: the entry itself
 * is replaced and the file it named stays as it was. */
static void a_symbolic_link_is_not_followed(void **state)
{
    (void)state;
    char path[600], elsewhere[400];
    part_file("compare", path, sizeof path);
    snprintf(elsewhere, sizeof elsewhere, "%s/elsewhere.bin", dir);
    size_t size;
    unsigned char *sound = slurp(path, &size);
    spill(elsewhere, sound, size);
    assert_int_equal(unlink(path), 0);
    assert_int_equal(symlink(elsewhere, path), 0);
    td_study s;
    run(&s, &base, cache_dir, &compare_only);
    assert_int_equal(s.compare_origin, TD_FILM_BUILT);
    assert_true(strstr(s.cache_note, "symbolic link") != NULL);
    assert_sweep_same(&s.compare, &first.compare);
    td_study_free(&s);
    struct stat sb;
    assert_int_equal(lstat(path, &sb), 0);
    assert_true(S_ISREG(sb.st_mode));
    size_t after_size;
    unsigned char *after = slurp(elsewhere, &after_size);
    assert_int_equal(after_size, size);
    assert_memory_equal(after, sound, size);
    free(after);
    free(sound);
}

/* The mesh damping changes the dynamics, not the film: the compare part
 * is computed (and stored beside the first), equal to nothing cached. */
static void a_dynamics_key_is_a_miss(void **state)
{
    (void)state;
    td_params p = base;
    p.mesh_damping_ratio = base.mesh_damping_ratio * 2.0;
    td_study s;
    run(&s, &p, cache_dir, &compare_only);
    assert_int_equal(s.compare_origin, TD_FILM_BUILT);
    assert_int_equal(s.compare.n, first.compare.n);
    /* more damping: a smaller response somewhere on the range */
    bool differs = false;
    for (int i = 0; i < s.compare.n; i++)
        differs |= s.compare.up.pp_x[i] != first.compare.up.pp_x[i];
    assert_true(differs);
    td_study_free(&s);
    char prefix[64];
    snprintf(prefix, sizeof prefix, "%s%d-compare-", TD_STUDY_CACHE_PREFIX, TD_STUDY_CACHE_VERSION);
    assert_int_equal(count_files(prefix), 2);
}

/* A file under the part's name that holds another key (a hash collision,
 * a planted file) or a payload that does not unpack is not trusted, though
 * its checksum is right. */
static void a_foreign_file_is_not_trusted(void **state)
{
    (void)state;
    char *key = td_study_cache_key(TD_STUDY_PART_SWEEP, &base, "a foreign part");
    char *other = td_study_cache_key(TD_STUDY_PART_SWEEP, &base, "another part");
    assert_non_null(key);
    assert_non_null(other);
    td_error err;
    td_film_cache *c = td_film_cache_open(cache_dir, 0, 0.0, &err);
    assert_non_null(c);
    char path[600];
    td_study_cache_path(c, TD_STUDY_PART_SWEEP, key, path, sizeof path);
    const unsigned char junk[64] = {1, 2, 3};
    td_sweep_result r;
    char note[600];
    /* another key */
    assert_int_equal(td_study_part_write(path, TD_STUDY_PART_SWEEP, other, junk, sizeof junk, &err), TD_OK);
    assert_false(td_study_cache_load_sweep(c, TD_STUDY_PART_SWEEP, key, &r, note, sizeof note));
    assert_non_null(strstr(note, "other inputs"));
    /* another part under the same key */
    assert_int_equal(td_study_part_write(path, TD_STUDY_PART_MAP, key, junk, sizeof junk, &err), TD_OK);
    assert_false(td_study_cache_load_sweep(c, TD_STUDY_PART_SWEEP, key, &r, note, sizeof note));
    assert_non_null(strstr(note, "another part"));
    /* the right key and part, a payload that is no sweep */
    assert_int_equal(td_study_part_write(path, TD_STUDY_PART_SWEEP, key, junk, sizeof junk, &err), TD_OK);
    assert_false(td_study_cache_load_sweep(c, TD_STUDY_PART_SWEEP, key, &r, note, sizeof note));
    assert_non_null(strstr(note, "inconsistent"));
    /* and the container itself round-trips what it was given */
    void *back;
    size_t size;
    assert_int_equal(td_study_part_read(path, TD_STUDY_PART_SWEEP, key, &back, &size, &err), TD_OK);
    assert_int_equal(size, sizeof junk);
    assert_memory_equal(back, junk, sizeof junk);
    free(back);
    assert_int_equal(unlink(path), 0);
    td_film_cache_free(c);
    free(key);
    free(other);
}

/* --no-cache (a film cache without a directory): no part is read or kept,
 * not even in the default directory that holds this very part. */
static void no_cache_keeps_nothing(void **state)
{
    (void)state;
    setenv("TRIBODYN_CACHE_DIR", cache_dir, 1);
    const int before = count_files(TD_STUDY_CACHE_PREFIX);
    td_study s;
    run(&s, &base, "", &compare_only);
    unsetenv("TRIBODYN_CACHE_DIR");
    assert_int_equal(s.compare_origin, TD_FILM_BUILT);
    assert_sweep_same(&s.compare, &first.compare);
    td_study_free(&s);
    assert_int_equal(count_files(TD_STUDY_CACHE_PREFIX), before);
}

/* The cap counts the parts: under a cap of almost nothing, storing one
 * more file removes the least recently used ones. */
static void the_cap_counts_the_parts(void **state)
{
    (void)state;
    const int before = count_files(TD_STUDY_CACHE_PREFIX);
    assert_true(before >= TD_STUDY_PART_COUNT);
    char *key = td_study_cache_key(TD_STUDY_PART_COMPARE, &base, "a test's own part");
    assert_non_null(key);
    td_error err;
    td_film_cache *c = td_film_cache_open(cache_dir, 0, 1e-6, &err);
    assert_non_null(c);
    char note[600] = "";
    td_study_cache_store_sweep(c, TD_STUDY_PART_COMPARE, key, &first.compare, note, sizeof note);
    assert_string_equal(note, "");
    char kept[600];
    td_study_cache_path(c, TD_STUDY_PART_COMPARE, key, kept, sizeof kept);
    struct stat sb;
    assert_int_equal(lstat(kept, &sb), 0);
    /* only the file just written is left, of parts and film tables alike */
    assert_int_equal(count_files(TD_STUDY_CACHE_PREFIX), 1);
    assert_int_equal(count_files(TD_FILM_CACHE_PREFIX), 0);
    td_sweep_result back;
    assert_true(td_study_cache_load_sweep(c, TD_STUDY_PART_COMPARE, key, &back, note, sizeof note));
    assert_sweep_same(&back, &first.compare);
    td_sweep_free(&back);
    td_film_cache_free(c);
    free(key);
}

int main(void)
{
    /* in this order: the damage tests expect one file of the compare part,
     * the miss adds a second, the cap test empties the directory */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_second_study_reads_every_part_from_disk),
        cmocka_unit_test(an_output_key_is_a_hit),
        cmocka_unit_test(a_flipped_byte_is_rejected_and_replaced),
        cmocka_unit_test(a_short_file_is_rejected_and_replaced),
        cmocka_unit_test(a_symbolic_link_is_not_followed),
        cmocka_unit_test(a_foreign_file_is_not_trusted),
        cmocka_unit_test(no_cache_keeps_nothing),
        cmocka_unit_test(a_dynamics_key_is_a_miss),
        cmocka_unit_test(the_cap_counts_the_parts),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
