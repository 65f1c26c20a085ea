/* tribodyn-mpi: tribodyn map and tribodyn sweep over MPI ranks (mpirun,
 * srun), with the options, checks and outputs of the tribodyn commands
 * (map_job.c, cmd_sweep.c) and the same results bit for bit.
 *
 * map: every rank parses and checks the whole map (td_map_prepare), then
 * takes rows from a counter at rank 0 (MPI_Fetch_and_op on a window: no
 * dispatcher, rank 0 computes too), one per free thread, and runs each with
 * td_map_row on that thread; rank 0 gathers the rows (td_sweep_pack) and
 * writes the outputs (map_job_output). A row is computed by the same code
 * from the same parameters wherever it runs, so the map is the one
 * tribodyn map computes.
 *
 * sweep: with continuation both ways, rank 0 sweeps up and rank 1 down
 * (each direction a chain of its own, the compared model beside it on the
 * rank's threads); rank 0 merges the down branch. Anything else is one
 * chain or values tribodyn sweep already spreads over the threads: rank 0
 * runs it, the other ranks wait.
 *
 * Faults: a rank that fails, or is interrupted (SIGINT, SIGTERM, SIGHUP),
 * raises a stop flag in rank 0's window; every rank polls it from its
 * progress reports (every POLL_MS at most) and stops; the statuses are then
 * exchanged, the failing rank prints its message, nothing is written and
 * every rank exits 1 (128 + the signal when interrupted). */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <locale.h>
#include <mpi.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli.h"
#include "map_job.h"
#include "sweep_job.h"
#include "td_ehl.h"
#include "td_film_cache.h"
#include "td_map_pack.h"
#include "td_pipeline.h"

#define POLL_MS 50.0
/* a row's bytes travel in pieces MPI's int counts can hold */
#define CHUNK_BYTES ((size_t)1 << 30)

enum { SLOT_NEXT, SLOT_STOP, SLOT_DONE, SLOT_TABLE, SLOT_SIGNAL, SLOTS };
enum { STOP_NONE = 0, STOP_CANCEL = 1, STOP_FAIL = 2 };
enum { TAG_HEAD = 1, TAG_DATA = 2 };

typedef struct {
    int rank, size;
    bool threaded;            /* MPI_THREAD_SERIALIZED: any thread may call MPI, one at a time */
    MPI_Win win;
    int64_t *slots;           /* rank 0's window: next row, stop, rows done */
    pthread_mutex_t lock;     /* the MPI calls of this rank's threads, and rank 0's progress line */
    atomic_int stop;          /* this rank has seen the stop flag */
    _Atomic double last_poll;
    long total;               /* rows (map) or 0 (sweep): rank 0's progress line */
    int signal;               /* the signal some rank got, read from the window by exchange() */
    cli_progress_state ps;
} dist;

/* The ranks that share this rank's node (MPI_COMM_TYPE_SHARED), counted
 * once by every rank after MPI_Init. */
static int node_ranks = 1;

/* The threads of a rank when --threads is not given: OMP_NUM_THREADS if
 * set; else the cores the rank is bound to (srun: its --cpus-per-task;
 * mpirun: one core each up to 2 ranks, a socket beyond), but no more than
 * its share of the node's cores, so that ranks bound to a socket (mpirun's
 * default above 2 ranks) do not run a socket's worth of threads each. */
static int rank_threads(void)
{
#ifdef _OPENMP
    const char *env = getenv("OMP_NUM_THREADS");
    if (env && env[0])
        return omp_get_max_threads();
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int share = cores > 0 ? (int)(cores / node_ranks) : 1;
    int bound = omp_get_num_procs();
    if (share < 1)
        share = 1;
    return bound < share ? bound : share;
#else
    return 1;
#endif
}

/* A rank that cannot go on (out of memory for its bookkeeping): the
 * message, then the whole job ends (mpirun reports the rank). */
static _Noreturn void die(const char *what)
{
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    fprintf(stderr, "tribodyn-mpi: rank %d: %s: ending the job\n", rank, what);
    fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, TD_EXIT_FAIL);
    abort(); /* MPI_Abort does not return */
}

