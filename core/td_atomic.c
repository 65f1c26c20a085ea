#include "td_atomic.h"

#include <errno.h>
#include <fcntl.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static void release(td_atomic_file *af)
{
    free(af->tmp_path);
    free(af->dest_path);
    af->tmp_path = af->dest_path = NULL;
    af->f = NULL;
}

td_status td_atomic_open(td_atomic_file *af, const char *path, td_error *err)
{
    af->f = NULL;
    af->tmp_path = af->dest_path = NULL;
    struct stat st, lst;
    bool exists = stat(path, &st) == 0;
    /* a link that does not resolve: writing "through" it would replace the
     * link with a plain file */
    if (!exists && lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode))
        return td_fail(err, TD_ERR_IO,
                       "cannot write '%s': it is a symbolic link to a file that cannot be reached; give the "
                       "file it should name, or remove the link",
                       path);
    if (exists && S_ISDIR(st.st_mode))
        return td_fail(err, TD_ERR_IO, "cannot write '%s': it is a directory; give a file name", path);
    if (exists && !S_ISREG(st.st_mode)) {
        /* A device, FIFO or socket (/dev/stdout, /dev/null, a pipe) cannot be
         * replaced by a rename, and as root the rename would succeed and put a
         * plain file in place of the device: write to it as it is. */
        af->dest_path = strdup(path);
        if (!af->dest_path)
            return td_fail(err, TD_ERR_NOMEM, "out of memory opening '%s'", path);
        af->f = fopen(path, "w");
        if (!af->f) {
            int e = errno;
            release(af);
            return td_fail(err, TD_ERR_IO, "cannot write '%s': %s", path, strerror(e));
        }
        return TD_OK;
    }
    /* through a symbolic link, replace the file it names and keep the link */
    char *target = exists && lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode) ? realpath(path, NULL) : NULL;
    const char *dest = target ? target : path;

    size_t n = strlen(dest);
    af->dest_path = strdup(dest);
    af->tmp_path = malloc(n + 16);
    free(target);
    if (!af->dest_path || !af->tmp_path) {
        release(af);
        return td_fail(err, TD_ERR_NOMEM, "out of memory opening '%s'", path);
    }
    memcpy(af->tmp_path, af->dest_path, n);
    memcpy(af->tmp_path + n, ".tmp-XXXXXX", 12);
    int fd = mkstemp(af->tmp_path);
    if (fd < 0) {
        int e = errno;
        release(af);
        return td_fail(err, TD_ERR_IO, "cannot write '%s': %s", path, strerror(e));
    }
    /* mkstemp makes the file 0600; give it the permissions a new file gets. */
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0) {
        /* not fatal: the file is still ours and complete */
    }
    af->f = fdopen(fd, "w");
    if (!af->f) {
        int e = errno;
        close(fd);
        unlink(af->tmp_path);
        release(af);
        return td_fail(err, TD_ERR_IO, "cannot write '%s': %s", path, strerror(e));
    }
    return TD_OK;
}

td_status td_atomic_commit(td_atomic_file *af, td_error *err)
{
    int failed_errno = 0;
    if (ferror(af->f) || fflush(af->f) != 0)
        failed_errno = errno ? errno : EIO;
    if (!failed_errno && af->tmp_path && fsync(fileno(af->f)) != 0 && errno != EINVAL)
        failed_errno = errno;
    if (fclose(af->f) != 0 && !failed_errno)
        failed_errno = errno ? errno : EIO;
    af->f = NULL;
    if (!failed_errno && af->tmp_path && rename(af->tmp_path, af->dest_path) != 0)
        failed_errno = errno;
    if (failed_errno) {
        if (af->tmp_path)
            unlink(af->tmp_path);
        td_fail(err, TD_ERR_IO, "cannot write '%s': %s%s", af->dest_path, strerror(failed_errno),
                af->tmp_path ? " (the previous file, if any, is unchanged)" : "");
        release(af);
        return TD_ERR_IO;
    }
    release(af);
    return TD_OK;
}

void td_atomic_abort(td_atomic_file *af)
{
    if (af->f)
        fclose(af->f);
    if (af->tmp_path)
        unlink(af->tmp_path);
    release(af);
}
