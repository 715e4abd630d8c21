// Live recording for the dashboard: the simulation thread hands over a snapshot at each frame
// time (render.fps in simulation time) and a render thread, which owns its own GL context,
// draws the frames and writes them as numbered PNG files into render.out_dir (PNG encoding
// in a worker pool). Handing over never blocks the simulation: when the queue is full the
// frame is dropped and counted.
//
//   Recorder *r = recorder_create(&rs, &desc, NULL, err, sizeof err); // UI or sim thread
//   ... on the sim thread, with a snapshot after a sim_step (every step, or each frame time):
//   snap_capture(&snap, sim, NULL); recorder_push(r, &snap);
//   ... anywhere: recorder_stats(r, &written, &dropped); recorder_error(r, msg, sizeof msg);
//   recorder_destroy(r);                                              // drains, joins
//
// Frames are numbered on from the highest frame_NNNNNN.png already in the folder, so a new
// recording never overwrites an earlier one (recorder_first_frame says where it started).
#pragma once

#include <stddef.h>

#include "config/settings.h"
#include "scene.h"
#include "sim/snapshot.h"

typedef struct Recorder Recorder;

typedef enum {
    REC_NOT_DUE, // no frame due at this time (or the simulation has stopped): nothing taken
    REC_QUEUED,  // a snapshot was queued for drawing
    REC_DROPPED, // a frame was due but the queue was full: dropped and counted
    REC_FAILED,  // the recorder has failed (see recorder_error): nothing taken
} RecPush;

// start recording with the render settings rs and the scene desc (both copied). data_dir: the
// folder with shaders/ and assets/, or NULL to look it up as the render command does
// (datadir.h). Creates rs->out_dir, starts the render thread and waits until its GL context,
// shaders and font are ready. Returns NULL with a reason in err (may span lines for a shader
// error).
Recorder *recorder_create(const RenderSettings *rs, const SceneDesc *desc, const char *data_dir,
                          char *err, size_t errsz);

// offer the Sim's current state as captured in snap (snap_capture; the plot history is not
// used); call it after every sim_step, or at least at every frame time. Frames are on the grid
// t = k / fps of simulation time, and as in a batch render frame k shows the last step with
// t <= k / fps: when the next step would be past the next frame's time, the frame's data is
// copied and queued and the call returns at once (an offer that comes late, after a frame's
// time, takes that frame). The grid starts at the first call and again when time goes back.
// Simulation thread only (one producer); never waits for the render thread beyond a short
// lock.
RecPush recorder_push(Recorder *r, const Snapshot *snap);

// frames written to disk so far and frames dropped (queue full, or lost to a failure).
// Any thread.
void recorder_stats(Recorder *r, long *written, long *dropped);

// 0 while all is well; -1 with the first error (full disk, GL error) copied into err.
// After a failure no more frames are taken. Any thread.
int recorder_error(Recorder *r, char *err, size_t errsz);

// the number of this recording's first frame file
long recorder_first_frame(const Recorder *r);

// draw and write every queued frame, stop the threads, free r (NULL is allowed). Call from
// any one thread once no recorder_push can run any more.
void recorder_destroy(Recorder *r);

// --- for tests ---------------------------------------------------------------------------

// what the render thread draws with: open on the render thread, draw each frame into rgba
// (width * height * 4 bytes), close on the render thread. The GL renderer is the default;
// tests can drive the queue and the encoder without GL (and so under ThreadSanitizer
// without Mesa's threads).
typedef struct {
    void *(*open)(void *arg, const RenderSettings *rs, const SceneDesc *desc, char *err,
                  size_t errsz);
    int (*draw)(void *self, const void *frame, unsigned char *rgba, char *err, size_t errsz);
    void (*close)(void *self);
} RecorderDrawer;

// recorder_create with another drawer; frame points at a SceneFrame (render/scene.h). arg
// goes to drawer->open, which runs (on the render thread) before this returns.
Recorder *recorder_create_with(const RenderSettings *rs, const SceneDesc *desc,
                               const RecorderDrawer *drawer, void *arg, char *err, size_t errsz);