/* ---- the stop flag, the counter ---- */

static int64_t slot_op(dist *d, int slot, int64_t value, MPI_Op op)
{
    int64_t out = 0;
    MPI_Fetch_and_op(&value, &out, MPI_INT64_T, 0, slot, op, d->win);
    MPI_Win_flush(0, d->win);
    return out;
}

static void dist_open(dist *d)
{
    MPI_Comm_rank(MPI_COMM_WORLD, &d->rank);
    MPI_Comm_size(MPI_COMM_WORLD, &d->size);
    int provided;
    MPI_Query_thread(&provided);
    d->threaded = provided >= MPI_THREAD_SERIALIZED;
    pthread_mutex_init(&d->lock, NULL);
    atomic_init(&d->stop, 0);
    atomic_init(&d->last_poll, 0.0);
    MPI_Aint bytes = d->rank == 0 ? SLOTS * (MPI_Aint)sizeof(int64_t) : 0;
    MPI_Win_allocate(bytes, sizeof(int64_t), MPI_INFO_NULL, MPI_COMM_WORLD, &d->slots, &d->win);
    if (d->rank == 0) {
        MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, d->win);
        for (int k = 0; k < SLOTS; k++)
            d->slots[k] = 0;
        MPI_Win_unlock(0, d->win);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    MPI_Win_lock_all(0, d->win);
}

static void dist_close(dist *d)
{
    MPI_Win_unlock_all(d->win);
    MPI_Win_free(&d->win);
    pthread_mutex_destroy(&d->lock);
}

/* The stop flag (the signal first, if one came: a rank that stops for the
 * flag reads the signal after it, and every rank then exits 128 + it). */
static void raise_stop_locked(dist *d, int why)
{
    atomic_store(&d->stop, 1);
    if (cli_interrupt_signal())
        slot_op(d, SLOT_SIGNAL, cli_interrupt_signal(), MPI_MAX);
    slot_op(d, SLOT_STOP, why, MPI_MAX);
}

static void raise_stop(dist *d, int why)
{
    pthread_mutex_lock(&d->lock);
    raise_stop_locked(d, why);
    pthread_mutex_unlock(&d->lock);
}

/* The progress callback of the work on every rank and thread: a signal
 * here stops every rank; every POLL_MS the stop flag is read (which also
 * lets rank 0's window progress where MPI needs its owner to call in), and
 * rank 0 shows the rows done. */
static int on_progress(void *user, double fraction, const char *what)
{
    (void)fraction;
    dist *d = user;
    if (cli_interrupted()) {
        if (!atomic_load(&d->stop))
            raise_stop(d, STOP_CANCEL);
        return 1;
    }
    if (atomic_load(&d->stop))
        return 1;
    double now = td_now_ms();
    if (now - atomic_load(&d->last_poll) < POLL_MS || pthread_mutex_trylock(&d->lock) != 0)
        return 0;
    atomic_store(&d->last_poll, now);
    int64_t stop = slot_op(d, SLOT_STOP, 0, MPI_NO_OP);
    if (!stop && d->rank == 0) {
        if (d->total > 0) {
            int64_t done = slot_op(d, SLOT_DONE, 0, MPI_NO_OP);
            cli_progress(&d->ps, (double)done / (double)d->total, "map");
        } else {
            cli_progress(&d->ps, fraction, what);
        }
    }
    pthread_mutex_unlock(&d->lock);
    if (stop) {
        atomic_store(&d->stop, 1);
        return 1;
    }
    return 0;
}

/* ---- statuses ---- */

typedef struct {
    int status;   /* STOP_NONE, STOP_CANCEL, STOP_FAIL */
    int signal;   /* the signal this rank got, 0 none */
} rank_status;

/* Every rank's status, waited for without blocking in MPI: a rank that is
 * interrupted while it waits for the others stops them too. */
