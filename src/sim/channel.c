#include "channel.h"

#include <stdlib.h>
#include <string.h>

struct Channel {
    pthread_mutex_t lock;
    pthread_cond_t cond; // broadcast on send, drain, apply and quit (CLOCK_MONOTONIC)
    Snapshot buf[2];
    int front; // buf[front] is the latest; written only by the publisher, under the lock
    SimCmd queue[CHAN_QUEUE];
    size_t head, count;     // ring of queued commands
    unsigned long next_seq; // last sequence number given out
    unsigned long applied;  // last sequence number applied
    atomic_bool quit;
};

Channel *chan_create(void) {
    Channel *ch = calloc(1, sizeof *ch);
    if (ch == NULL) {
        return NULL;
    }
    pthread_condattr_t ca;
    if (pthread_condattr_init(&ca) != 0) {
        free(ch);
        return NULL;
    }
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    int rc = pthread_cond_init(&ch->cond, &ca);
    pthread_condattr_destroy(&ca);
    if (rc != 0) {
        free(ch);
        return NULL;
    }
    if (pthread_mutex_init(&ch->lock, NULL) != 0) {
        pthread_cond_destroy(&ch->cond);
        free(ch);
        return NULL;
    }
    atomic_init(&ch->quit, false);
    return ch;
}

void chan_destroy(Channel *ch) {
    if (ch == NULL) {
        return;
    }
    pthread_mutex_destroy(&ch->lock);
    pthread_cond_destroy(&ch->cond);
    free(ch);
}

Snapshot *chan_back(Channel *ch) {
    // only the publisher changes front, so it may read it without the lock
    return &ch->buf[1 - ch->front];
}

void chan_publish(Channel *ch) {
    pthread_mutex_lock(&ch->lock);
    ch->front = 1 - ch->front;
    pthread_mutex_unlock(&ch->lock);
}

void chan_latest(Channel *ch, Snapshot *out) {
    pthread_mutex_lock(&ch->lock);
    memcpy(out, &ch->buf[ch->front], sizeof *out);
    pthread_mutex_unlock(&ch->lock);
}

int chan_send(Channel *ch, SimCmd *cmd) {
    pthread_mutex_lock(&ch->lock);
    if (ch->count == CHAN_QUEUE) {
        pthread_mutex_unlock(&ch->lock);
        return -1;
    }
    cmd->seq = ++ch->next_seq;
    ch->queue[(ch->head + ch->count) % CHAN_QUEUE] = *cmd;
    ch->count++;
    pthread_cond_broadcast(&ch->cond);
    pthread_mutex_unlock(&ch->lock);
    return 0;
}

size_t chan_drain(Channel *ch, SimCmd *out, size_t max) {
    pthread_mutex_lock(&ch->lock);
    size_t n = ch->count < max ? ch->count : max;
    for (size_t i = 0; i < n; i++) {
        out[i] = ch->queue[(ch->head + i) % CHAN_QUEUE];
    }
    ch->head = (ch->head + n) % CHAN_QUEUE;
    ch->count -= n;
    pthread_mutex_unlock(&ch->lock);
    return n;
}

void chan_applied(Channel *ch, unsigned long seq) {
    pthread_mutex_lock(&ch->lock);
    if (seq > ch->applied) {
        ch->applied = seq;
        pthread_cond_broadcast(&ch->cond);
    }
    pthread_mutex_unlock(&ch->lock);
}

void chan_wait(Channel *ch, const struct timespec *deadline) {
    pthread_mutex_lock(&ch->lock);
    while (ch->count == 0 && !atomic_load(&ch->quit)) {
        int rc = deadline ? pthread_cond_timedwait(&ch->cond, &ch->lock, deadline)
                          : pthread_cond_wait(&ch->cond, &ch->lock);
        if (rc != 0 && deadline) {
            break; // timed out
        }
    }
    pthread_mutex_unlock(&ch->lock);
}

void chan_wait_applied(Channel *ch, unsigned long seq) {
    pthread_mutex_lock(&ch->lock);
    while (ch->applied < seq) {
        pthread_cond_wait(&ch->cond, &ch->lock);
    }
    pthread_mutex_unlock(&ch->lock);
}

void chan_quit(Channel *ch) {
    pthread_mutex_lock(&ch->lock);
    atomic_store(&ch->quit, true);
    pthread_cond_broadcast(&ch->cond);
    pthread_mutex_unlock(&ch->lock);
}

bool chan_quitting(Channel *ch) {
    return atomic_load(&ch->quit);
}
