#include "recorder.h"

#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "datadir.h"
#include "encoder.h"
#include "frames.h"
#include "renderer.h"
#include "scene.h"

// snapshots waiting for the render thread
#define QUEUE_LEN 8

struct Recorder {
    RenderSettings rs; // copy
    SceneDesc desc;    // copy
    RecorderDrawer drawer;
    void *drawer_arg; // for drawer.open only
    long first_frame;
    Encoder *enc;
    pthread_t thread;
    bool thread_started;

    // simulation thread only
    History hist;
    long next_k;   // the next frame on the grid k / fps
    double last_t; // time of the last offer [s]
    bool started;  // the grid is set (next_k is valid)

    // guarded by lock
    pthread_mutex_t lock;
    pthread_cond_t cond; // queue changed, init finished, or quit
    SceneFrame queue[QUEUE_LEN];
    int head, count; // the render thread owns queue[head] while count > 0 and it works on it
    long next_index; // file number of the next queued frame
    long dropped;
    bool quit, failed, ready;
    char err[2048];
};

// --- the GL drawer ---------------------------------------------------------------------------

typedef struct {
    const char *data_dir;
} GlArg;

// llvmpipe compiles a shader on its first use: one frame of the initial state drawn and
// thrown away, so that the first frames of a recording do not wait for it (and drop)
static void gl_warm_up(Renderer *rd, const SceneDesc *desc) {
    SceneFrame *f = calloc(1, sizeof *f);
    unsigned char *px = malloc((size_t)desc->width * (size_t)desc->height * 4);
    if (f != NULL && px != NULL) {
        f->s = desc->initial;
        f->ref = desc->ref;
        f->pay[0] = desc->pay0[0];
        f->pay[1] = desc->pay0[1];
        f->q = desc->params.m_p * desc->params.g;
        f->hist[0] = (HistSample){.xp = (float)f->pay[0], .zp = (float)f->pay[1], .q = (float)f->q};
        f->nhist = 1;
        char err[256];
        renderer_draw(rd, f, px, err, sizeof err); // a failure here shows on the first real frame
    }
    free(f);
    free(px);
}

static void *gl_open(void *arg, const RenderSettings *rs, const SceneDesc *desc, char *err,
                     size_t errsz) {
    const GlArg *a = arg;
    Renderer *rd = renderer_create(desc, rs->msaa, a->data_dir, err, errsz);
    if (rd != NULL) {
        gl_warm_up(rd, desc);
    }
    return rd;
}

static int gl_draw(void *self, const void *frame, unsigned char *rgba, char *err, size_t errsz) {
    return renderer_draw(self, frame, rgba, err, errsz);
}

static void gl_close(void *self) {
    renderer_destroy(self);
}

static const RecorderDrawer gl_drawer = {gl_open, gl_draw, gl_close};

// --- the render thread -------------------------------------------------------------------------

static void fail_locked(Recorder *r, const char *msg) {
    if (!r->failed) {
        r->failed = true;
        snprintf(r->err, sizeof r->err, "%s", msg);
    }
}

static void *render_main(void *arg) {
    Recorder *r = arg;
    sigset_t all;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, NULL);

    // the context is made here and lives on this thread
    char err[2048] = "";
    void *self = r->drawer.open(r->drawer_arg, &r->rs, &r->desc, err, sizeof err);
    pthread_mutex_lock(&r->lock);
    if (self == NULL) {
        fail_locked(r, err);
    }
    r->ready = true;
    pthread_cond_broadcast(&r->cond);
    if (self == NULL) {
        pthread_mutex_unlock(&r->lock);
        return NULL;
    }

    for (;;) {
        while (r->count == 0 && !r->quit) {
            pthread_cond_wait(&r->cond, &r->lock);
        }
        if (r->count == 0) {
            break; // quit, and everything queued is drawn
        }
        SceneFrame *f = &r->queue[r->head];
        long index = r->next_index - r->count;
        bool failed = r->failed;
        pthread_mutex_unlock(&r->lock);

        // draw outside the lock; queue[head] is ours until count drops
        bool ok = !failed;
        if (ok) {
            int slot;
            uint8_t *px = enc_acquire(r->enc, &slot);
            if (px == NULL) {
                enc_error(r->enc, err, sizeof err);
                ok = false;
            } else if (r->drawer.draw(self, f, px, err, sizeof err) != 0) {
                enc_cancel(r->enc, slot);
                ok = false;
            } else {
                enc_submit(r->enc, slot, index);
            }
        }

        pthread_mutex_lock(&r->lock);
        if (!ok) {
            fail_locked(r, err);
            r->dropped++; // this frame will never be written
        }
        r->head = (r->head + 1) % QUEUE_LEN;
        r->count--;
        pthread_cond_broadcast(&r->cond);
    }
    pthread_mutex_unlock(&r->lock);
    r->drawer.close(self);
    return NULL;
}

// --- the public side ----------------------------------------------------------------------------

static void recorder_free(Recorder *r) {
    if (r->thread_started) {
        pthread_mutex_lock(&r->lock);
        r->quit = true;
        pthread_cond_broadcast(&r->cond);
        pthread_mutex_unlock(&r->lock);
        pthread_join(r->thread, NULL);
    }
    if (r->enc) {
        char err[1024];
        if (enc_finish(r->enc, err, sizeof err) != 0) {
            pthread_mutex_lock(&r->lock);
            fail_locked(r, err);
            pthread_mutex_unlock(&r->lock);
        }
        enc_destroy(r->enc);
    }
    pthread_mutex_destroy(&r->lock);
    pthread_cond_destroy(&r->cond);
    free(r);
}