static void exchange(dist *d, int status, rank_status *all)
{
    rank_status mine = {status, cli_interrupt_signal()};
    MPI_Request req;
    MPI_Iallgather(&mine, 2, MPI_INT, all, 2, MPI_INT, MPI_COMM_WORLD, &req);
    for (;;) {
        int flag = 0;
        pthread_mutex_lock(&d->lock);
        MPI_Test(&req, &flag, MPI_STATUS_IGNORE);
        if (!flag && cli_interrupted() && !atomic_load(&d->stop))
            raise_stop_locked(d, STOP_CANCEL);
        pthread_mutex_unlock(&d->lock);
        if (flag)
            break;
        struct timespec ts = {0, 5 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    /* complete (MPI_REQUEST_NULL now): returns at once */
    MPI_Wait(&req, MPI_STATUS_IGNORE);
    /* a signal that came to a rank after it had joined: in the window */
    pthread_mutex_lock(&d->lock);
    d->signal = (int)slot_op(d, SLOT_SIGNAL, 0, MPI_NO_OP);
    pthread_mutex_unlock(&d->lock);
}

/* What the ranks' statuses make of the job: 0 to go on, else the exit
 * status (1 failed, 128 + a signal). */
static int verdict(const dist *d, const rank_status *all)
{
    int fail = 0, cancel = 0, sig = 0;
    for (int k = 0; k < d->size; k++) {
        fail |= all[k].status == STOP_FAIL;
        cancel |= all[k].status == STOP_CANCEL;
        if (all[k].signal && !sig)
            sig = all[k].signal;
    }
    if (!sig)
        sig = d->signal;
    if (sig)
        return 128 + sig;
    return fail || cancel ? TD_EXIT_FAIL : TD_EXIT_OK;
}

static bool any_failed(const dist *d, const rank_status *all)
{
    for (int k = 0; k < d->size; k++)
        if (all[k].status == STOP_FAIL)
            return true;
    return false;
}

static void host_name(char *buf, size_t size)
{
    if (gethostname(buf, size) != 0)
        snprintf(buf, size, "?");
    buf[size - 1] = '\0';
}

/* ---- the setup's messages ---- */

/* Every rank parses the same command line and reads the same files: the
 * messages of a refusal would come once per rank. Ranks other than 0 keep
 * theirs (an unlinked temporary file) until the statuses are known, and
 * print them only when rank 0 did not say the same, i.e. ended otherwise
 * (a preset missing on one node). */
typedef struct {
    FILE *f;
    int saved;
    bool on;
} capture;

static capture setup_capture = {NULL, -1, false};

static void capture_begin(capture *c)
{
    fflush(stderr);
    c->f = tmpfile();
    c->saved = dup(STDERR_FILENO);
    c->on = c->f && c->saved >= 0 && dup2(fileno(c->f), STDERR_FILENO) >= 0;
}

static void capture_end(capture *c, bool show, int rank)
{
    if (!c->on)
        return;
    fflush(stderr);
    dup2(c->saved, STDERR_FILENO);
    close(c->saved);
    c->on = false;
    if (show) {
        rewind(c->f);
        char line[4096];
        while (fgets(line, sizeof line, c->f))
            fprintf(stderr, "[rank %d] %s", rank, line);
    }
    fclose(c->f);
}

/* The setup's exit statuses of all ranks; each rank returns the worst. */
static int setup_agree(int rc)
{
    int rank, size;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int *all = malloc((size_t)size * sizeof *all);
    if (!all)
        die("out of memory");
    MPI_Allgather(&rc, 1, MPI_INT, all, 1, MPI_INT, MPI_COMM_WORLD);
    int worst = 0;
    for (int k = 0; k < size; k++)
        if (all[k] > worst)
            worst = all[k];
    capture_end(&setup_capture, rank > 0 && rc != TD_EXIT_OK && rc != all[0], rank);
    free(all);
    return worst;
}

/* ---- map ---- */

typedef struct {
    pthread_mutex_t lock;
    td_status first;
    td_error err;
} first_error;

static void keep_error(first_error *fe, td_status st, const td_error *e)
{
    pthread_mutex_lock(&fe->lock);
    if (fe->first == TD_OK || (fe->first == TD_ERR_CANCELLED && st != TD_ERR_CANCELLED)) {
        fe->first = st;
        fe->err = *e;
    }
    pthread_mutex_unlock(&fe->lock);
}

/* This rank's rows: one per thread at a time, each taken from the counter. */
static void map_rows(dist *d, map_job *j, td_film_cache *cache, unsigned char *mine, first_error *fe)
{
    const int ny = j->m.spec.ny;
    /* NOLINTNEXTLINE(clang-analyzer-deadcode.DeadStores): read by the omp pragma, which the analyzer skips */
    const int threads = d->threaded ? j->m.spec.sweep.threads : 1;
#pragma omp parallel num_threads(threads)
    for (;;) {
        if (atomic_load(&d->stop) || cli_interrupted())
            break;
        pthread_mutex_lock(&d->lock);
        int64_t row = slot_op(d, SLOT_NEXT, 1, MPI_SUM);
        int64_t stop = slot_op(d, SLOT_STOP, 0, MPI_NO_OP);
        pthread_mutex_unlock(&d->lock);
        if (stop)
            atomic_store(&d->stop, 1);
        if (row >= ny || stop)
            break;
        td_progress pr = {on_progress, d};
        td_error e;
        td_error_clear(&e);
        td_status st = td_map_row(&j->p, &j->m, (int)row, cache, &pr, &e);
        if (st != TD_OK) {
            keep_error(fe, st, &e);
            raise_stop(d, st == TD_ERR_CANCELLED ? STOP_CANCEL : STOP_FAIL);
            break;
        }
        mine[row] = 1;
        pthread_mutex_lock(&d->lock);
        slot_op(d, SLOT_DONE, 1, MPI_SUM);
        pthread_mutex_unlock(&d->lock);
    }
}

/* The film tables the rows share, built once before the rows start: when
 * the y axis leaves the film as it is (the backlash, the STE, a damping
 * ratio), every row needs the tables of row 0 (one per x value when x
 * moves the film, one in all otherwise), and the first rows on every rank
 * would build the same tables at once. They are handed out like rows,
 * built into the disk cache (which every rank reads: TRIBODYN_CACHE_DIR on
 * a shared file system), and read by the rows. When y moves the film, a
 * row's tables are its own and its rank builds them. A table that fails
 * here fails again in its row, which reports it as tribodyn map would. */
static void map_tables(dist *d, const map_job *j, td_film_cache *cache)
{
    const td_params *p = &j->p;
    if (j->cli.no_cache || p->osc_enabled || !(p->film_stiffness || p->normal_damping || p->tangential_damping))
        return;
    const td_map_result *m = &j->m;
    td_params row0, row1, c00, c10, c01;
    if (td_sweep_params_at(p, &m->y, m->ys[0], &row0, NULL) != TD_OK ||
        td_sweep_params_at(p, &m->y, m->ys[1], &row1, NULL) != TD_OK ||
        td_sweep_params_at(&row0, &m->x, m->xs[0], &c00, NULL) != TD_OK ||
        td_sweep_params_at(&row0, &m->x, m->xs[1], &c10, NULL) != TD_OK ||
        td_sweep_params_at(&row1, &m->x, m->xs[0], &c01, NULL) != TD_OK)
        return;
    char k00[2048], k10[2048], k01[2048];
    td_film_key(&c00, k00, sizeof k00);
    td_film_key(&c10, k10, sizeof k10);
    td_film_key(&c01, k01, sizeof k01);
    if (strcmp(k00, k01) != 0)
        return;
    const int tables = strcmp(k00, k10) != 0 ? m->spec.nx : 1;
    /* NOLINTNEXTLINE(clang-analyzer-deadcode.DeadStores): read by the omp pragma, which the analyzer skips */
    const int threads = d->threaded ? m->spec.sweep.threads : 1;
#pragma omp parallel num_threads(threads)
    for (;;) {
        if (atomic_load(&d->stop) || cli_interrupted())
            break;
        pthread_mutex_lock(&d->lock);
        int64_t k = slot_op(d, SLOT_TABLE, 1, MPI_SUM);
        pthread_mutex_unlock(&d->lock);
        if (k >= tables)
            break;
        td_params cell;
        if (td_sweep_params_at(&row0, &m->x, m->xs[k], &cell, NULL) != TD_OK || td_film_cache_holds(cache, &cell))
            continue;
        td_model model;
        td_progress pr = {on_progress, d};
        if (td_model_build(&model, &cell, cache, &pr, NULL) == TD_OK)
            td_model_free(&model);
    }
}

static void send_bytes(const unsigned char *buf, size_t size, int tag)
{
    for (size_t off = 0; off < size; off += CHUNK_BYTES) {
        size_t n = size - off < CHUNK_BYTES ? size - off : CHUNK_BYTES;
        MPI_Send(buf + off, (int)n, MPI_BYTE, 0, tag, MPI_COMM_WORLD);
    }
}

static void recv_bytes(unsigned char *buf, size_t size, int source, int tag)
{
    for (size_t off = 0; off < size; off += CHUNK_BYTES) {
        size_t n = size - off < CHUNK_BYTES ? size - off : CHUNK_BYTES;
        MPI_Recv(buf + off, (int)n, MPI_BYTE, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
}

/* A rank's rows to rank 0: per row a header (row, bytes; bytes 0: the
 * rank could not pack it) and the packed row. */
static void send_rows(const map_job *j, const unsigned char *mine)
{
    for (int row = 0; row < j->m.spec.ny; row++) {
        if (!mine[row])
            continue;
        size_t size = td_sweep_pack_size(&j->m.rows[row]);
        unsigned char *buf = malloc(size);
        td_error e;
        if (buf && td_sweep_pack(&j->m.rows[row], buf, size, &e) != TD_OK) {
            free(buf);
            buf = NULL;
        }
        int64_t head[2] = {row, buf ? (int64_t)size : 0};
        MPI_Send(head, 2, MPI_INT64_T, 0, TAG_HEAD, MPI_COMM_WORLD);
        if (buf)
            send_bytes(buf, size, TAG_DATA);
        free(buf);
    }
}

/* Rank 0: the rows of the others, into the map. Every row is received
 * even after one failed, so that no rank waits on a send. */
static td_status receive_rows(map_job *j, const unsigned char *mine, td_error *err)
{
    const int ny = j->m.spec.ny;
    int expect = 0;
    for (int row = 0; row < ny; row++)
        expect += !mine[row];
    td_status st = TD_OK;
    for (int k = 0; k < expect; k++) {
        int64_t head[2];
        MPI_Status ms;
        MPI_Recv(head, 2, MPI_INT64_T, MPI_ANY_SOURCE, TAG_HEAD, MPI_COMM_WORLD, &ms);
        const int64_t row = head[0];
        const size_t size = (size_t)head[1];
        unsigned char *buf = size ? malloc(size) : NULL;
        if (size && !buf) {
            /* the row cannot be received, and its sender waits on it */
            cli_error(&j->cli, "out of memory for row %lld (%zu bytes) from rank %d", (long long)row, size,
                      ms.MPI_SOURCE);
            die("out of memory for a row");
        }
        if (buf)
            recv_bytes(buf, size, ms.MPI_SOURCE, TAG_DATA);
        if (st == TD_OK) {
            if (row < 0 || row >= ny || mine[row] || j->m.rows[row].values)
                st = td_fail(err, TD_ERR_INVALID, "rank %d sent row %lld, which is not one it computed",
                             ms.MPI_SOURCE, (long long)row);
            else if (!size)
                st = td_fail(err, TD_ERR_NOMEM, "rank %d could not pack row %lld: out of memory", ms.MPI_SOURCE,
                             (long long)row);
            else if ((st = td_sweep_unpack(buf, size, &j->m.rows[row], err)) != TD_OK)
                td_error_prefix(err, "row %lld from rank %d", (long long)row, ms.MPI_SOURCE);
        }
        free(buf);
    }
    return st;
}

static int mpi_map(int argc, char **argv)
{
    dist d;
    memset(&d, 0, sizeof d);
    MPI_Comm_rank(MPI_COMM_WORLD, &d.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &d.size);
    map_job j;
    bool done = false;
    if (d.rank > 0)
        capture_begin(&setup_capture);
    int rc = setup_agree(map_job_setup(&j, argc, argv, "tribodyn-mpi", d.size, &done));
    if (rc != TD_EXIT_OK || done) {
        map_job_free(&j); /* empty after a refusal */
        return rc;
    }
    /* the threads of a rank: --threads, else OMP_NUM_THREADS, else the
     * cores it is bound to (mpirun binds a rank to a core by default, srun
     * to its --cpus-per-task) */
    if (j.spec.sweep.threads == 0) {
        j.m.spec.sweep.threads = rank_threads();
        td_film_cache *probe = td_film_cache_open(j.cli.no_cache ? "" : NULL, 0, j.p.cache_max_mb, NULL);
        j.estimate_s = td_map_estimate_s(&j.p, &j.m, d.size * j.m.spec.sweep.threads, probe, &j.tables_s);
        td_film_cache_free(probe);
    }
    double t0 = td_now_ms();
    dist_open(&d);
    d.total = j.m.spec.ny;
    first_error fe = {PTHREAD_MUTEX_INITIALIZER, TD_OK, {0}};
    int status = STOP_NONE;
    unsigned char *mine = calloc((size_t)j.m.spec.ny, 1);
    rank_status *all = malloc((size_t)d.size * sizeof *all);
    if (!mine || !all)
        die("out of memory");
    td_film_cache *cache = cli_film_cache(&j.cli, 0, &j.p);
    if (!cache) {
        fe.first = td_fail(&fe.err, TD_ERR_IO, "the film cache could not be opened (reported above)");
        raise_stop(&d, STOP_FAIL);
    } else {
        map_tables(&d, &j, cache);
    }
    /* every shared table in the cache before any row reads it (every rank
     * takes part, a failed one too) */
    exchange(&d, fe.first != TD_OK ? STOP_FAIL : cli_interrupted() ? STOP_CANCEL : STOP_NONE, all);
    if (fe.first == TD_OK && verdict(&d, all) == TD_EXIT_OK)
        map_rows(&d, &j, cache, mine, &fe);
    td_film_cache_free(cache);
    if (fe.first != TD_OK)
        status = fe.first == TD_ERR_CANCELLED ? STOP_CANCEL : STOP_FAIL;
    else if (cli_interrupted())
        status = STOP_CANCEL;
    exchange(&d, status, all);
    if (d.rank == 0)
        cli_progress_done(&d.ps);
    rc = verdict(&d, all);
    if (rc != TD_EXIT_OK) {
        char host[256];
        host_name(host, sizeof host);
        if (status == STOP_FAIL)
            cli_error(&j.cli, "%s (rank %d of %d, on %s)", fe.err.msg, d.rank, d.size, host);
        else if (d.rank == 0 && !any_failed(&d, all))
            cli_error(&j.cli, "the map was cancelled");
    } else if (d.rank > 0) {
        send_rows(&j, mine);
    } else {
        td_error e;
        if (receive_rows(&j, mine, &e) != TD_OK) {
            cli_error(&j.cli, "%s", e.msg);
            rc = TD_EXIT_FAIL;
        } else {
            j.m.rows_done = j.m.spec.ny;
            j.m.map_ms = td_now_ms() - t0;
            rc = map_job_output(&j);
        }
    }
    free(all);
    free(mine);
    dist_close(&d);
    map_job_free(&j);
    /* rank 0's outputs decide for every rank */
    MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return rc;
}

/* ---- sweep ---- */

typedef struct {
    dist d;
    double t0;
} sweep_dist;

/* Moves the down branches of `from` (a sweep down) into `to` (the same
 * sweep up), which becomes the sweep both ways. */
static void merge_down(td_sweep_result *to, td_sweep_result *from)
{
    to->down = from->down;
    to->compare_down = from->compare_down;
    to->delta_down = from->delta_down;
    to->has_down = true;
    to->opts.direction = TD_SWEEP_BOTH;
    memset(&from->down, 0, sizeof from->down);
    memset(&from->compare_down, 0, sizeof from->compare_down);
    memset(&from->delta_down, 0, sizeof from->delta_down);
    from->has_down = false;
}

static td_status mpi_sweep_run(sweep_runner *self, const td_params *p, const char *param, double from, double to,
                               int steps, const td_sweep_opts *o, td_film_cache *cache, td_sweep_result *r,
                               const td_progress *progress, td_error *err)
{
    (void)progress;
    sweep_dist *sd = self->user;
    dist *d = &sd->d;
    memset(r, 0, sizeof *r);
    int rc = setup_agree(TD_EXIT_OK);
    self->reported = true;
    if (rc != TD_EXIT_OK) {
        self->exit_status = rc;
        return TD_ERR_INVALID;
    }
    sd->t0 = td_now_ms();
    dist_open(d);
    d->total = 0;
    const bool split = o->continuation && o->direction == TD_SWEEP_BOTH && d->size >= 2;
    td_sweep_opts mine = *o;
    if (split)
        mine.direction = d->rank == 0 ? TD_SWEEP_UP : TD_SWEEP_DOWN;
    if (mine.threads == 0)
        mine.threads = rank_threads();
    const bool works = d->rank == 0 || (split && d->rank == 1);
    td_status st = TD_OK;
    td_error e;
    td_error_clear(&e);
    td_progress pr = {on_progress, d};
    if (works) {
        st = td_sweep_run(p, param, from, to, steps, &mine, cache, r, &pr, &e);
        if (st != TD_OK)
            raise_stop(d, st == TD_ERR_CANCELLED ? STOP_CANCEL : STOP_FAIL);
    }
    int status = st == TD_OK ? (cli_interrupted() ? STOP_CANCEL : STOP_NONE)
                             : st == TD_ERR_CANCELLED ? STOP_CANCEL : STOP_FAIL;
    rank_status all[2048];
    rank_status *allp = d->size <= 2048 ? all : malloc((size_t)d->size * sizeof *allp);
    if (!allp)
        die("out of memory");
    exchange(d, status, allp);
    if (d->rank == 0)
        cli_progress_done(&d->ps);
    rc = verdict(d, allp);
    const bool failed_elsewhere = any_failed(d, allp);
    if (allp != all)
        free(allp);
    if (rc != TD_EXIT_OK) {
        td_sweep_free(r);
        dist_close(d);
        char host[256];
        host_name(host, sizeof host);
        if (status == STOP_FAIL)
            fprintf(stderr, "tribodyn sweep: %s (rank %d of %d, on %s)\n", e.msg, d->rank, d->size, host);
        else if (d->rank == 0 && !failed_elsewhere)
            fprintf(stderr, "tribodyn sweep: the sweep was cancelled\n");
        self->exit_status = rc;
        return TD_ERR_CANCELLED;
    }
    if (split && d->rank == 1) {
        size_t size = td_sweep_pack_size(r);
        unsigned char *buf = malloc(size);
        int64_t head[2] = {1, buf && td_sweep_pack(r, buf, size, &e) == TD_OK ? (int64_t)size : 0};
        MPI_Send(head, 2, MPI_INT64_T, 0, TAG_HEAD, MPI_COMM_WORLD);
        if (head[1])
            send_bytes(buf, size, TAG_DATA);
        free(buf);
    } else if (split && d->rank == 0) {
        int64_t head[2];
        MPI_Recv(head, 2, MPI_INT64_T, 1, TAG_HEAD, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        unsigned char *buf = head[1] ? malloc((size_t)head[1]) : NULL;
        if (head[1] && !buf)
            die("out of memory for the down sweep");
        if (buf)
            recv_bytes(buf, (size_t)head[1], 1, TAG_DATA);
        td_sweep_result down;
        if (!buf)
            st = td_fail(err, TD_ERR_NOMEM, "rank 1 could not pack the down sweep: out of memory");
        else if ((st = td_sweep_unpack(buf, (size_t)head[1], &down, err)) == TD_OK) {
            merge_down(r, &down);
            td_sweep_free(&down);
        }
        free(buf);
        if (st != TD_OK) {
            td_sweep_free(r);
            fprintf(stderr, "tribodyn sweep: %s\n", err->msg);
        }
    }
    if (d->rank == 0)
        r->sweep_ms = td_now_ms() - sd->t0;
    dist_close(d);
    /* rank 0's merge decides for every rank */
    int ok = st == TD_OK;
    MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (!ok) {
        td_sweep_free(r);
        self->exit_status = TD_EXIT_FAIL;
        return TD_ERR_INVALID;
    }
    return TD_OK;
}

static int mpi_sweep(int argc, char **argv)
{
    sweep_dist sd;
    memset(&sd, 0, sizeof sd);
    MPI_Comm_rank(MPI_COMM_WORLD, &sd.d.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &sd.d.size);
    sweep_runner runner = {mpi_sweep_run, &sd, sd.d.rank > 0, false, 0};
    if (sd.d.rank > 0)
        capture_begin(&setup_capture);
    int rc = sweep_command(argc, argv, &runner);
    /* refused before the computation (usage, bad input, help): the
     * others learn it here, as they would have in mpi_sweep_run */
    if (!runner.reported)
        rc = setup_agree(rc);
    return rc;
}

/* ---- main ---- */

static void usage(FILE *f)
{
    fputs("usage: mpirun -n RANKS tribodyn-mpi map|sweep [options]   (or srun tribodyn-mpi ... under Slurm)\n"
          "\n"
          "tribodyn map and tribodyn sweep over MPI ranks: the same options, checks and outputs\n"
          "(tribodyn map --help, tribodyn sweep --help), written by rank 0. A map's rows are handed\n"
          "out to the ranks one at a time (one per thread of a rank: OMP_NUM_THREADS or --threads,\n"
          "else the cores the rank is bound to); a sweep both ways runs up on rank 0 and down on\n"
          "rank 1. Film tables are shared through the disk cache: put TRIBODYN_CACHE_DIR on a file\n"
          "system every node sees. docs/guide.md, Running on a cluster.\n",
          f);
}

int main(int argc, char **argv)
{
    static char out_buffer[1 << 20];
    cli_hold_closed_stdio();
    int provided = MPI_THREAD_SINGLE;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
    int rank;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm local;
    if (MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &local) == MPI_SUCCESS) {
        MPI_Comm_size(local, &node_ranks);
        MPI_Comm_free(&local);
    }
    /* rank 0 speaks for the job: the others' stdout goes nowhere */
    if (rank > 0 && !freopen("/dev/null", "w", stdout))
        die("cannot open /dev/null for stdout");
    if (!isatty(STDOUT_FILENO))
        setvbuf(stdout, out_buffer, _IOFBF, sizeof out_buffer);
    setlocale(LC_ALL, "C");
    td_ehl_runtime_init();
    int rc;
    const char *cmd = argc > 1 ? argv[1] : "";
    if (strcmp(cmd, "map") == 0 || strcmp(cmd, "sweep") == 0) {
        cli_install_interrupt();
        rc = strcmp(cmd, "map") == 0 ? mpi_map(argc - 1, argv + 1) : mpi_sweep(argc - 1, argv + 1);
        rc = cli_finish_stdout("tribodyn-mpi", rc);
        if (cli_interrupt_signal())
            rc = 128 + cli_interrupt_signal();
    } else if (strcmp(cmd, "--version") == 0 && argc == 2) {
        if (rank == 0)
            printf("tribodyn-mpi %s\n", TD_VERSION);
        rc = cli_finish_stdout("tribodyn-mpi", TD_EXIT_OK);
    } else if ((strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) && argc == 2) {
        if (rank == 0)
            usage(stdout);
        rc = cli_finish_stdout("tribodyn-mpi", TD_EXIT_OK);
    } else {
        if (rank == 0) {
            if (cmd[0])
                fprintf(stderr, "tribodyn-mpi: unknown command '%s' (map or sweep)\n\n", cmd);
            usage(stderr);
        }
        rc = TD_EXIT_USAGE;
    }
    MPI_Finalize();
    return rc;
}
