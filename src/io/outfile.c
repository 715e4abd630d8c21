#include "outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

// --- the registry of pending temporary files ---------------------------------------------

// enough for every output of a command at once: run's two files, the PNG workers' frames,
// the video
#define IO_SLOTS 64

enum {
    SLOT_FREE,
    SLOT_BUSY, // claimed, its name being written: the handler leaves it alone
    SLOT_LIVE, // the file exists under slot_path: the handler removes it
};

static atomic_int slot_state[IO_SLOTS];
static char slot_path[IO_SLOTS][IO_PATH_MAX];
// set by io_remove_pending: no temporary file is created from then on
static atomic_int dying;
// threads between deciding to create a temporary file and registering it: the handler waits
// for them before its sweep, so a file another thread is creating is swept too
static atomic_int creating;
static atomic_uint name_counter;
// a stdout error already reported by io_out_commit
static bool stdout_reported;

static int slot_claim(void) {
    for (int i = 0; i < IO_SLOTS; i++) {
        int expect = SLOT_FREE;
        if (atomic_compare_exchange_strong(&slot_state[i], &expect, SLOT_BUSY)) {
            return i;
        }
    }
    return -1;
}

static void slot_release(int slot) {
    if (slot >= 0) {
        atomic_store(&slot_state[slot], SLOT_FREE);
    }
}

void io_remove_pending(void) {
    // every creation either sees dying and gives up, or is counted in creating before we
    // look: wait (briefly, bounded) for those to be registered, then sweep
    atomic_store(&dying, 1);
    for (int waited = 0; atomic_load(&creating) > 0 && waited < 100; waited++) {
        nanosleep(&(struct timespec){.tv_nsec = 1000000}, NULL);
    }
    for (int i = 0; i < IO_SLOTS; i++) {
        if (atomic_load(&slot_state[i]) == SLOT_LIVE) {
            unlink(slot_path[i]);
        }
    }
}

// --- paths ---------------------------------------------------------------------------------

