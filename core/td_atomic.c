#include "td_atomic.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

enum {
    FIFO_WAIT_MS = 2000, /* a reader that has not come by then is not coming */
    SLOTS = 64           /* temporaries open at once that a signal can remove */
};

/* ---- the temporaries a signal handler removes ----
 * Fixed buffers, so that the handler reads no memory that a thread may be
 * freeing; a slot is published only once its path is complete. */
static char slot_path[SLOTS][PATH_MAX];
static int slot_used[SLOTS];
static pthread_mutex_t slot_lock = PTHREAD_MUTEX_INITIALIZER;
static const atomic_int *interrupt_flag;

void td_atomic_set_interrupt(const atomic_int *flag)
{
    interrupt_flag = flag;
}

static bool interrupted(void)
{
    return interrupt_flag && atomic_load(interrupt_flag);
}

void td_atomic_remove_temporaries(void)
{
    for (int i = 0; i < SLOTS; i++)
        if (__atomic_load_n(&slot_used[i], __ATOMIC_ACQUIRE))
            unlink(slot_path[i]);
}

static int slot_take(const char *path)
{
    if (strlen(path) >= PATH_MAX)
        return -1;
    pthread_mutex_lock(&slot_lock);
    int i = 0;
    while (i < SLOTS && __atomic_load_n(&slot_used[i], __ATOMIC_RELAXED))
        i++;
    if (i < SLOTS) {
        strcpy(slot_path[i], path);
        __atomic_store_n(&slot_used[i], 1, __ATOMIC_RELEASE);
    }
    pthread_mutex_unlock(&slot_lock);
    return i < SLOTS ? i : -1;
}

static void slot_release(int i)
{
    if (i >= 0)
        __atomic_store_n(&slot_used[i], 0, __ATOMIC_RELEASE);
}

/* A signal between creating a temporary and registering it (or between
 * removing it and releasing its slot) must not find it unregistered. */
static void block_signals(sigset_t *old)
{
    sigset_t all;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, old);
}

static void restore_signals(const sigset_t *old)
{
    pthread_sigmask(SIG_SETMASK, old, NULL);
}

/* ---- opening ---- */

static void release(td_atomic_file *af)
{
    free(af->tmp_path);
    free(af->dest_path);
    af->tmp_path = af->dest_path = NULL;
    af->f = NULL;
    af->slot = -1;
}

static td_status refuse(td_atomic_file *af, td_error *err, td_status code, const char *path, const char *why)
{
    char shown[320];
    release(af);
    return td_fail(err, code, "cannot write '%s': %s", td_short_path(path, shown, sizeof shown), why);
}

static td_status refuse_errno(td_atomic_file *af, td_error *err, const char *path, int e)
{
    return refuse(af, err, e == ENOMEM ? TD_ERR_NOMEM : TD_ERR_IO, path, strerror(e));
}

/* stdio's own descriptors must not be taken by an output file: with
 * stdout closed, a file opened on descriptor 1 would receive the summary. */
static int above_stdio(int fd)
{
    if (fd < 0 || fd > 2)
        return fd;
    int moved = fcntl(fd, F_DUPFD_CLOEXEC, 3);
    int e = errno;
    close(fd);
    errno = e;
    return moved;
}

static td_status open_stream(td_atomic_file *af, const char *path, int fd, td_error *err)
{
    af->f = fdopen(fd, "w");
    if (!af->f) {
        int e = errno;
        close(fd);
        return refuse_errno(af, err, path, e);
    }
    return TD_OK;
}

/* /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N: the descriptor N */
static int named_descriptor(const char *path)
{
    if (strcmp(path, "/dev/stdout") == 0)
        return 1;
    if (strcmp(path, "/dev/stderr") == 0)
        return 2;
    const char *digits = strncmp(path, "/dev/fd/", 8) == 0            ? path + 8
                         : strncmp(path, "/proc/self/fd/", 14) == 0 ? path + 14
                                                                     : NULL;
    if (!digits || !*digits || strspn(digits, "0123456789") != strlen(digits) || strlen(digits) > 6)
        return -1;
    return atoi(digits); /* NOLINT(cert-err34-c): at most six digits, checked above */
}