Recorder *recorder_create_with(const RenderSettings *rs, const SceneDesc *desc,
                               const RecorderDrawer *drawer, void *arg, char *err, size_t errsz) {
    if (frames_prepare_dir(rs->out_dir, err, errsz) != 0) {
        return NULL;
    }
    Recorder *r = calloc(1, sizeof *r);
    if (r == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    r->rs = *rs;
    r->desc = *desc;
    r->drawer = *drawer;
    r->drawer_arg = arg;
    history_init(&r->hist, &r->desc);
    r->first_frame = frames_next_free(rs->out_dir);
    r->next_index = r->first_frame;
    pthread_mutex_init(&r->lock, NULL);
    pthread_cond_init(&r->cond, NULL);

    EncDesc ed = {.mode = ENC_PNG,
                  .width = rs->width,
                  .height = rs->height,
                  .png_level = rs->png_level,
                  .dir = rs->out_dir};
    r->enc = enc_create(&ed, err, errsz);
    if (r->enc == NULL) {
        recorder_free(r);
        return NULL;
    }
    int rc = pthread_create(&r->thread, NULL, render_main, r);
    if (rc != 0) {
        snprintf(err, errsz, "cannot start the render thread: %s", strerror(rc));
        recorder_free(r);
        return NULL;
    }
    r->thread_started = true;

    // wait for the render thread's context, shaders and font
    pthread_mutex_lock(&r->lock);
    while (!r->ready) {
        pthread_cond_wait(&r->cond, &r->lock);
    }
    bool failed = r->failed;
    if (failed) {
        snprintf(err, errsz, "%s", r->err);
    }
    pthread_mutex_unlock(&r->lock);
    if (failed) {
        recorder_free(r);
        return NULL;
    }
    return r;
}

Recorder *recorder_create(const RenderSettings *rs, const SceneDesc *desc, const char *data_dir,
                          char *err, size_t errsz) {
    char dir[4096];
    if (datadir_find(data_dir, dir, sizeof dir, err, errsz) != 0) {
        return NULL;
    }
    // gl_open reads arg on the render thread before recorder_create_with returns
    GlArg arg = {.data_dir = dir};
    return recorder_create_with(rs, desc, &gl_drawer, &arg, err, errsz);
}

RecPush recorder_push(Recorder *r, const Snapshot *snap) {
    if (snap->status != SIM_OK) {
        return REC_NOT_DUE;
    }
    double t = snap->t;
    double t_next = (double)(snap->step + 1) * snap->dt; // the step after this one
    double fps = r->desc.fps;
    // the grid starts at the first frame time not before the first offer, and again after a
    // reset (time going back)
    if (r->started && t < r->last_t) {
        r->started = false;
    }
    r->last_t = t;
    if (!r->started) {
        long k = (long)ceil((t - FRAMES_EPS) * fps);
        while (k > 0 && frames_time(k - 1, fps) + FRAMES_EPS >= t) {
            k--;
        }
        while (frames_time(k, fps) + FRAMES_EPS < t) {
            k++;
        }
        r->next_k = k;
        r->started = true;
    }
    // as in a batch render, frame k shows the last step with t <= k / fps: this one, when the
    // next step is past the frame's time (a late offer takes the frame too)
    if (t_next <= frames_time(r->next_k, fps) + FRAMES_EPS) {
        return REC_NOT_DUE;
    }
    while (t_next > frames_time(r->next_k, fps) + FRAMES_EPS) {
        r->next_k++; // every frame this state serves (several when fps > 1/dt)
    }
    history_add(&r->hist, snap);

    // reserve the slot at the tail, fill it outside the lock, then publish it
    pthread_mutex_lock(&r->lock);
    if (r->failed) {
        r->dropped++;
        pthread_mutex_unlock(&r->lock);
        return REC_FAILED;
    }
    if (r->count == QUEUE_LEN) {
        r->dropped++;
        pthread_mutex_unlock(&r->lock);
        return REC_DROPPED;
    }
    int tail = (r->head + r->count) % QUEUE_LEN;
    pthread_mutex_unlock(&r->lock);

    // the render thread never touches a slot past head + count
    scene_capture(&r->queue[tail], snap, &r->hist);

    pthread_mutex_lock(&r->lock);
    r->count++;
    r->next_index++;
    pthread_cond_broadcast(&r->cond);
    pthread_mutex_unlock(&r->lock);
    return REC_QUEUED;
}

void recorder_stats(Recorder *r, long *written, long *dropped) {
    *written = enc_written(r->enc);
    pthread_mutex_lock(&r->lock);
    *dropped = r->dropped;
    pthread_mutex_unlock(&r->lock);
}

int recorder_error(Recorder *r, char *err, size_t errsz) {
    char enc_err[1024];
    if (enc_error(r->enc, enc_err, sizeof enc_err) != 0) {
        pthread_mutex_lock(&r->lock);
        fail_locked(r, enc_err);
        pthread_mutex_unlock(&r->lock);
    }
    pthread_mutex_lock(&r->lock);
    int rc = 0;
    if (r->failed) {
        snprintf(err, errsz, "%s", r->err);
        rc = -1;
    }
    pthread_mutex_unlock(&r->lock);
    return rc;
}

long recorder_first_frame(const Recorder *r) {
    return r->first_frame;
}

void recorder_destroy(Recorder *r) {
    if (r == NULL) {
        return;
    }
    recorder_free(r);
}
