#include "encoder.h"

#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "frames.h"
#include "pngio.h"

#define WORKERS_MAX 8

typedef enum { SLOT_FREE, SLOT_FILLING, SLOT_QUEUED, SLOT_WORKING } SlotState;

typedef struct {
    uint8_t *px;
    SlotState state;
    long index; // frame number
} Slot;

struct Encoder {
    EncDesc desc;
    char dir[4096];
    size_t frame_bytes;
    int nworkers, nslots;
    pthread_t threads[WORKERS_MAX];
    int started;     // threads running
    bool sync_ready; // lock and conditions initialised

    // everything below is guarded by lock
    pthread_mutex_t lock;
    pthread_cond_t work;  // a slot was queued, or closing
    pthread_cond_t freed; // a slot became free
    Slot *slots;
    int *queue; // slot numbers in submission order (ring)
    int qhead, qlen;
    bool closing, failed, finished;
    long written;
    char err[1024];
};

// write a whole buffer to fd, through short writes and interrupts
static int write_all(int fd, const uint8_t *p, size_t n) {
    while (n > 0) {
        ssize_t k = write(fd, p, n);
        if (k < 0) {
            if (errno == EINTR) {
                continue;
            }
            return -1;
        }
        p += k;
        n -= (size_t)k;
    }
    return 0;
}

static int encode(Encoder *e, const Slot *s, char *err, size_t errsz) {
    if (e->desc.mode == ENC_RAW) {
        if (write_all(e->desc.fd, s->px, e->frame_bytes) != 0) {
            if (errno == EPIPE) {
                snprintf(err, errsz,
                         "ffmpeg stopped reading frames (its message, if any, is above)");
            } else {
                snprintf(err, errsz, "writing frame %ld to ffmpeg failed: %s", s->index,
                         strerror(errno));
            }
            return -1;
        }
        return 0;
    }
    char path[4200];
    frames_name(path, sizeof path, e->dir, s->index);
    return pngout_write(path, s->px, e->desc.width, e->desc.height, e->desc.png_level, err, errsz);
}

static void *worker(void *arg) {
    Encoder *e = arg;
    // signals belong to the main thread; a closed pipe shows up as EPIPE here
    sigset_t all;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, NULL);

    pthread_mutex_lock(&e->lock);
    for (;;) {
        while (e->qlen == 0 && !e->closing) {
            pthread_cond_wait(&e->work, &e->lock);
        }
        if (e->qlen == 0) {
            break; // closing and drained
        }
        int k = e->queue[e->qhead];
        e->qhead = (e->qhead + 1) % e->nslots;
        e->qlen--;
        Slot *s = &e->slots[k];
        s->state = SLOT_WORKING;
        bool skip = e->failed;
        pthread_mutex_unlock(&e->lock);

        // the work itself, outside the lock
        char err[1024] = "";
        int rc = skip ? 0 : encode(e, s, err, sizeof err);

        pthread_mutex_lock(&e->lock);
        if (rc != 0 && !e->failed) {
            e->failed = true;
            snprintf(e->err, sizeof e->err, "%s", err);
        } else if (rc == 0 && !skip) {
            e->written++;
        }
        s->state = SLOT_FREE;
        pthread_cond_broadcast(&e->freed);
    }
    pthread_mutex_unlock(&e->lock);
    return NULL;
}