// six letters that differ between calls, threads and processes
static void random_letters(char *x) {
    static const char abc[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t v = (uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 30) ^ ((uint64_t)getpid() << 40) ^
                 (uint64_t)atomic_fetch_add(&name_counter, 1) * 0x9E3779B97F4A7C15u;
    v ^= v >> 33;
    v *= 0xff51afd7ed558ccdu;
    v ^= v >> 33;
    for (int i = 0; i < 6; i++) {
        x[i] = abc[v % 62];
        v /= 62;
    }
}

// the length of path's folder part, with its slash (0 for a bare name)
static size_t dir_len(const char *path) {
    const char *slash = strrchr(path, '/');
    return slash ? (size_t)(slash - path) + 1 : 0;
}

// path with every symlink at its end followed, even to a target that does not exist yet.
// Returns 0 or an errno value.
static int follow_links(const char *path, char *out) {
    if (strlen(path) >= IO_PATH_MAX) {
        return ENAMETOOLONG;
    }
    strcpy(out, path);
    for (int depth = 0; depth < 40; depth++) {
        struct stat st;
        if (lstat(out, &st) != 0) {
            return errno == ENOENT ? 0 : errno;
        }
        if (!S_ISLNK(st.st_mode)) {
            return 0;
        }
        char link[IO_PATH_MAX];
        ssize_t k = readlink(out, link, sizeof link - 1);
        if (k < 0) {
            return errno;
        }
        link[k] = '\0';
        // a relative target is relative to the link's folder
        size_t keep = link[0] == '/' ? 0 : dir_len(out);
        if (keep + (size_t)k >= IO_PATH_MAX) {
            return ENAMETOOLONG;
        }
        memcpy(out + keep, link, (size_t)k + 1);
    }
    return ELOOP;
}

typedef enum {
    PLAN_NEW,      // nothing at the target: a temporary file, renamed
    PLAN_REPLACE,  // a regular file: a temporary file with its mode and owner, renamed
    PLAN_IN_PLACE, // a device, FIFO, pipe or socket: opened and written as it is
} Plan;

// where and how path is written; st gets the old file's status for PLAN_REPLACE
static int plan_for(const char *path, char *target, Plan *plan, struct stat *st, char *err,
                    size_t errsz) {
    if (path[0] == '\0') {
        errno = ENOENT;
        snprintf(err, errsz, "an output file name is empty");
        return IO_FAIL;
    }
    // stat follows every link, also /dev/stdout's to a pipe that no path names
    if (stat(path, st) == 0) {
        if (S_ISDIR(st->st_mode)) {
            errno = EISDIR;
            snprintf(err, errsz, "%s: cannot write: is a folder", path);
            return IO_FAIL;
        }
        if (!S_ISREG(st->st_mode)) {
            snprintf(target, IO_PATH_MAX, "%s", path);
            *plan = PLAN_IN_PLACE;
            return 0;
        }
    } else if (errno != ENOENT) {
        snprintf(err, errsz, "%s: cannot write: %s", path, strerror(errno));
        return IO_FAIL;
    }
    int e = follow_links(path, target);
    if (e != 0) {
        errno = e;
        snprintf(err, errsz, "%s: cannot write: %s", path, strerror(e));
        return IO_FAIL;
    }
    if (stat(target, st) != 0) {
        *plan = PLAN_NEW;
        return 0;
    }
    // no write permission or a read-only file system; root may write anything, so a file
    // without any write bit counts as read-only too
    if (faccessat(AT_FDCWD, target, W_OK, AT_EACCESS) != 0 || (st->st_mode & 0222) == 0) {
        errno = errno == EROFS ? EROFS : EACCES;
        snprintf(err, errsz, "%s: read-only, not replaced", path);
        return IO_READONLY;
    }
    *plan = PLAN_REPLACE;
    return 0;
}

// create the temporary file beside target and register it: 0666 & ~umask for a new file, the
// old file's owner and mode for a replacement. Returns the descriptor, or -1 with errno set.
static int temp_create(IoOut *o, Plan plan, const struct stat *old) {
    size_t dl = dir_len(o->target);
    int n =
        snprintf(o->tmp, sizeof o->tmp, "%.*s.%s.XXXXXX.tmp", (int)dl, o->target, o->target + dl);
    if (n < 0 || (size_t)n >= sizeof o->tmp) {
        o->tmp[0] = '\0';
        errno = ENAMETOOLONG;
        return -1;
    }
    char *letters = o->tmp + n - 10;
    o->slot = slot_claim();
    if (o->slot < 0) {
        o->tmp[0] = '\0';
        errno = EMFILE;
        return -1;
    }
    // no signal in this thread between creating the file and registering it
    sigset_t block, was;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    sigaddset(&block, SIGHUP);
    sigaddset(&block, SIGQUIT);
    sigaddset(&block, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &block, &was);
    int fd = -1;
    errno = EINTR; // the process is ending: no new temporary file
    atomic_fetch_add(&creating, 1);
    for (int tries = 0; tries < 100 && !atomic_load(&dying); tries++) {
        random_letters(letters);
        memcpy(slot_path[o->slot], o->tmp, (size_t)n + 1);
        mode_t mode = plan == PLAN_REPLACE ? 0600 : 0666;
        fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOCTTY, mode);
        if (fd >= 0) {
            atomic_store(&slot_state[o->slot], SLOT_LIVE);
            break;
        }
        if (errno != EEXIST) {
            break;
        }
    }
    int saved = errno;
    atomic_fetch_sub(&creating, 1);
    pthread_sigmask(SIG_SETMASK, &was, NULL);
    if (fd < 0) {
        slot_release(o->slot);
        o->slot = -1;
        o->tmp[0] = '\0';
        errno = saved;
        return -1;
    }
    if (plan == PLAN_REPLACE) {
        // the owner first (it clears set-id bits), then the mode; a user who may not give
        // the file away gets it as theirs, as any editor does
        if (old->st_uid != geteuid() || old->st_gid != getegid()) {
            (void)!fchown(fd, old->st_uid, old->st_gid);
        }
        fchmod(fd, old->st_mode & 07777);
    }
    return fd;
}

static void temp_remove(IoOut *o) {
    if (o->tmp[0]) {
        unlink(o->tmp);
        o->tmp[0] = '\0';
    }
    slot_release(o->slot);
    o->slot = -1;
}

// --- outputs -------------------------------------------------------------------------------