static td_status open_descriptor(td_atomic_file *af, const char *path, int n, td_error *err)
{
    int fl = fcntl(n, F_GETFL);
    if (fl < 0)
        return refuse(af, err, TD_ERR_IO, path,
                      n == 1 ? "standard output is closed; give a file name instead" : "that descriptor is closed");
    if ((fl & O_ACCMODE) == O_RDONLY)
        return refuse(af, err, TD_ERR_IO, path,
                      n == 1 ? "standard output is closed (or open for reading only); give a file name instead"
                             : "that descriptor is closed or open for reading only");
    af->dest_path = strdup(path);
    int fd = af->dest_path ? fcntl(n, F_DUPFD_CLOEXEC, 3) : -1;
    if (fd < 0)
        return refuse_errno(af, err, path, af->dest_path ? errno : ENOMEM);
    return open_stream(af, path, fd, err);
}

/* A device or FIFO: written as it is (a rename would put a plain file in
 * place of the device, and as root it would succeed). */
static td_status open_in_place(td_atomic_file *af, const char *path, const struct stat *st, td_error *err)
{
    int fd = -1;
    if (S_ISSOCK(st->st_mode)) {
        /* a listening Unix socket (a collector, a logger): connect and send */
        struct sockaddr_un sa = {.sun_family = AF_UNIX};
        if (strlen(path) >= sizeof sa.sun_path)
            return refuse(af, err, TD_ERR_IO, path, "it is a socket whose name is too long to connect to");
        strcpy(sa.sun_path, path);
        fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
        if (fd >= 0 && connect(fd, (const struct sockaddr *)&sa, sizeof sa) != 0) {
            int e = errno;
            close(fd);
            return refuse(af, err, TD_ERR_IO, path,
                          e == ECONNREFUSED ? "it is a socket and nothing listens on it; start its listener first"
                          : e == EPROTOTYPE ? "it is a datagram socket; give a stream socket, a file or a FIFO"
                                            : strerror(e));
        }
    } else if (S_ISFIFO(st->st_mode)) {
        /* O_NONBLOCK: an open for writing fails at once (ENXIO) while the
         * FIFO has no reader, instead of waiting for one forever */
        for (int waited = 0;; waited += 20) {
            fd = open(path, O_WRONLY | O_NONBLOCK | O_CLOEXEC);
            if (fd >= 0 || errno != ENXIO)
                break;
            if (interrupted()) {
                release(af);
                return td_fail(err, TD_ERR_CANCELLED, "interrupted while waiting for a reader of the FIFO");
            }
            if (waited >= FIFO_WAIT_MS)
                return refuse(af, err, TD_ERR_IO, path,
                              "it is a FIFO and nothing read from it for 2 s; start its reader first, or give a "
                              "file name");
            nanosleep(&(struct timespec){0, 20 * 1000000L}, NULL);
        }
    } else {
        fd = open(path, O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    }
    if (fd < 0)
        return refuse_errno(af, err, path, errno);
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0)
        fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    fd = above_stdio(fd);
    if (fd < 0)
        return refuse_errno(af, err, path, errno);
    af->dest_path = strdup(path);
    if (!af->dest_path) {
        close(fd);
        return refuse_errno(af, err, path, ENOMEM);
    }
    return open_stream(af, path, fd, err);
}

/* A temporary beside dest, created with O_EXCL (the kernel applies the
 * umask: no process-wide umask juggling while other threads create files). */