Encoder *enc_create(const EncDesc *desc, char *err, size_t errsz) {
    Encoder *e = calloc(1, sizeof *e);
    if (e == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    e->desc = *desc;
    if (desc->mode == ENC_PNG) {
        snprintf(e->dir, sizeof e->dir, "%s", desc->dir);
        e->desc.dir = e->dir;
    }
    e->frame_bytes = (size_t)desc->width * (size_t)desc->height * 4;
    int n = desc->workers;
    if (n <= 0) {
        long cpus = sysconf(_SC_NPROCESSORS_ONLN);
        n = cpus > 0 ? (int)cpus : 1;
    }
    e->nworkers = desc->mode == ENC_RAW ? 1 : (n > WORKERS_MAX ? WORKERS_MAX : n);
    // a frame per worker, one being drawn and one spare, so the render thread never waits
    // on a worker that is about to finish
    e->nslots = e->nworkers + 2;
    e->slots = calloc((size_t)e->nslots, sizeof *e->slots);
    e->queue = calloc((size_t)e->nslots, sizeof *e->queue);
    if (e->slots == NULL || e->queue == NULL) {
        snprintf(err, errsz, "out of memory");
        enc_destroy(e);
        return NULL;
    }
    for (int i = 0; i < e->nslots; i++) {
        e->slots[i].px = malloc(e->frame_bytes);
        if (e->slots[i].px == NULL) {
            snprintf(err, errsz, "out of memory for %d frame buffers", e->nslots);
            enc_destroy(e);
            return NULL;
        }
    }
    pthread_mutex_init(&e->lock, NULL);
    pthread_cond_init(&e->work, NULL);
    pthread_cond_init(&e->freed, NULL);
    e->sync_ready = true;
    for (int i = 0; i < e->nworkers; i++) {
        int rc = pthread_create(&e->threads[i], NULL, worker, e);
        if (rc != 0) {
            snprintf(err, errsz, "cannot start an encoder thread: %s", strerror(rc));
            enc_destroy(e);
            return NULL;
        }
        e->started++;
    }
    return e;
}

uint8_t *enc_acquire(Encoder *e, int *slot) {
    pthread_mutex_lock(&e->lock);
    for (;;) {
        if (e->failed) {
            pthread_mutex_unlock(&e->lock);
            return NULL;
        }
        for (int i = 0; i < e->nslots; i++) {
            if (e->slots[i].state == SLOT_FREE) {
                e->slots[i].state = SLOT_FILLING;
                *slot = i;
                pthread_mutex_unlock(&e->lock);
                return e->slots[i].px;
            }
        }
        pthread_cond_wait(&e->freed, &e->lock);
    }
}

void enc_submit(Encoder *e, int slot, long index) {
    pthread_mutex_lock(&e->lock);
    e->slots[slot].index = index;
    e->slots[slot].state = SLOT_QUEUED;
    e->queue[(e->qhead + e->qlen) % e->nslots] = slot;
    e->qlen++;
    pthread_cond_signal(&e->work);
    pthread_mutex_unlock(&e->lock);
}

void enc_cancel(Encoder *e, int slot) {
    pthread_mutex_lock(&e->lock);
    e->slots[slot].state = SLOT_FREE;
    pthread_cond_broadcast(&e->freed);
    pthread_mutex_unlock(&e->lock);
}

long enc_written(Encoder *e) {
    pthread_mutex_lock(&e->lock);
    long n = e->written;
    pthread_mutex_unlock(&e->lock);
    return n;
}

int enc_error(Encoder *e, char *err, size_t errsz) {
    pthread_mutex_lock(&e->lock);
    int rc = 0;
    if (e->failed) {
        snprintf(err, errsz, "%s", e->err);
        rc = -1;
    }
    pthread_mutex_unlock(&e->lock);
    return rc;
}

int enc_workers(const Encoder *e) {
    return e->nworkers;
}

// stop the workers after the queue drains
static void stop(Encoder *e) {
    if (e->started == 0 || e->finished) {
        return;
    }
    pthread_mutex_lock(&e->lock);
    e->closing = true;
    pthread_cond_broadcast(&e->work);
    pthread_mutex_unlock(&e->lock);
    for (int i = 0; i < e->started; i++) {
        pthread_join(e->threads[i], NULL);
    }
    e->finished = true;
}

int enc_finish(Encoder *e, char *err, size_t errsz) {
    stop(e);
    return enc_error(e, err, errsz);
}

void enc_destroy(Encoder *e) {
    if (e == NULL) {
        return;
    }
    stop(e);
    if (e->slots) {
        for (int i = 0; i < e->nslots; i++) {
            free(e->slots[i].px);
        }
    }
    free(e->slots);
    free(e->queue);
    if (e->sync_ready) {
        pthread_mutex_destroy(&e->lock);
        pthread_cond_destroy(&e->work);
        pthread_cond_destroy(&e->freed);
    }
    free(e);
}
