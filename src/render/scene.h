// What a frame shows and how: the data taken from a Snapshot for one frame (SceneFrame), the
// history behind the trail and the strip plot, the camera, and the scene drawn as a Batch
// of shapes (side view, metres; PHYSICS.md conventions). CPU only, no GL.
#pragma once

#include <stdbool.h>

#include "batch.h"
#include "config/settings.h"
#include "core/ctrlview.h"
#include "core/events.h"
#include "core/status.h"
#include "core/types.h"
#include "font.h"
#include "io/reach.h"
#include "sim/snapshot.h"

#define SCENE_HIST_MAX    1024 // history samples a frame carries
#define SCENE_EVENTS      3    // latest events the HUD lists
#define SCENE_NOTES       2    // a replayed session's latest commands the HUD lists above them
#define SCENE_PLOT_WINDOW 10.0 // time span of the strip plot [s]

// the run's constants the scene needs; the app fills them from the config (src/app/scenecfg.c)
typedef struct {
    int width, height;     // frame size [px]
    double fps;            // frames per second of simulation time
    CameraMode camera;     // fixed window or following the drone
    bool hud, plot;        // overlays
    bool plot_wind;        // the strip plot has a wind-speed trace
    bool windy;            // any wind is configured: the HUD has a wind line
    bool gusts;            // scripted gusts are configured: the HUD has a gust line
    double trail;          // payload trail length [s]
    double tension_max;    // overload limit [N]
    Params params;         // model (arm, masses for the hover thrust, the ground)
    State initial;         // for fitting the fixed camera
    double pay0[2];        // the payload at the initial state [m] (dyn_payload)
    Reference ref;         // references at t = 0
    double fit[4];         // every reference the scenario will fly: x min, x max, z min, z max [m]
    double ground_z;       // where the ground is drawn: world.ground, or 0 without one [m]
    bool has_target;       // world.target_x is a place of its own (else: under the x reference)
    double target_x;       // delivery target [m]
    char model_sha256[65]; // the network's file hash ("" when no network is configured)
    const ReachSet *reach; // render --reach: the enclosure drawn under the flight (NULL: none;
                           // the caller's, kept while the scene draws)
} SceneDesc;

// everything one frame shows, copied out of a Snapshot (no pointers into it)
typedef struct {
    double t;                        // simulation time [s]
    State s;                         // state at t
    Input u;                         // input applied from t
    double q;                        // tension [N]
    double pay[2];                   // payload position (any tether mode) [m]
    Tether tether;                   // taut, slack, or resting on the ground
    bool released;                   // the package lies at package; pay is the empty hook
    double package[2];               // [m]
    Reference ref;                   // references in force
    SnapWorld world;                 // wind, gusts and sensor effects at t
    CtrlView ctrl;                   // what the controller shows (name, loops)
    SnapShield shield;               // the runtime shield: who flies
    unsigned long nevents;           // events so far
    int nev;                         // entries in ev
    Event ev[SCENE_EVENTS];          // the latest events, newest first
    int nnotes;                      // a replayed session's recent commands (render --replay),
    char notes[SCENE_NOTES][128];    // newest first, "4.20 s  x.kd 0.35 -> 0.42"; set after
                                     // scene_capture (which clears them)
    int nhist;                       // entries in hist
    HistSample hist[SCENE_HIST_MAX]; // oldest first, ending with the sample at t
} SceneFrame;

// the recent past of a run, sampled once a frame (every stride frames when the trail or
// the plot spans more than SCENE_HIST_MAX frames); owned by whoever captures frames
typedef struct {
    double window; // time span kept [s]
    long stride;   // frames between samples
    long frames;   // frames captured since the last reset
    double last_t; // time of the last capture [s]
    int n, head;   // samples held, index of the oldest
    HistSample ring[SCENE_HIST_MAX];
} History;

// an empty history for the trail and plot spans of desc
void history_init(History *h, const SceneDesc *desc);

// add the snapshot's present (snap->now) to h (a sample every stride calls). The history
// restarts when time goes backwards (the Sim was reset). Call once per frame.
void history_add(History *h, const Snapshot *snap);

// copy the frame at the snapshot's time into f, with the samples of h inside the trail and
// plot window and the present one last.
void scene_capture(SceneFrame *f, const Snapshot *snap, const History *h);

// a view: pixel = ((x - cx) s + w/2, h/2 - (z - cz) s)
typedef struct {
    double cx, cz; // world point at the frame centre [m]
    double s;      // scale [px/m]
    int w, h;      // frame size [px]
} Camera;

// the camera of a frame: fixed (fitted to the scenario) or following the drone
Camera scene_camera(const SceneDesc *desc, const SceneFrame *f);

// world (x, z) [m] to pixel coordinates (y down)
void camera_project(const Camera *cam, double x, double z, float *px, float *py);

// the whole frame as shapes, in three layers drawn one over the other: the sky (fixed in
// the frame), the world's background (ground, grid, tick labels, target and reference
// markers: it changes only with the camera and the references) and what moves (with the
// wind streaks and arrow, and the marker labels, placed clear of the drone, package and
// rope each frame); all three are cleared first. Returns 0, or -1 with a reason when the
// frame holds a non-finite value (nothing is drawn then) or memory ran out.
int scene_build(const SceneDesc *desc, const Font *font, const SceneFrame *f, Batch *sky, Batch *bg,
                Batch *fg, char *err, size_t errsz);
