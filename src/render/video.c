#include "video.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/outfile.h"

extern char **environ;

struct VideoOut {
    pid_t pid;
    int fd;    // writing end of ffmpeg's stdin
    IoOut out; // the file ffmpeg writes: made here (mode, registry), written by ffmpeg by name
    char cmd[8192];
};

int video_find_ffmpeg(char *path, size_t n, char *err, size_t errsz) {
    const char *p = getenv("PATH");
    if (p == NULL || p[0] == '\0') {
        p = "/usr/local/bin:/usr/bin:/bin";
    }
    while (*p) {
        const char *e = strchr(p, ':');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        char cand[4096];
        snprintf(cand, sizeof cand, "%.*s/ffmpeg", (int)len, len ? p : ".");
        struct stat st;
        if (stat(cand, &st) == 0 && S_ISREG(st.st_mode) && access(cand, X_OK) == 0) {
            snprintf(path, n, "%s", cand);
            return 0;
        }
        p += len + (e ? 1 : 0);
    }
    snprintf(err, errsz,
             "--video needs ffmpeg, and there is no ffmpeg on PATH (install it, or "
             "render PNG frames without --video)");
    return -1;
}

int video_check_output(const char *file, char *err, size_t errsz) {
    char why[4400];
    if (io_out_probe(file, why, sizeof why) != 0) {
        snprintf(err, errsz, "--video %s", why);
        return -1;
    }
    return 0;
}

VideoOut *video_open(const char *ffmpeg, const char *file, int w, int h, double fps, char *err,
                     size_t errsz) {
    VideoOut *v = calloc(1, sizeof *v);
    if (v == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    // the temporary file beside file (or a device in place), opened by ffmpeg with -y
    if (io_out_open(&v->out, file, 0, err, errsz) != 0) {
        free(v);
        return NULL;
    }
    // ffmpeg writes the file through a descriptor it inherits, never by name: when this process
    // ends on a signal and its handler removes the temporary file, ffmpeg cannot make it again
    int keep = fileno(v->out.f), child_fd = keep == 3 ? 4 : 3;
    char outname[32];
    snprintf(outname, sizeof outname, "/dev/fd/%d", child_fd);
    char size[32], rate[32];
    snprintf(size, sizeof size, "%dx%d", w, h);
    snprintf(rate, sizeof rate, "%.10g", fps);
    char *argv[] = {
        (char *)"ffmpeg",
        (char *)"-hide_banner",
        (char *)"-loglevel",
        (char *)"error",
        (char *)"-nostats",
        (char *)"-y",
        (char *)"-f",
        (char *)"rawvideo",
        (char *)"-pix_fmt",
        (char *)"rgba",
        (char *)"-video_size",
        size,
        (char *)"-framerate",
        rate,
        (char *)"-i",
        (char *)"pipe:0",
        (char *)"-an",
        (char *)"-c:v",
        (char *)"libx264",
        (char *)"-preset",
        (char *)"veryfast",
        (char *)"-crf",
        (char *)"20",
        (char *)"-pix_fmt",
        (char *)"yuv420p",
        (char *)"-movflags",
        (char *)"+faststart",
        (char *)"-f",
        (char *)"mp4",
        outname,
        NULL,
    };
    size_t off = 0;
    for (int i = 0; argv[i] && off < sizeof v->cmd; i++) {
        int k = snprintf(v->cmd + off, sizeof v->cmd - off, "%s%s", i ? " " : "", argv[i]);
        off += k > 0 ? (size_t)k : 0;
    }

    int p[2];
    if (pipe(p) != 0) {
        snprintf(err, errsz, "cannot make a pipe to ffmpeg: %s", strerror(errno));
        io_out_abort(&v->out);
        free(v);
        return NULL;
    }
    fcntl(p[1], F_SETFD, FD_CLOEXEC);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, p[0], STDIN_FILENO);
    posix_spawn_file_actions_addclose(&fa, p[0]);
    posix_spawn_file_actions_adddup2(&fa, keep, child_fd);
    // ffmpeg gets the default signal handling, whatever this process ignores or blocks
    posix_spawnattr_t at;
    posix_spawnattr_init(&at);
    sigset_t none, dfl;
    sigemptyset(&none);
    sigemptyset(&dfl);
    sigaddset(&dfl, SIGPIPE);
    sigaddset(&dfl, SIGINT);
    posix_spawnattr_setsigmask(&at, &none);
    posix_spawnattr_setsigdefault(&at, &dfl);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    int rc = posix_spawn(&v->pid, ffmpeg, &fa, &at, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    close(p[0]);
    if (rc != 0) {
        snprintf(err, errsz, "cannot start %s: %s", ffmpeg, strerror(rc));
        close(p[1]);
        io_out_abort(&v->out);
        free(v);
        return NULL;
    }
    v->fd = p[1];
    return v;
}

int video_fd(const VideoOut *v) {
    return v->fd;
}

const char *video_command(const VideoOut *v) {
    return v->cmd;
}

int video_close(VideoOut *v, bool keep, char *err, size_t errsz) {
    close(v->fd);
    int status = 0, rc = 0;
    while (waitpid(v->pid, &status, 0) < 0) {
        if (errno != EINTR) {
            snprintf(err, errsz, "waiting for ffmpeg failed: %s", strerror(errno));
            rc = -1;
            break;
        }
    }
    if (rc == 0 && keep) {
        if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
            if (io_out_commit(&v->out, err, errsz) != 0) {
                rc = -1;
            }
        } else if (WIFEXITED(status)) {
            snprintf(err, errsz, "ffmpeg failed with exit status %d (its message is above)",
                     WEXITSTATUS(status));
            rc = -1;
        } else {
            snprintf(err, errsz, "ffmpeg was killed by signal %d",
                     WIFSIGNALED(status) ? WTERMSIG(status) : 0);
            rc = -1;
        }
    }
    io_out_abort(&v->out); // a no-op once committed
    free(v);
    return rc;
}
