// The settings of the viewers as plain data: the render and dashboard sections of
// config.yaml. config.c fills them; the renderer and the dashboard read them without seeing
// the config module (no yaml, no functions here).
#pragma once

#include <stdbool.h>

#define CFG_PATH_MAX 1024 // longest path a config holds, with its NUL

typedef enum { CAM_FIXED, CAM_FOLLOW } CameraMode;

// the strip plot's wind trace: when any wind is configured, always, never
typedef enum { PLOT_WIND_AUTO, PLOT_WIND_ON, PLOT_WIND_OFF } PlotWind;

// render: headless frames (see the renderer)
typedef struct {
    int width, height;          // frame size [px]
    double fps;                 // frames per second of simulation time
    char out_dir[CFG_PATH_MAX]; // folder for frame_NNNNNN.png, relative to the working folder
    int png_level;              // zlib level 0..9
    int msaa;                   // multisample count: 0 (analytic edges only), 2, 4, 8
    CameraMode camera;          // fixed window or following the drone
    bool hud;                   // text overlay
    bool plot;                  // tension / swing strip plot
    PlotWind plot_wind;         // a wind-speed trace in the strip plot
    double trail;               // payload trail length [s]
} RenderSettings;

// dashboard: the live terminal UI
typedef struct {
    double ref_step;     // x / z reference step per key press [m]
    double rope_step;    // rope-length reference step per key press [m]
    double refresh_hz;   // screen refresh [Hz]
    double speed;        // initial real-time factor
    bool record_session; // write a session file (sessions/ beside the config) as it flies
} DashSettings;