int io_out_open(IoOut *o, const char *path, int flags, char *err, size_t errsz) {
    *o = (IoOut){.name = path, .slot = -1, .flags = flags};
    if (strcmp(path, "-") == 0) {
        o->f = stdout;
        snprintf(o->target, sizeof o->target, "-");
        return 0;
    }
    Plan plan;
    struct stat st;
    int rc = plan_for(path, o->target, &plan, &st, err, errsz);
    if (rc != 0) {
        return rc;
    }
    int fd = plan == PLAN_IN_PLACE ? open(o->target, O_WRONLY | O_CLOEXEC | O_NOCTTY)
                                   : temp_create(o, plan, &st);
    if (fd < 0 || (o->f = fdopen(fd, "w")) == NULL) {
        snprintf(err, errsz, "%s: cannot write: %s", path, strerror(errno));
        if (fd >= 0) {
            close(fd);
        }
        temp_remove(o);
        return IO_FAIL;
    }
    return 0;
}

bool io_out_renames(const IoOut *o) {
    return o->tmp[0] != '\0';
}

const char *io_out_path(const IoOut *o) {
    return o->tmp[0] ? o->tmp : o->target;
}

bool io_out_failed(IoOut *o) {
    if (o->err_no == 0 && o->f && ferror(o->f)) {
        o->err_no = errno ? errno : EIO;
    }
    return o->err_no != 0;
}

int io_out_commit(IoOut *o, char *err, size_t errsz) {
    if (o->f == NULL) {
        return 0;
    }
    io_out_failed(o);
    FILE *f = o->f;
    o->f = NULL;
    // errno is only trusted from the call that failed: after a failed write stdio keeps the
    // error flag, drops the buffer, and a later fflush succeeds
    int e = o->err_no;
    errno = 0;
    if (fflush(f) != 0 && e == 0) {
        e = errno ? errno : EIO;
    } else if (ferror(f) && e == 0) {
        e = EIO;
    }
    if (f == stdout) {
        if (e != 0) {
            stdout_reported = true;
            snprintf(err, errsz, "writing to stdout failed: %s", strerror(e));
            return -1;
        }
        return 0;
    }
    if (e == 0 && (o->flags & IO_OUT_SYNC) && o->tmp[0] && fsync(fileno(f)) != 0) {
        e = errno;
    }
    errno = 0;
    if (fclose(f) != 0 && e == 0) {
        e = errno ? errno : EIO;
    }
    if (e == 0 && o->tmp[0] && rename(o->tmp, o->target) != 0) {
        e = errno;
    }
    if (e != 0) {
        temp_remove(o);
        snprintf(err, errsz, "%s: cannot write: %s", o->name, strerror(e));
        return -1;
    }
    // renamed: the name is gone, nothing to remove
    o->tmp[0] = '\0';
    slot_release(o->slot);
    o->slot = -1;
    return 0;
}

void io_out_abort(IoOut *o) {
    if (o->f == NULL) {
        return;
    }
    if (o->f != stdout) {
        fclose(o->f);
    }
    o->f = NULL;
    temp_remove(o);
}

int io_out_probe(const char *path, char *err, size_t errsz) {
    IoOut o = {.name = path, .slot = -1};
    Plan plan;
    struct stat st;
    int rc = plan_for(path, o.target, &plan, &st, err, errsz);
    if (rc != 0) {
        return rc;
    }
    if (plan == PLAN_IN_PLACE) {
        if (faccessat(AT_FDCWD, o.target, W_OK, AT_EACCESS) != 0) {
            snprintf(err, errsz, "%s: cannot write: %s", path, strerror(errno));
            return IO_FAIL;
        }
        return 0;
    }
    // one byte proves the folder takes files (a full disk shows here too)
    int fd = temp_create(&o, plan, &st);
    bool ok = fd >= 0 && write(fd, "x", 1) == 1;
    int saved = errno;
    if (fd >= 0) {
        close(fd);
    }
    temp_remove(&o);
    if (!ok) {
        errno = saved;
        snprintf(err, errsz, "%s: cannot write: %s", path, strerror(saved));
        return IO_FAIL;
    }
    return 0;
}

int io_stdout_finish(char *err, size_t errsz) {
    errno = 0;
    bool bad = fflush(stdout) != 0;
    int e = errno ? errno : EIO;
    bad = ferror(stdout) || bad;
    if (!bad) {
        return 0;
    }
    if (stdout_reported) {
        err[0] = '\0';
    } else {
        stdout_reported = true;
        snprintf(err, errsz, "writing to stdout failed: %s", strerror(e));
    }
    return -1;
}
