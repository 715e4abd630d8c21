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

extern char **environ;

struct VideoOut {
    pid_t pid;
    int fd; // writing end of ffmpeg's stdin
    char file[4096], tmp[4200];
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

// the temporary name: hidden, beside the final one, unique to this process
static void tmp_name(const char *file, char *tmp, size_t n) {
    const char *slash = strrchr(file, '/');
    size_t dirlen = slash ? (size_t)(slash - file) + 1 : 0;
    snprintf(tmp, n, "%.*s.%s.%ld.tmp", (int)dirlen, file, file + dirlen, (long)getpid());
}

int video_check_output(const char *file, char *err, size_t errsz) {
    struct stat st;
    if (stat(file, &st) == 0 && S_ISDIR(st.st_mode)) {
        snprintf(err, errsz, "--video %s: is a folder, expected a file name", file);
        return -1;
    }
    char tmp[4200];
    tmp_name(file, tmp, sizeof tmp);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0) {
        snprintf(err, errsz, "--video %s: cannot write there: %s", file, strerror(errno));
        return -1;
    }
    close(fd);
    unlink(tmp);
    return 0;
}

VideoOut *video_open(const char *ffmpeg, const char *file, int w, int h, double fps, char *err,
                     size_t errsz) {
    VideoOut *v = calloc(1, sizeof *v);
    if (v == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    snprintf(v->file, sizeof v->file, "%s", file);
    tmp_name(file, v->tmp, sizeof v->tmp);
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
        v->tmp,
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
        free(v);
        return NULL;
    }
    fcntl(p[1], F_SETFD, FD_CLOEXEC);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, p[0], STDIN_FILENO);
    posix_spawn_file_actions_addclose(&fa, p[0]);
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
            if (rename(v->tmp, v->file) != 0) {
                snprintf(err, errsz, "%s: cannot rename the video into place: %s", v->file,
                         strerror(errno));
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
    if (rc != 0 || !keep) {
        unlink(v->tmp);
    }
    free(v);
    return rc;
}
