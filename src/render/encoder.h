// Frames out of the render thread: a pool of worker threads that encode PNG files in
// parallel, or one worker that pipes raw RGBA frames to a file descriptor (ffmpeg) in order.
// The render thread fills a buffer it acquired and submits it with the frame's number;
// the bounded set of buffers holds the render thread back when the workers fall behind.
// What a frame's file holds depends only on its pixels and number, never on which worker
// wrote it or when.
#pragma once

#include <stddef.h>
#include <stdint.h>

typedef struct Encoder Encoder;

typedef enum {
    ENC_PNG, // DIR/frame_NNNNNN.png per frame, written in parallel
    ENC_RAW, // raw rgba frames written to fd, in submission order
} EncMode;

typedef struct {
    EncMode mode;
    int width, height; // frame size [px]
    int workers;       // PNG threads, 0 = one per CPU (at most 8); ENC_RAW always uses one
    int png_level;     // zlib level 0..9
    const char *dir;   // ENC_PNG: output folder (copied)
    int fd;            // ENC_RAW: where the frames go (not closed here)
} EncDesc;

// start the workers. Returns NULL with the reason in err.
Encoder *enc_create(const EncDesc *desc, char *err, size_t errsz);

// a free frame buffer (width * height * 4 bytes, RGBA) and its slot number, waiting while all are
// in use. Returns NULL once a worker has failed (see enc_error). Render thread only.
uint8_t *enc_acquire(Encoder *e, int *slot);

// hand the filled buffer of slot over as frame number index. Render thread only.
void enc_submit(Encoder *e, int slot, long index);

// give an acquired buffer back unused. Render thread only.
void enc_cancel(Encoder *e, int slot);

// frames finished so far (written and renamed, or piped); any thread
long enc_written(Encoder *e);

// copy the first worker error into err and return -1, or return 0 when there is none; any thread
int enc_error(Encoder *e, char *err, size_t errsz);

// wait for every submitted frame, stop the workers. Returns 0, or -1 with the first error.
// Call once, from the render thread; enc_destroy afterwards.
int enc_finish(Encoder *e, char *err, size_t errsz);

// the number of worker threads
int enc_workers(const Encoder *e);

// stop (finishing first if enc_finish was not called) and free (NULL is allowed)
void enc_destroy(Encoder *e);