static int create_temporary(const char *dest, char *tmp, size_t size, mode_t mode)
{
    static unsigned counter;
    const char *slash = strrchr(dest, '/');
    size_t dir_len = slash ? (size_t)(slash - dest) + 1 : 0;
    /* NAME.tmp-XXXXXX, or a short name when NAME leaves no room for the suffix */
    bool short_name = strlen(dest + dir_len) + 12 > NAME_MAX;
    for (int attempt = 0; attempt < 100; attempt++) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        uint64_t r = ((uint64_t)ts.tv_nsec * 2654435761u) ^ ((uint64_t)getpid() << 20) ^
                     __atomic_add_fetch(&counter, 1, __ATOMIC_RELAXED) * 0x9e3779b97f4a7c15ull;
        char suffix[7];
        for (int i = 0; i < 6; i++, r /= 36)
            suffix[i] = "0123456789abcdefghijklmnopqrstuvwxyz"[r % 36];
        suffix[6] = '\0';
        int n = short_name ? snprintf(tmp, size, "%.*s.tribodyn.tmp-%s", (int)dir_len, dest, suffix)
                           : snprintf(tmp, size, "%s.tmp-%s", dest, suffix);
        if (n < 0 || (size_t)n >= size) {
            errno = ENAMETOOLONG;
            return -1;
        }
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, mode);
        if (fd >= 0 || errno != EEXIST)
            return fd;
    }
    errno = EEXIST;
    return -1;
}

static td_status open_replacement(td_atomic_file *af, const char *shown_path, const char *dest,
                                  const struct stat *old, int flags, td_error *err)
{
    af->dest_path = strdup(dest);
    af->tmp_path = malloc(PATH_MAX);
    if (!af->dest_path || !af->tmp_path)
        return refuse_errno(af, err, shown_path, ENOMEM);
    sigset_t mask;
    block_signals(&mask);
    int fd = create_temporary(dest, af->tmp_path, PATH_MAX, (flags & TD_ATOMIC_PRIVATE) ? 0600 : 0666);
    int e = errno;
    if (fd >= 0)
        af->slot = slot_take(af->tmp_path);
    restore_signals(&mask);
    if (fd < 0) {
        free(af->tmp_path);
        af->tmp_path = NULL;
        return refuse_errno(af, err, shown_path, e);
    }
    if (old && !(flags & TD_ATOMIC_PRIVATE)) {
        /* the replacement is the same file to its users: owner, group, mode
         * (chown first: it may clear the set-id bits that chmod restores) */
        if ((old->st_uid != geteuid() || old->st_gid != getegid()) && fchown(fd, old->st_uid, old->st_gid) != 0 &&
            fchown(fd, (uid_t)-1, old->st_gid) != 0) {
            /* not ours to give away: the file is ours, complete, and keeps its mode */
        }
        if (fchmod(fd, old->st_mode & 07777) != 0) {
            /* the kernel's default mode stays, which is what a new file gets */
        }
    }
    fd = above_stdio(fd);
    af->f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!af->f) {
        e = errno;
        if (fd >= 0)
            close(fd);
        td_atomic_abort(af);
        return refuse_errno(af, err, shown_path, e);
    }
    return TD_OK;
}

td_status td_atomic_open(td_atomic_file *af, const char *path, td_error *err)
{
    return td_atomic_open_flags(af, path, 0, err);
}

td_status td_atomic_open_flags(td_atomic_file *af, const char *path, int flags, td_error *err)
{
    af->f = NULL;
    af->tmp_path = af->dest_path = NULL;
    af->slot = -1;
    if (!path[0])
        return td_fail(err, TD_ERR_IO, "cannot write '': the file name is empty");
    if (strlen(path) >= PATH_MAX - 32) {
        char shown[320];
        return td_fail(err, TD_ERR_IO, "cannot write '%s': the path is too long (%zu characters; at most %d)",
                       td_short_path(path, shown, sizeof shown), strlen(path), PATH_MAX - 33);
    }
    bool private = flags & TD_ATOMIC_PRIVATE;
    int n = private ? -1 : named_descriptor(path);
    if (n >= 0)
        return open_descriptor(af, path, n, err);
    struct stat lst, st;
    if (lstat(path, &lst) != 0) {
        if (errno != ENOENT)
            return refuse_errno(af, err, path, errno);
        return open_replacement(af, path, path, NULL, flags, err);
    }
    if (private) /* the cache's entry is replaced, whatever was put there */
        return open_replacement(af, path, path, S_ISREG(lst.st_mode) ? &lst : NULL, flags, err);
    if (!S_ISLNK(lst.st_mode))
        st = lst;
    else if (stat(path, &st) != 0)
        return refuse(af, err, TD_ERR_IO, path,
                      "it is a symbolic link to a file that cannot be reached; give the file it should name, "
                      "or remove the link");
    if (S_ISDIR(st.st_mode))
        return refuse(af, err, TD_ERR_IO, path, "it is a directory; give a file name");
    if (!S_ISREG(st.st_mode))
        return open_in_place(af, path, &st, err);
    if (!S_ISLNK(lst.st_mode))
        return open_replacement(af, path, path, &st, flags, err);
    /* through the link: the file it names is replaced, the link stays */
    char *target = realpath(path, NULL);
    if (!target)
        return refuse_errno(af, err, path, errno);
    td_status r = open_replacement(af, path, target, &st, flags, err);
    free(target);
    return r;
}

