// Outputs: how bytes reach a path. An output never replaces what stands at its path: a
// regular file or a new path is written under a hidden temporary name beside it and renamed
// over it on commit (a new file gets 0666 & ~umask, a replaced one keeps its mode and owner);
// a character or block device, a FIFO or a pipe is written in place; a symlink is followed
// (its target is written, the link stays). The temporary names pending are kept in a fixed
// registry so that a signal handler can remove them. libc only.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#define IO_PATH_MAX 4096

// what io_out_open and io_out_probe return besides 0
typedef enum {
    IO_FAIL = -1,     // the reason is in err
    IO_READONLY = -2, // a regular file that may not be written: refused, left as it is
} IoStatus;

// io_out_open flags
enum {
    IO_OUT_SYNC =
        1, // fsync the temporary file before the rename (data that must survive power loss)
};

// one output being written; fill with io_out_open, end with io_out_commit or io_out_abort
typedef struct {
    FILE *f;                  // the stream to write (stdout for "-")
    const char *name;         // the path as given, for messages (borrowed)
    char target[IO_PATH_MAX]; // where the bytes end up: the path with its symlinks followed
    char tmp[IO_PATH_MAX];    // the temporary file beside target, "" when written in place
    int slot;                 // registry slot of tmp, -1 for none
    int flags;
    int err_no; // the first write error io_out_failed saw, 0 if none
} IoOut;

// open an output for path ("-" is stdout) with IO_OUT_* flags. Returns 0, IO_FAIL with
// "path: cannot write: reason" in err, or IO_READONLY with "path: read-only, not replaced"
// (nothing is created then). Safe to call from any thread; blocks on a FIFO with no reader.
int io_out_open(IoOut *o, const char *path, int flags, char *err, size_t errsz);

// true when the output goes through a temporary file and a rename (a regular file or a new
// path), false for stdout, a device, a FIFO or a pipe
bool io_out_renames(const IoOut *o);

// the path the bytes are written to until commit: the temporary file, or the target itself
// (for a program such as ffmpeg that opens it by name). "-" for stdout.
const char *io_out_path(const IoOut *o);

// true once a write to o->f has failed; call it right after writing (stdio keeps the error
// flag but not errno, which is kept here for io_out_commit's message)
bool io_out_failed(IoOut *o);

// finish the output: flush, check every error the stream saw, fsync when asked, close and
// rename into place. Returns 0, or -1 with "path: cannot write: reason" (e.g. File too
// large, No space left on device) in err and the temporary file removed. A no-op (0) on an
// output that is not open.
int io_out_commit(IoOut *o, char *err, size_t errsz);

// give the output up: close it and remove the temporary file (nothing changes at the path).
// A no-op on an output that is not open.
void io_out_abort(IoOut *o);

// check that an output could be made at path without making it (a temporary file is created
// and removed; a FIFO is not opened). Returns 0, IO_FAIL or IO_READONLY with the reason in err;
// errno holds the cause.
int io_out_probe(const char *path, char *err, size_t errsz);

// flush stdout and check it for errors not reported yet (a summary written to a full disk or
// a closed pipe). Returns 0, or -1 with "writing to stdout failed: reason" in err. Main thread.
int io_stdout_finish(char *err, size_t errsz);

// remove every temporary file still registered. Async-signal-safe (only unlink() on a fixed
// array): for a SIGINT or SIGTERM handler just before the process ends.
void io_remove_pending(void);
