/* The one writer of every file tribodyn writes (CSV, JSON, figures,
 * presets, the film cache), whatever the destination is:
 * - a regular file is replaced atomically: written to a temporary file
 *   beside it, flushed to disk, renamed over it. A reader sees the old file
 *   or the complete new one; a failure (full disk, a signal) leaves the old
 *   file intact. The new file keeps the old one's mode, and its owner and
 *   group where the process may set them.
 * - a symbolic link is written through: the file it names is replaced and
 *   the link stays a link. A link that does not resolve is refused, never
 *   replaced by a plain file.
 * - a character device or FIFO is written in place. A FIFO nobody reads is
 *   refused after a short wait; /dev/stdout, /dev/fd/N and /proc/self/fd/N
 *   write to the descriptor itself (a pipe or a socket), refused when it is
 *   closed.
 * Temporary files are registered so that a signal handler can remove them
 * (td_atomic_remove_temporaries), and a commit after an interrupt keeps the
 * old file. */
#ifndef TD_ATOMIC_H
#define TD_ATOMIC_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <sys/types.h>

#include "td_status.h"

typedef struct {
    FILE *f;         /* write here between open and commit */
    char *tmp_path;  /* NULL when written in place */
    char *dest_path;
    int slot;        /* the temporary's place in the signal-safe registry, or -1 */
} td_atomic_file;

enum {
    /* The film cache's own directory: the entry itself is replaced, never
     * written through (a link planted there must not redirect the write to
     * another user's file), and the new file is 0600. */
    TD_ATOMIC_PRIVATE = 1
};

td_status td_atomic_open(td_atomic_file *af, const char *path, td_error *err);
td_status td_atomic_open_flags(td_atomic_file *af, const char *path, int flags, td_error *err);

/* Flushes, syncs, closes and renames; on any failure, or after the
 * interrupt flag was raised, removes the temporary file and reports why
 * (TD_ERR_CANCELLED for the interrupt). The struct is released either way. */
td_status td_atomic_commit(td_atomic_file *af, td_error *err);

/* Closes and removes the temporary file; the destination is untouched. */
void td_atomic_abort(td_atomic_file *af);

/* The process's interrupt flag (set by its signal handler): a commit after
 * it was raised keeps the old file, and the wait for a FIFO's reader ends. */
void td_atomic_set_interrupt(const atomic_int *flag);

/* Removes every temporary file still open. Async-signal-safe: for a signal
 * handler that ends the process. */
void td_atomic_remove_temporaries(void);

/* What a path names, for telling whether two paths are one file before any
 * of them is written: the file's device and inode when it exists (through
 * links), else its directory's and its name. */
typedef struct {
    dev_t dev;
    ino_t ino;
    bool exists;
    char name[256];
} td_file_id;

bool td_file_identify(const char *path, td_file_id *id);
bool td_file_id_same(const td_file_id *a, const td_file_id *b);

#endif