/* ---- finishing ---- */

static void remove_temporary(td_atomic_file *af)
{
    if (!af->tmp_path)
        return;
    sigset_t mask;
    block_signals(&mask);
    unlink(af->tmp_path);
    slot_release(af->slot);
    af->slot = -1;
    restore_signals(&mask);
}

td_status td_atomic_commit(td_atomic_file *af, td_error *err)
{
    int failed_errno = 0;
    /* errno is not cleared: a write that failed earlier (ferror) left its
     * reason there, which fflush does not repeat */
    if (ferror(af->f) || fflush(af->f) != 0)
        failed_errno = errno ? errno : EIO;
    if (!failed_errno && af->tmp_path && fsync(fileno(af->f)) != 0 && errno != EINVAL)
        failed_errno = errno;
    if (fclose(af->f) != 0 && !failed_errno)
        failed_errno = errno ? errno : EIO;
    af->f = NULL;
    char shown[320];
    td_short_path(af->dest_path, shown, sizeof shown);
    if (!failed_errno && interrupted()) {
        remove_temporary(af);
        td_fail(err, TD_ERR_CANCELLED, "interrupted before '%s' was complete%s", shown,
                af->tmp_path ? ": it is left as it was" : "");
        release(af);
        return TD_ERR_CANCELLED;
    }
    if (!failed_errno && af->tmp_path && rename(af->tmp_path, af->dest_path) != 0)
        failed_errno = errno;
    if (failed_errno) {
        remove_temporary(af);
        td_fail(err, TD_ERR_IO, "cannot write '%s': %s%s", shown, strerror(failed_errno),
                af->tmp_path ? " (the previous file, if any, is unchanged)" : "");
        release(af);
        return TD_ERR_IO;
    }
    slot_release(af->slot);
    release(af);
    return TD_OK;
}

void td_atomic_abort(td_atomic_file *af)
{
    if (af->f)
        fclose(af->f);
    af->f = NULL;
    remove_temporary(af);
    release(af);
}

/* ---- one file or two ---- */

bool td_file_identify(const char *path, td_file_id *id)
{
    memset(id, 0, sizeof *id);
    struct stat st;
    if (stat(path, &st) == 0) {
        id->dev = st.st_dev;
        id->ino = st.st_ino;
        id->exists = true;
        return true;
    }
    /* not there yet: the directory it would be made in, and its name */
    const char *slash = strrchr(path, '/');
    const char *name = slash ? slash + 1 : path;
    char dir[PATH_MAX];
    int n = slash ? snprintf(dir, sizeof dir, "%.*s", slash == path ? 1 : (int)(slash - path), path)
                  : snprintf(dir, sizeof dir, ".");
    if (n < 0 || (size_t)n >= sizeof dir || strlen(name) >= sizeof id->name || stat(dir, &st) != 0)
        return false;
    id->dev = st.st_dev;
    id->ino = st.st_ino;
    snprintf(id->name, sizeof id->name, "%s", name);
    return true;
}

bool td_file_id_same(const td_file_id *a, const td_file_id *b)
{
    return a->exists == b->exists && a->dev == b->dev && a->ino == b->ino && strcmp(a->name, b->name) == 0;
}
