#include "scene.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cover.h"
#include "labels.h"

// --- capture -------------------------------------------------------------

// the ring holds one sample fewer than a frame carries: the current one is added on copy
#define RING_CAP (SCENE_HIST_MAX - 1)

void history_init(History *h, const SceneDesc *desc) {
    memset(h, 0, sizeof *h);
    h->window = fmax(desc->trail, desc->plot ? SCENE_PLOT_WINDOW : 0.0);
    double per_frame = h->window * desc->fps;
    h->stride = per_frame > RING_CAP - 2 ? (long)ceil(per_frame / (RING_CAP - 2)) : 1;
}

void history_add(History *h, const Snapshot *snap) {
    double t = snap->t;
    if (h->frames > 0 && t < h->last_t) {
        h->n = h->head = 0;
        h->frames = 0;
    }
    if (h->frames % h->stride == 0) {
        HistSample now = snap->now;
        if (h->n < RING_CAP) {
            h->ring[(h->head + h->n) % RING_CAP] = now;
            h->n++;
        } else {
            h->ring[h->head] = now;
            h->head = (h->head + 1) % RING_CAP;
        }
    }
    h->frames++;
    h->last_t = t;
}

void scene_capture(SceneFrame *f, const Snapshot *snap, const History *h) {
    double t = snap->t;
    f->t = t;
    f->s = snap->s;
    f->u = snap->u;
    f->q = snap->q;
    f->ref = snap->ref;
    f->world = snap->world;
    f->ctrl = snap->ctrl;
    f->shield = snap->shield;
    f->pay[0] = snap->pay[0];
    f->pay[1] = snap->pay[1];
    f->tether = snap->tether;
    f->released = snap->released;
    f->package[0] = snap->package[0];
    f->package[1] = snap->package[1];

    // the latest events, newest first
    f->nevents = snap->event_count;
    f->nev = 0;
    f->nnotes = 0;
    for (int k = 0; k < SCENE_EVENTS && k < snap->nevents; k++) {
        f->ev[f->nev++] = snap->events[snap->nevents - 1 - k];
    }

    // the samples inside the window (and one older, so the trail reaches its far end)
    double from = t - h->window;
    int first = h->n;
    for (int i = 0; i < h->n; i++) {
        if (h->ring[(h->head + i) % RING_CAP].t >= from) {
            first = i;
            break;
        }
    }
    if (first > 0) {
        first--;
    }
    f->nhist = 0;
    for (int i = first; i < h->n; i++) {
        const HistSample *hs = &h->ring[(h->head + i) % RING_CAP];
        if (hs->t <= t) {
            f->hist[f->nhist++] = *hs;
        }
    }
    // and the present, when it was not sampled
    if (f->nhist == 0 || f->hist[f->nhist - 1].t != t) {
        f->hist[f->nhist++] = snap->now;
    }
}

// the smallest text scale: 18 px HUD values stay 13.5 px, 14.5 px notes 11 px
#define TEXT_MIN_UI 0.75f

// the strip plot's panel size [design px]: two strips, or three with the wind
static void plot_size(const SceneDesc *d, double *w, double *h) {
    *w = 404.0;
    *h = d->plot_wind ? 240.0 : 226.0;
}

// --- camera -------------------------------------------------------------------------------

// frame margins as fractions of the frame: sides, top, bottom (room for the ground)
#define FIT_SIDE   0.07
#define FIT_TOP    0.10
#define FIT_BOTTOM 0.16
// the HUD and the plot sit in the top corners: the fixed camera keeps the flight below them
#define FIT_TOP_PANELS 0.35

// the drone's extent around its centre [m]: sideways, above (thrust arrows), below
static void drone_extent(const Params *p, double *side, double *up, double *down) {
    *side = 1.6 * p->d;
    *up = 2.2 * p->d;
    *down = 0.6 * p->d;
}

Camera scene_camera(const SceneDesc *desc, const SceneFrame *f) {
    Camera cam = {.w = desc->width, .h = desc->height};
    double side, up, down;
    drone_extent(&desc->params, &side, &up, &down);
    double W = desc->width, H = desc->height;
    double top = desc->camera == CAM_FIXED && (desc->hud || desc->plot) ? FIT_TOP_PANELS : FIT_TOP;
    if (desc->camera == CAM_FIXED && desc->plot) {
        // below the plot, which text keeps legible on small frames, but never past half
        double tu = fmax(H / 720.0, TEXT_MIN_UI), pw, ph;
        plot_size(desc, &pw, &ph);
        top = fmax(top, fmin(0.5, (16.0 + ph + 12.0) * tu / H));
    }
    double avail_w = W * (1.0 - 2.0 * FIT_SIDE), avail_h = H * (1.0 - top - FIT_BOTTOM);
    const double payload_pad = 0.15;

    if (desc->camera == CAM_FOLLOW) {
        // a fixed scale for the run, centred between the drone and its payload
        double lmax = fmax(desc->initial.s[ST_L], desc->ref.l);
        double view = fmax(3.0, 2.0 * (lmax + up + 0.5));
        cam.s = H * 0.8 / view;
        cam.cx = f->s.s[ST_XQ];
        cam.cz = 0.5 * (f->s.s[ST_ZQ] + up + f->pay[1] - payload_pad);
        return cam;
    }

    // fixed: the initial state, the references and the target, with the ground when near
    const State *s0 = &desc->initial;
    const Reference *r = &desc->ref;
    const double *p0 = desc->pay0;
    const double *fb = desc->fit; // and every reference of the scenario
    double xmin = fmin(fmin(s0->s[ST_XQ], r->x), fb[0]) - side;
    double xmax = fmax(fmax(s0->s[ST_XQ], r->x), fb[1]) + side;
    double zmax = fmax(fmax(s0->s[ST_ZQ], r->z), fb[3]) + up;
    double zmin =
        fmin(fmin(fmin(s0->s[ST_ZQ], r->z) - down, fmin(p0[1], r->z - r->l) - payload_pad),
             fb[2] - payload_pad);
    xmin = fmin(xmin, p0[0] - payload_pad);
    xmax = fmax(xmax, p0[0] + payload_pad);
    if (desc->reach != NULL) {
        // and the whole enclosure: the drone's boxes with the drone around them, the payload's
        const ReachBox *q = &desc->reach->all_q, *p = &desc->reach->all_p;
        xmin = fmin(xmin, fmin(q->x0 - side, p->x0 - payload_pad));
        xmax = fmax(xmax, fmax(q->x1 + side, p->x1 + payload_pad));
        zmax = fmax(zmax, fmax(q->z1 + up, p->z1 + payload_pad));
        zmin = fmin(zmin, fmin(q->z0 - down, p->z0 - payload_pad));
    }
    double height = zmax - zmin, gz = desc->ground_z;
    if (zmin > gz && zmin - gz < 4.0 * height + 10.0) {
        zmin = gz; // the ground and the target belong in the picture
    }
    double dx = fmax(xmax - xmin, 1.0), dz = fmax(zmax - zmin, 3.0);
    cam.s = fmin(avail_w / dx, avail_h / dz);
    cam.cx = 0.5 * (xmin + xmax);
    // the lowest point sits at the bottom margin
    cam.cz = zmin + (H * (1.0 - FIT_BOTTOM) - 0.5 * H) / cam.s;
    return cam;
}

void camera_project(const Camera *cam, double x, double z, float *px, float *py) {
    *px = (float)((x - cam->cx) * cam->s + 0.5 * cam->w);
    *py = (float)(0.5 * cam->h - (z - cam->cz) * cam->s);
}

// --- drawing helpers -----------------------------------------------------------------------

// palette
static const Rgba SKY_TOP = {0.30f, 0.52f, 0.78f, 1.0f};
static const Rgba SKY_LOW = {0.80f, 0.88f, 0.95f, 1.0f};
static const Rgba GROUND_TOP = {0.44f, 0.58f, 0.32f, 1.0f};
static const Rgba GROUND_LOW = {0.29f, 0.40f, 0.22f, 1.0f};
static const Rgba GROUND_EDGE = {0.24f, 0.33f, 0.18f, 1.0f};
static const Rgba WHITE = {1.0f, 1.0f, 1.0f, 1.0f};
static const Rgba INK = {0.06f, 0.08f, 0.12f, 1.0f};
static const Rgba LABEL = {0.70f, 0.77f, 0.87f, 1.0f};
static const Rgba ROPE_SLACK = {0.62f, 0.72f, 0.88f, 1.0f};
static const Rgba ROPE_LOW = {0.16f, 0.70f, 0.32f, 1.0f};
static const Rgba ROPE_HIGH = {0.97f, 0.78f, 0.16f, 1.0f};
static const Rgba ROPE_OVER = {0.90f, 0.14f, 0.10f, 1.0f};
static const Rgba THRUST = {1.0f, 0.56f, 0.10f, 0.92f};
static const Rgba BODY = {0.14f, 0.16f, 0.20f, 1.0f};
static const Rgba ARM = {0.30f, 0.33f, 0.38f, 1.0f};
static const Rgba ACCENT = {0.96f, 0.45f, 0.12f, 1.0f};
static const Rgba ROTOR = {0.86f, 0.89f, 0.93f, 0.85f};
static const Rgba BOX = {0.78f, 0.60f, 0.38f, 1.0f};
static const Rgba BOX_EDGE = {0.45f, 0.32f, 0.18f, 1.0f};
static const Rgba TAPE = {0.93f, 0.85f, 0.66f, 1.0f};
static const Rgba TARGET = {0.99f, 0.80f, 0.10f, 1.0f};
static const Rgba PLOT_Q = {0.99f, 0.74f, 0.26f, 1.0f};
static const Rgba PLOT_PHI = {0.40f, 0.82f, 1.0f, 1.0f};
static const Rgba WIND = {0.93f, 0.30f, 0.75f, 1.0f};    // the wind arrow and its plot trace
static const Rgba REACH_Q = {1.00f, 0.42f, 0.26f, 1.0f}; // the drone's enclosure
static const Rgba REACH_P = {0.62f, 0.30f, 0.95f, 1.0f}; // the payload's enclosure

// the rope's colour for tension q [N] against the overload limit qmax [N]
static Rgba rope_color(double q, double qmax) {
    if (!(q > 0.0)) {
        return ROPE_SLACK;
    }
    if (q >= qmax) {
        return ROPE_OVER;
    }
    double f = (q / qmax - 0.4) / 0.6;
    return rgba_mix(ROPE_LOW, ROPE_HIGH, (float)fmin(fmax(f, 0.0), 1.0));
}

// v with decimals digits, never "-0.0"
static void fmt_num(char *buf, size_t n, double v, int decimals) {
    snprintf(buf, n, "%.*f", decimals, v);
    bool zero = true;
    for (const char *c = buf; *c; c++) {
        if (*c >= '1' && *c <= '9') {
            zero = false;
        }
    }
    if (zero && buf[0] == '-') {
        memmove(buf, buf + 1, strlen(buf));
    }
}

// a grid step of 1, 2 or 5 times a power of ten with at least min_px pixels between lines
static double grid_step(double s, double min_px) {
    for (int e = -3; e <= 6; e++) {
        static const double m[3] = {1.0, 2.0, 5.0};
        for (int k = 0; k < 3; k++) {
            double step = m[k] * pow(10.0, e);
            if (step * s >= min_px) {
                return step;
            }
        }
    }
    return 1e6;
}

// tick label text of a grid value (no "-0", no trailing zeros)
static void fmt_tick(char *buf, size_t n, double v, double step) {
    int decimals = step >= 1.0 ? 0 : (int)ceil(-log10(step) - 1e-9);
    fmt_num(buf, n, v, decimals);
}

// the HUD's rows in the order they are drawn
typedef enum {
    HR_TIME,
    HR_TENSION,
    HR_SWING,
    HR_ROPE,
    HR_THRUST,
    HR_CONTROL,
    HR_WIND,
    HR_GUST,
    HR_REACH, // the enclosure's legend (render --reach): a caption and two rows
    HR_COUNT
} HudRow;

#define SCENE_AVOID_MAX 48 // boxes the labels keep clear of

typedef struct {
    const SceneDesc *desc;
    const Font *font;
    const SceneFrame *f;
    Batch *b;
    Camera cam;
    float ui;                        // pixels per design pixel (720 rows)
    float tu;                        // the same for text: never below legibility (TEXT_MIN_UI)
    float hud_x1, hud_y1;            // the HUD panel's bottom-right corner, 0 when none
    float plot_x0, plot_y1;          // the plot panel's left and bottom edges
    bool plot_fits;                  // the plot has room beside the HUD
    bool hud_fits;                   // the HUD has room at all
    bool row[HR_COUNT];              // the HUD rows shown
    int hud_nev;                     // events listed (-1: the list is dropped)
    int hud_hidden;                  // lines dropped for want of room
    LabelBox avoid[SCENE_AVOID_MAX]; // what the labels must not cover
    int navoid;
} Ctx;

// keep the labels clear of the box (x0, y0) - (x1, y1) [px]
static void avoid_box(Ctx *c, float x0, float y0, float x1, float y1) {
    if (c->navoid < SCENE_AVOID_MAX) {
        c->avoid[c->navoid++] =
            (LabelBox){fminf(x0, x1), fminf(y0, y1), fmaxf(x0, x1), fmaxf(y0, y1)};
    }
}

// keep the labels clear of the segment a-b with half width r [px] (a run of boxes along it)
static void avoid_segment(Ctx *c, float ax, float ay, float bx, float by, float r) {
    const int n = 8;
    for (int i = 0; i < n; i++) {
        float x0 = ax + (bx - ax) * (float)i / n, y0 = ay + (by - ay) * (float)i / n;
        float x1 = ax + (bx - ax) * (float)(i + 1) / n, y1 = ay + (by - ay) * (float)(i + 1) / n;
        avoid_box(c, fminf(x0, x1) - r, fminf(y0, y1) - r, fmaxf(x0, x1) + r, fmaxf(y0, y1) + r);
    }
}

static float halo_w(const Ctx *c) {
    return 1.8f * c->ui;
}

static const Rgba HALO = {0.05f, 0.07f, 0.10f, 0.55f};

// --- background: sky, ground, grid, ticks ---------------------------------------------------

static void draw_background(Ctx *c) {
    Batch *b = c->b;
    const Camera *cam = &c->cam;
    float W = (float)cam->w, H = (float)cam->h, ui = c->ui;
    float gx, gy;
    double gz = c->desc->ground_z;
    camera_project(cam, 0.0, gz, &gx, &gy);
    float horizon = fminf(fmaxf(gy, 0.0f), H);
    if (horizon < H) {
        batch_rect(b, 0, horizon, W, H, GROUND_TOP, GROUND_LOW);
    }

    // the metric grid over the sky: minor lines, then major ones
    double step = grid_step(cam->s, 80.0 * ui);
    double minor = step / (fabs(step / pow(10.0, floor(log10(step))) - 2.0) < 1e-9 ? 4.0 : 5.0);
    double x0 = cam->cx - 0.5 * W / cam->s, x1 = cam->cx + 0.5 * W / cam->s;
    double z0 = cam->cz - 0.5 * H / cam->s, z1 = cam->cz + 0.5 * H / cam->s;
    // lines one device pixel wide (or more for larger frames), snapped to whole pixels so
    // that they need no edge smoothing and draw with the cheap flat program
    float lw = fmaxf(1.0f, roundf(ui));
    for (int pass = 0; pass < 2; pass++) {
        double st = pass == 0 ? minor : step;
        if (st * cam->s < 12.0 * ui) {
            continue;
        }
        Rgba col = pass == 0 ? rgba(1, 1, 1, 0.10f) : rgba(1, 1, 1, 0.30f);
        for (double x = ceil(x0 / st) * st; x <= x1; x += st) {
            float px, py;
            camera_project(cam, x, gz, &px, &py);
            px = floorf(px - 0.5f * lw + 0.5f);
            batch_rect(b, px, 0.0f, px + lw, horizon, col, col);
        }
        for (double z = fmax(ceil(z0 / st) * st, ceil(gz / st + 1e-9) * st); z <= z1; z += st) {
            float px, py;
            camera_project(cam, 0.0, z, &px, &py);
            py = floorf(py - 0.5f * lw + 0.5f);
            if (py + lw < horizon) {
                batch_rect(b, 0.0f, py, W, py + lw, col, col);
            }
        }
    }

    // the ground surface and its ruler
    float label_px = 15.0f * c->tu;
    char txt[32];
    if (gy >= 0.0f && gy < H) {
        batch_rect(b, 0, gy, W, gy + 3.0f * ui, rgba(0.55f, 0.70f, 0.38f, 1), GROUND_TOP);
        batch_capsule(b, -4.0f, gy, W + 4.0f, gy, 1.0f * ui, GROUND_EDGE);
        for (double x = ceil(x0 / step) * step; x <= x1; x += step) {
            float px, py;
            camera_project(cam, x, gz, &px, &py);
            batch_capsule(b, px, gy, px, gy + 7.0f * ui, 0.9f * ui, GROUND_EDGE);
            fmt_tick(txt, sizeof txt, x, step);
            float tw = 0.5f * font_text_width(c->font, txt, label_px);
            if (px - tw > 2.0f * ui && px + tw < W - 2.0f * ui) {
                batch_text(b, c->font, px, gy + 24.0f * ui, label_px, txt, ALIGN_CENTER, WHITE,
                           halo_w(c), HALO);
            }
        }
        batch_text(b, c->font, W - 12.0f * ui, gy + 44.0f * ui, label_px, "x [m]", ALIGN_RIGHT,
                   WHITE, halo_w(c), HALO);
    } else {
        for (double x = ceil(x0 / step) * step; x <= x1; x += step) {
            float px, py;
            camera_project(cam, x, 0.0, &px, &py);
            fmt_tick(txt, sizeof txt, x, step);
            float tw = 0.5f * font_text_width(c->font, txt, label_px);
            if (px - tw > 2.0f * ui && px + tw < W - 2.0f * ui) {
                batch_text(b, c->font, px, H - 10.0f * ui, label_px, txt, ALIGN_CENTER, WHITE,
                           halo_w(c), HALO);
            }
        }
    }

    // height labels down the left edge, or just right of the HUD where it covers the edge
    // the axis title low on the left, above the ground or the x labels, away from the drone
    float zy = (horizon < H ? horizon : H - 24.0f * ui) - 30.0f * ui;
    batch_text(b, c->font, 10.0f * ui, zy, label_px, "z [m]", ALIGN_LEFT, WHITE, halo_w(c), HALO);
    for (double z = ceil(z0 / step) * step; z <= z1; z += step) {
        float px, py;
        camera_project(cam, 0.0, z, &px, &py);
        float ty = py + 5.0f * ui;
        if (py > horizon - 4.0f * ui || py < 12.0f * ui ||
            (ty > zy - 20.0f * ui && ty < zy + 22.0f * ui)) {
            continue;
        }
        float lx =
            c->hud_y1 > 0.0f && ty < c->hud_y1 + 16.0f * ui ? c->hud_x1 + 10.0f * ui : 10.0f * ui;
        fmt_tick(txt, sizeof txt, z, step);
        batch_text(b, c->font, lx, ty, label_px, txt, ALIGN_LEFT, WHITE, halo_w(c), HALO);
    }
}

// --- markers: target, reference ------------------------------------------------------------

static void draw_markers(Ctx *c) {
    Batch *b = c->b;
    const SceneFrame *f = c->f;
    float ui = c->ui;
    float tx, ty;
    camera_project(&c->cam, c->desc->has_target ? c->desc->target_x : f->ref.x, c->desc->ground_z,
                   &tx, &ty);

    // the delivery target: a pad on the ground at world.target_x (or under the x reference)
    float hw = fmaxf(0.25f * (float)c->cam.s, 16.0f * ui);
    batch_box(b, tx, ty - 2.0f * ui, hw + 1.5f * ui, 4.5f * ui, 1, 0, 2.5f * ui, INK);
    batch_box(b, tx, ty - 2.0f * ui, hw, 3.0f * ui, 1, 0, 2.0f * ui, TARGET);
    for (float k = -hw + 6.0f * ui; k < hw - 3.0f * ui; k += 12.0f * ui) {
        batch_capsule(b, tx + k, ty - 0.5f * ui, tx + k + 4.0f * ui, ty - 3.5f * ui, 1.2f * ui,
                      rgba(0.15f, 0.13f, 0.05f, 0.85f));
    }
    batch_triangle(b, tx, ty - 10.0f * ui, 0, 1, 12.0f * ui, 7.0f * ui,
                   rgba(0.15f, 0.13f, 0.05f, 0.9f));
    batch_triangle(b, tx, ty - 12.0f * ui, 0, 1, 9.0f * ui, 5.0f * ui, TARGET);

    // the position reference: a ring with a cross, a faint guide down to the target
    float rx, ry;
    camera_project(&c->cam, f->ref.x, f->ref.z, &rx, &ry);
    float rr = 13.0f * ui;
    batch_dashed(b, rx, ry + rr, rx, ty - 24.0f * ui, 0.8f * ui, 6.0f * ui, 6.0f * ui,
                 rgba(1, 1, 1, 0.35f));
    batch_ring(b, rx, ry, rr, 2.4f * ui, rgba(0.05f, 0.07f, 0.10f, 0.30f));
    batch_ring(b, rx, ry, rr, 1.1f * ui, rgba(1, 1, 1, 0.9f));
    for (int k = 0; k < 4; k++) {
        float dx = k == 0   ? 1.0f
                   : k == 1 ? -1.0f
                            : 0.0f,
              dy = k == 2   ? 1.0f
                   : k == 3 ? -1.0f
                            : 0.0f;
        batch_capsule(b, rx + dx * (rr - 5.0f * ui), ry + dy * (rr - 5.0f * ui),
                      rx + dx * (rr + 6.0f * ui), ry + dy * (rr + 6.0f * ui), 1.0f * ui,
                      rgba(1, 1, 1, 0.9f));
    }
}

// --- the payload trail, rope, payload --------------------------------------------------------

static void draw_trail(Ctx *c) {
    const SceneFrame *f = c->f;
    double span = c->desc->trail;
    if (span <= 0.0 || f->nhist < 2) {
        return;
    }
    float xy[2 * SCENE_HIST_MAX];
    Rgba col[SCENE_HIST_MAX];
    int n = 0;
    for (int i = 0; i < f->nhist; i++) {
        const HistSample *h = &f->hist[i];
        double age = f->t - h->t;
        if (age > span && !(i + 1 < f->nhist && f->t - f->hist[i + 1].t < span)) {
            continue;
        }
        double fade = 1.0 - fmin(age / span, 1.0);
        camera_project(&c->cam, h->xp, h->zp, &xy[2 * n], &xy[2 * n + 1]);
        col[n] = rgba(1.0f, 1.0f, 1.0f, (float)(0.85 * fade * fade));
        n++;
    }
    batch_polyline(c->b, xy, col, n, 1.5f * c->ui);
}

// the drone's draw scale [px/m]: true scale, but never narrower than 84 design pixels
// (rotor tip to rotor tip), so that it reads in a wide view
static float drone_scale(const Ctx *c) {
    double span = 3.1 * c->desc->params.d;
    return (float)fmax(c->cam.s, 84.0 * c->ui / span);
}

static void draw_rope_payload(Ctx *c) {
    Batch *b = c->b;
    const SceneFrame *f = c->f;
    float ui = c->ui;
    float qx, qy, px, py;
    camera_project(&c->cam, f->s.s[ST_XQ], f->s.s[ST_ZQ], &qx, &qy);
    camera_project(&c->cam, f->pay[0], f->pay[1], &px, &py);
    double phi = f->s.s[ST_PHI];
    // rope direction on screen (quad to payload) and across it
    float ux = (float)sin(phi), uy = (float)cos(phi);

    bool taut = f->tether == TETHER_TAUT && f->q > 0.0;
    Rgba rc = rope_color(taut ? f->q : 0.0, c->desc->tension_max);
    if (taut) {
        batch_capsule(b, qx, qy, px, py, 3.3f * ui, rgba(0.05f, 0.07f, 0.10f, 0.35f));
        batch_capsule(b, qx, qy, px, py, 2.2f * ui, rc);
    } else {
        batch_dashed(b, qx, qy, px, py, 1.6f * ui, 7.0f * ui, 5.0f * ui, rc);
    }

    // the rope-length reference: a bar across the rope at l_ref from the drone
    float lx = qx + ux * (float)(f->ref.l * c->cam.s), ly = qy + uy * (float)(f->ref.l * c->cam.s);
    float bw = 10.0f * ui;
    batch_capsule(b, lx - uy * bw, ly + ux * bw, lx + uy * bw, ly - ux * bw, 2.4f * ui,
                  rgba(0.05f, 0.07f, 0.10f, 0.45f));
    batch_capsule(b, lx - uy * bw, ly + ux * bw, lx + uy * bw, ly - ux * bw, 1.2f * ui, WHITE);

    // the package: a box hanging along the rope, with tape and a hook; once released it lies
    // where it was set down and the rope ends in the empty hook
    float hs = fmaxf(0.075f * (float)c->cam.s, 10.0f * ui);
    batch_ring(b, px - ux * (hs + 2.5f * ui), py - uy * (hs + 2.5f * ui), 3.0f * ui, 1.1f * ui,
               rgba(0.2f, 0.2f, 0.22f, 1));
    if (f->released) {
        camera_project(&c->cam, f->package[0], f->package[1], &px, &py);
        py -= hs; // resting on its bottom face
        ux = 0.0f;
        uy = 1.0f;
    }
    batch_box(b, px, py, hs + 1.5f * ui, hs + 1.5f * ui, ux, uy, 3.0f * ui, BOX_EDGE);
    batch_box(b, px, py, hs, hs, ux, uy, 2.0f * ui, BOX);
    batch_box(b, px, py, hs, 0.22f * hs, ux, uy, 0.0f, TAPE);
    batch_box(b, px + ux * 0.55f * hs - uy * 0.5f * hs, py + uy * 0.55f * hs + ux * 0.5f * hs,
              0.18f * hs, 0.12f * hs, ux, uy, 0.5f * ui, rgba(0.45f, 0.32f, 0.18f, 0.6f));
}

// --- the drone -------------------------------------------------------------------------------

typedef struct {
    float ox, oy; // centre [px]
    float bx[2];  // body x axis on screen, scaled [px/m]
    float bz[2];  // thrust axis on screen, scaled [px/m]
    float k;      // scale [px/m]
} Body;

// the screen point at a b_x + c b_z [m] from the drone's centre
static void body_pt(const Body *d, double a, double c, float *x, float *y) {
    *x = d->ox + (float)a * d->bx[0] + (float)c * d->bz[0];
    *y = d->oy + (float)a * d->bx[1] + (float)c * d->bz[1];
}

static void draw_drone(Ctx *c) {
    Batch *b = c->b;
    const SceneFrame *f = c->f;
    const Params *pm = &c->desc->params;
    float ui = c->ui;
    double th = f->s.s[ST_TH], d = pm->d;
    Body bd = {.k = drone_scale(c)};
    camera_project(&c->cam, f->s.s[ST_XQ], f->s.s[ST_ZQ], &bd.ox, &bd.oy);
    // b_x = [cos th, sin th], b_z = [-sin th, cos th] (PHYSICS.md), screen y points down
    float ax = (float)cos(th), ay = (float)-sin(th);
    bd.bx[0] = ax * bd.k;
    bd.bx[1] = ay * bd.k;
    bd.bz[0] = (float)-sin(th) * bd.k;
    bd.bz[1] = (float)-cos(th) * bd.k;
    float zx = bd.bz[0] / bd.k, zy = bd.bz[1] / bd.k; // unit thrust axis on screen
    float k = bd.k, dk = (float)d * k;                // d in pixels
    float x0, y0, x1, y1;
    double hover_side = 0.5 * (pm->m_q + pm->m_p) * pm->g;
    double side_thrust[2] = {f->u.u[IN_T1] + f->u.u[IN_T2], f->u.u[IN_T3] + f->u.u[IN_T4]};
    double rr = 0.55 * d; // rotor radius [m]
    float thin = 1.0f * ui;

    // the far rotor of each pair (2 and 4), a little higher and paler
    for (int side = 0; side < 2; side++) {
        double a = side == 0 ? -d : d;
        body_pt(&bd, a - rr, 0.31 * d, &x0, &y0);
        body_pt(&bd, a + rr, 0.31 * d, &x1, &y1);
        batch_capsule(b, x0, y0, x1, y1, fmaxf(0.03f * dk, thin), rgba_alpha(ROTOR, 0.45f));
    }

    // landing legs with feet
    for (int sgn = -1; sgn <= 1; sgn += 2) {
        body_pt(&bd, sgn * 0.26 * d, -0.14 * d, &x0, &y0);
        body_pt(&bd, sgn * 0.42 * d, -0.46 * d, &x1, &y1);
        batch_capsule(b, x0, y0, x1, y1, fmaxf(0.028f * dk, 0.8f * ui), ARM);
        body_pt(&bd, sgn * 0.30 * d, -0.46 * d, &x0, &y0);
        body_pt(&bd, sgn * 0.56 * d, -0.46 * d, &x1, &y1);
        batch_capsule(b, x0, y0, x1, y1, fmaxf(0.034f * dk, 0.8f * ui), BODY);
    }

    // the arm through the body, and the motors at its ends: 1, 2 at -d b_x, 3, 4 at +d b_x
    body_pt(&bd, -d, 0.02 * d, &x0, &y0);
    body_pt(&bd, d, 0.02 * d, &x1, &y1);
    batch_capsule(b, x0, y0, x1, y1, fmaxf(0.055f * dk, thin), ARM);
    for (int side = 0; side < 2; side++) {
        double a = side == 0 ? -d : d;
        body_pt(&bd, a, 0.11 * d, &x0, &y0);
        batch_box(b, x0, y0, 0.085f * dk, 0.13f * dk, ax, ay, 0.035f * dk, BODY);
    }

    // the body: a light rim for contrast, the hull, a canopy and an accent stripe
    body_pt(&bd, 0.0, 0.02 * d, &x0, &y0);
    batch_box(b, x0, y0, 0.40f * dk + 1.2f * ui, 0.19f * dk + 1.2f * ui, ax, ay,
              0.13f * dk + 1.2f * ui, rgba(0.92f, 0.94f, 0.97f, 0.45f));
    batch_box(b, x0, y0, 0.40f * dk, 0.19f * dk, ax, ay, 0.13f * dk, BODY);
    body_pt(&bd, 0.0, 0.15 * d, &x0, &y0);
    batch_box(b, x0, y0, 0.25f * dk, 0.09f * dk, ax, ay, 0.09f * dk,
              rgba(0.34f, 0.39f, 0.46f, 1.0f));
    body_pt(&bd, 0.0, -0.05 * d, &x0, &y0);
    batch_box(b, x0, y0, 0.30f * dk, 0.028f * dk, ax, ay, 0.028f * dk, ACCENT);

    // the near rotors (1 and 3) with their hubs
    for (int side = 0; side < 2; side++) {
        double a = side == 0 ? -d : d;
        body_pt(&bd, a - rr, 0.26 * d, &x0, &y0);
        body_pt(&bd, a + rr, 0.26 * d, &x1, &y1);
        batch_capsule(b, x0, y0, x1, y1, fmaxf(0.035f * dk, thin), ROTOR);
        body_pt(&bd, a, 0.26 * d, &x0, &y0);
        batch_circle(b, x0, y0, fmaxf(0.055f * dk, 1.5f * ui), BODY);
    }

    // thrust of each pair: an arrow along b_z, 1.4 d long at hover
    for (int side = 0; side < 2; side++) {
        double a = side == 0 ? -d : d;
        double len = 1.4 * d * side_thrust[side] / hover_side;
        if (!(len > 1e-3 * d)) {
            continue;
        }
        float lpx = (float)len * k;
        float head = fminf(0.32f * dk, lpx);
        body_pt(&bd, a, 0.34 * d, &x0, &y0);
        float tipx = x0 + zx * lpx, tipy = y0 + zy * lpx;
        float r = fmaxf(0.05f * dk, 1.2f * ui);
        if (lpx > head) {
            batch_capsule(b, x0, y0, tipx - zx * head * 0.8f, tipy - zy * head * 0.8f, r, THRUST);
        }
        batch_triangle(b, tipx, tipy, zx, zy, head, 0.17f * dk + r, THRUST);
    }
}

// a soft shadow on the ground under the drone and under the package
static void draw_shadows(Ctx *c) {
    const SceneFrame *f = c->f;
    float gx, gy;
    double gz = c->desc->ground_z;
    camera_project(&c->cam, 0.0, gz, &gx, &gy);
    if (gy < 0.0f || gy > (float)c->cam.h) {
        return;
    }
    const double *p = f->released ? f->package : f->pay;
    const double xs[2] = {f->s.s[ST_XQ], p[0]}, zs[2] = {f->s.s[ST_ZQ] - gz, p[1] - gz};
    const float size[2] = {0.5f * 3.1f * (float)c->desc->params.d * drone_scale(c),
                           fmaxf(0.075f * (float)c->cam.s, 10.0f * c->ui)};
    for (int i = 0; i < 2; i++) {
        if (zs[i] < 0.0) {
            continue;
        }
        float sx, sy;
        camera_project(&c->cam, xs[i], gz, &sx, &sy);
        float a = 0.30f / (1.0f + (float)zs[i] / 3.0f);
        float hw = size[i] * (1.0f + (float)zs[i] / 12.0f);
        float hh = 2.5f * c->ui;
        batch_box(c->b, sx, gy + 1.5f * c->ui, hw, hh, 1, 0, hh, rgba(0.1f, 0.14f, 0.06f, a));
    }
}

// --- wind: streaks across the sky, the arrow at the drone ---------------------------------

// the wind [m/s] below which nothing is drawn for it
#define WIND_MIN 0.05

// a well-mixed 32-bit hash of a and b (deterministic streak placement)
static uint32_t mix32(uint32_t a, uint32_t b) {
    uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u + (a << 6) + (a >> 2));
    h ^= h >> 16;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13;
    h *= 0xC2B2AE35u;
    h ^= h >> 16;
    return h;
}

static float unit_of(uint32_t h) {
    return (float)(h >> 8) * (1.0f / 16777216.0f);
}

// faint streaks moving with the wind over the sky. Each lives STREAK_LIFE seconds from a spot
// hashed from its number and its life count, so a frame depends on its time and wind alone.
#define STREAKS     40
#define STREAK_LIFE 1.6
static void draw_streaks(Ctx *c) {
    const SceneFrame *f = c->f;
    double wx = f->world.wind[0], wz = f->world.wind[1], speed = hypot(wx, wz);
    if (!(speed >= WIND_MIN)) {
        return;
    }
    float ui = c->ui, W = (float)c->cam.w, H = (float)c->cam.h;
    float gx, gy;
    camera_project(&c->cam, 0.0, c->desc->ground_z, &gx, &gy);
    float horizon = fminf(gy, H);
    if (horizon <= 0.0f) {
        return;
    }
    // screen velocity [px/s], its direction, the travel over one life
    float vx = (float)(wx * c->cam.s), vy = (float)(-wz * c->cam.s);
    float dx = (float)(wx / speed), dy = (float)(-wz / speed);
    float len = fminf(fmaxf((float)(speed * 0.15 * c->cam.s), 10.0f * ui), 60.0f * ui);
    float spanx = fabsf(vx) * (float)STREAK_LIFE, spany = fabsf(vy) * (float)STREAK_LIFE;
    float strength = (float)fmin(speed / 3.0, 1.0);
    for (uint32_t k = 0; k < STREAKS; k++) {
        double phase = unit_of(mix32(k, 0xA5A5u)) * STREAK_LIFE;
        double life = floor((f->t + phase) / STREAK_LIFE);
        float age = (float)(f->t + phase - life * STREAK_LIFE);
        uint32_t h = mix32(k, (uint32_t)(int64_t)life);
        // spawn upwind of the frame as far as a life carries it, so the sky stays covered
        float sx = unit_of(h) * (W + spanx) - (vx > 0.0f ? spanx : 0.0f);
        float sy = unit_of(mix32(h, 7u)) * (horizon + spany) - (vy > 0.0f ? spany : 0.0f);
        float px = sx + vx * age, py = sy + vy * age;
        if (py < 0.0f || py > horizon - 2.0f * ui || px < -len || px > W + len) {
            continue;
        }
        float fade = sinf((float)QT_PI * age / (float)STREAK_LIFE);
        Rgba col = rgba(1.0f, 1.0f, 1.0f, 0.28f * strength * fade);
        batch_capsule(c->b, px - dx * len, py - dy * len, px, py, 0.9f * ui, col);
    }
}

// the label's box height and baseline offset at size px
static void label_metrics(const Font *font, float px, float *h, float *asc) {
    float k = font->size > 0.0f ? px / font->size : 1.0f;
    *asc = font->ascender * k;
    *h = (font->ascender - font->descender) * k;
}

// the wind arrow by the drone, above it where that is free of the panels, the rope and the
// package (else the first free spot around it): tail, tip [px] and the label's baseline
// centre; false when there is no wind to show
static bool wind_arrow(const Ctx *c, float *x0, float *y0, float *x1, float *y1, float *lx,
                       float *ly) {
    const SceneFrame *f = c->f;
    double wx = f->world.wind[0], wz = f->world.wind[1], speed = hypot(wx, wz);
    if (!(speed >= WIND_MIN)) {
        return false;
    }
    float ui = c->ui;
    float qx, qy, px, py;
    camera_project(&c->cam, f->s.s[ST_XQ], f->s.s[ST_ZQ], &qx, &qy);
    camera_project(&c->cam, f->pay[0], f->pay[1], &px, &py);
    float dk = (float)c->desc->params.d * drone_scale(c);
    // 14 design px per m/s, at least a head's length, at most 10 m/s worth
    float len = fminf(fmaxf((float)speed * 14.0f * ui, 18.0f * ui), 140.0f * ui);
    float dx = (float)(wx / speed), dy = (float)(-wz / speed);
    // the arrow and its label as one box
    float tpx = 14.0f * c->tu, th, asc;
    label_metrics(c->font, tpx, &th, &asc);
    float tw = font_text_width(c->font, "wind 00.0 m/s", tpx);
    float bw = fmaxf(len + 18.0f * ui, tw),
          bh = th + 4.0f * ui + fmaxf(fabsf(dy) * len, 0.0f) + 18.0f * ui;
    LabelBox avoid[12];
    int n = 0;
    if (c->hud_y1 > 0.0f) {
        avoid[n++] = (LabelBox){0.0f, 0.0f, c->hud_x1 + 4.0f * ui, c->hud_y1 + 4.0f * ui};
    }
    if (c->desc->plot && c->plot_fits) {
        avoid[n++] =
            (LabelBox){c->plot_x0 - 4.0f * ui, 0.0f, (float)c->cam.w, c->plot_y1 + 4.0f * ui};
    }
    float hs = fmaxf(0.075f * (float)c->cam.s, 10.0f * ui) + 6.0f * ui;
    avoid[n++] = (LabelBox){px - hs, py - hs, px + hs, py + hs};
    for (int i = 0; i < 8; i++) {
        float ax = qx + (px - qx) * (float)i / 8.0f, ay = qy + (py - qy) * (float)i / 8.0f;
        float bx = qx + (px - qx) * (float)(i + 1) / 8.0f,
              by = qy + (py - qy) * (float)(i + 1) / 8.0f;
        avoid[n++] = (LabelBox){fminf(ax, bx) - 4.0f * ui, fminf(ay, by) - 4.0f * ui,
                                fmaxf(ax, bx) + 4.0f * ui, fmaxf(ay, by) + 4.0f * ui};
    }
    LabelBox frame = {2.0f, 2.0f, (float)c->cam.w - 2.0f, (float)c->cam.h - 2.0f};
    float gx = 1.8f * dk, gy = 2.4f * dk;
    // straight above first, then the placer's order
    LabelBox at = label_candidate(qx, qy, bw, bh, gx, gy, 4);
    bool free_ = at.x0 >= frame.x0 && at.y0 >= frame.y0 && at.x1 <= frame.x1 && at.y1 <= frame.y1;
    for (int i = 0; i < n && free_; i++) {
        free_ = !label_overlap(&at, &avoid[i]);
    }
    if (!free_) {
        label_place(qx, qy, bw, bh, gx, gy, avoid, n, &frame, &at);
    }
    float cx = 0.5f * (at.x0 + at.x1),
          cy = at.y0 + th + 4.0f * ui + 0.5f * (at.y1 - at.y0 - th - 4.0f * ui);
    *x0 = cx - 0.5f * dx * len;
    *y0 = cy - 0.5f * dy * len;
    *x1 = cx + 0.5f * dx * len;
    *y1 = cy + 0.5f * dy * len;
    *lx = cx;
    *ly = at.y0 + asc;
    return true;
}

static void draw_wind(Ctx *c) {
    float x0, y0, x1, y1, lx, ly;
    if (!wind_arrow(c, &x0, &y0, &x1, &y1, &lx, &ly)) {
        return;
    }
    Batch *b = c->b;
    float ui = c->ui;
    float dx = x1 - x0, dy = y1 - y0, len = hypotf(dx, dy);
    dx /= len;
    dy /= len;
    float head = fminf(14.0f * ui, len);
    float hx = x1 - dx * head * 0.8f, hy = y1 - dy * head * 0.8f;
    // a dark outline under the shaft and head, then the arrow
    if (len > head) {
        batch_capsule(b, x0, y0, hx, hy, 4.0f * ui, rgba(0.05f, 0.07f, 0.10f, 0.45f));
    }
    batch_triangle(b, x1 + dx * 2.0f * ui, y1 + dy * 2.0f * ui, dx, dy, head + 3.0f * ui, 9.0f * ui,
                   rgba(0.05f, 0.07f, 0.10f, 0.45f));
    if (len > head) {
        batch_capsule(b, x0, y0, hx, hy, 2.6f * ui, WIND);
    }
    batch_triangle(b, x1, y1, dx, dy, head, 7.0f * ui, WIND);
    // the speed, mean + gusts + turbulence
    char v[32], txt[48];
    fmt_num(v, sizeof v, hypot(c->f->world.wind[0], c->f->world.wind[1]), 1);
    snprintf(txt, sizeof txt, "wind %s m/s", v);
    batch_text(b, c->font, lx, ly, 14.0f * c->tu, txt, ALIGN_CENTER, WHITE, halo_w(c), HALO);
}

// --- the enclosure (render --reach) ----------------------------------------------------------

// paints the rectangles of a union: the inside faint, the rim brighter
typedef struct {
    Batch *b;
    Rgba inside, rim;
} CoverPaint;

static void cover_paint(void *user, bool edge, int x0, int y0, int x1, int y1) {
    const CoverPaint *cp = user;
    Rgba col = edge ? cp->rim : cp->inside;
    batch_rect(cp->b, (float)x0, (float)y0, (float)x1, (float)y1, col, col);
}

// a box [m] on screen [px], as floats, never less than a pixel across
static void reach_px(const Camera *cam, const ReachBox *r, float *x0, float *y0, float *x1,
                     float *y1) {
    const float lim = 1e6f; // far off the frame: kept as ints can hold it
    camera_project(cam, r->x0, r->z1, x0, y0);
    camera_project(cam, r->x1, r->z0, x1, y1);
    *x0 = fminf(fmaxf(*x0, -lim), lim);
    *x1 = fminf(fmaxf(*x1, -lim), lim);
    *y0 = fminf(fmaxf(*y0, -lim), lim);
    *y1 = fminf(fmaxf(*y1, -lim), lim);
    float cx = 0.5f * (*x0 + *x1), cy = 0.5f * (*y0 + *y1);
    if (*x1 - *x0 < 1.0f) {
        *x0 = cx - 0.5f;
        *x1 = cx + 0.5f;
    }
    if (*y1 - *y0 < 1.0f) {
        *y0 = cy - 0.5f;
        *y1 = cy + 0.5f;
    }
}

// the swept enclosure up to the frame's time, faint, the union of the boxes of every row
// begun by then (each grown out to whole pixels, so nothing of it is left out); then the
// current row's boxes, filled a little more and outlined. Drawn under the flight.
static int draw_reach(Ctx *c) {
    const ReachSet *set = c->desc->reach;
    if (set == NULL) {
        return 0;
    }
    size_t n = reach_count(set, c->f->t);
    int rim = (int)fmaxf(1.0f, roundf(1.5f * c->ui));
    CoverBox *boxes = malloc((n + 1) * sizeof *boxes);
    if (boxes == NULL) {
        return -1;
    }
    int rc = 0;
    for (int k = 1; k >= 0 && rc == 0; k--) {
        // the payload's first, the drone's over it
        Rgba col = k == 0 ? REACH_Q : REACH_P;
        for (size_t i = 0; i < n; i++) {
            float x0, y0, x1, y1;
            reach_px(&c->cam, k == 0 ? &set->rows[i].q : &set->rows[i].p, &x0, &y0, &x1, &y1);
            boxes[i] = (CoverBox){(int)floorf(x0), (int)floorf(y0), (int)ceilf(x1), (int)ceilf(y1)};
        }
        CoverPaint cp = {c->b, rgba_alpha(col, 0.24f), rgba_alpha(col, 0.75f)};
        rc = cover_union(boxes, n, c->cam.w, c->cam.h, rim, cover_paint, &cp);
    }
    free(boxes);
    const ReachRow *r = reach_at(set, c->f->t);
    for (int k = 1; k >= 0 && r != NULL; k--) {
        Rgba col = k == 0 ? REACH_Q : REACH_P;
        float x0, y0, x1, y1;
        reach_px(&c->cam, k == 0 ? &r->q : &r->p, &x0, &y0, &x1, &y1);
        float hx = 0.5f * (x1 - x0), hy = 0.5f * (y1 - y0), lw = 1.1f * c->ui;
        batch_box(c->b, x0 + hx, y0 + hy, hx, hy, 1, 0, 0.0f, rgba_alpha(col, 0.22f));
        const float xs[5] = {x0, x1, x1, x0, x0}, ys[5] = {y0, y0, y1, y1, y0};
        for (int pass = 0; pass < 2; pass++) {
            for (int e = 0; e < 4; e++) {
                batch_capsule(c->b, xs[e], ys[e], xs[e + 1], ys[e + 1], pass ? lw : 2.0f * lw,
                              pass ? col : rgba(0.05f, 0.07f, 0.10f, 0.35f));
            }
        }
    }
    return rc;
}

// --- labels: placed clear of the drone, the package, the rope and each other --------------

// place text near the anchor (gx, gy clear of it) and draw it; the box joins what the next
// labels avoid
static void place_label(Ctx *c, float ax, float ay, float gx, float gy, float px,
                        const char *text) {
    float w = font_text_width(c->font, text, px), h, asc;
    label_metrics(c->font, px, &h, &asc);
    LabelBox frame = {2.0f, 2.0f, (float)c->cam.w - 2.0f, (float)c->cam.h - 2.0f};
    LabelBox at;
    label_place(ax, ay, w, h, gx, gy, c->avoid, c->navoid, &frame, &at);
    batch_text(c->b, c->font, at.x0, at.y0 + asc, px, text, ALIGN_LEFT, WHITE, halo_w(c), HALO);
    avoid_box(c, at.x0 - 2.0f * c->ui, at.y0, at.x1 + 2.0f * c->ui, at.y1);
}

static void draw_labels(Ctx *c) {
    const SceneFrame *f = c->f;
    const Camera *cam = &c->cam;
    float ui = c->ui;
    // the drone with its thrust arrows, the package, the rope, the wind arrow, the panels
    float qx, qy, px, py;
    camera_project(cam, f->s.s[ST_XQ], f->s.s[ST_ZQ], &qx, &qy);
    camera_project(cam, f->pay[0], f->pay[1], &px, &py);
    float dk = (float)c->desc->params.d * drone_scale(c);
    avoid_box(c, qx - 1.8f * dk, qy - 2.4f * dk, qx + 1.8f * dk, qy + 1.0f * dk);
    float hs = fmaxf(0.075f * (float)cam->s, 10.0f * ui) + 6.0f * ui;
    avoid_box(c, px - hs, py - hs, px + hs, py + hs);
    if (f->released) {
        float kx, ky;
        camera_project(cam, f->package[0], f->package[1], &kx, &ky);
        avoid_box(c, kx - hs, ky - 2.0f * hs, kx + hs, ky + 2.0f * ui);
    }
    avoid_segment(c, qx, qy, px, py, 4.0f * ui);
    float x0, y0, x1, y1, lx, ly;
    if (wind_arrow(c, &x0, &y0, &x1, &y1, &lx, &ly)) {
        avoid_box(c, x0 - 9.0f * ui, y0 - 9.0f * ui, x1 + 9.0f * ui, y1 + 9.0f * ui);
        float tw = 0.5f * font_text_width(c->font, "wind 00.0 m/s", 14.0f * c->tu), h, asc;
        label_metrics(c->font, 14.0f * c->tu, &h, &asc);
        avoid_box(c, lx - tw, ly - asc, lx + tw, ly - asc + h);
    }
    if (c->hud_y1 > 0.0f) {
        avoid_box(c, 0.0f, 0.0f, c->hud_x1 + 4.0f * ui, c->hud_y1 + 4.0f * ui);
    }
    if (c->desc->plot && c->plot_fits) {
        avoid_box(c, c->plot_x0 - 4.0f * ui, 0.0f, (float)cam->w, c->plot_y1 + 4.0f * ui);
    }

    // the target pad, the reference ring, the rope-length bar (the markers' geometry)
    float tx, ty;
    camera_project(cam, c->desc->has_target ? c->desc->target_x : f->ref.x, c->desc->ground_z, &tx,
                   &ty);
    float hw = fmaxf(0.25f * (float)cam->s, 16.0f * ui);
    avoid_box(c, tx - hw - 2.0f * ui, ty - 24.0f * ui, tx + hw + 2.0f * ui, ty + 3.0f * ui);
    float rx, ry;
    camera_project(cam, f->ref.x, f->ref.z, &rx, &ry);
    float rr = 13.0f * ui;
    avoid_box(c, rx - rr - 6.0f * ui, ry - rr - 6.0f * ui, rx + rr + 6.0f * ui,
              ry + rr + 6.0f * ui);
    double phi = f->s.s[ST_PHI];
    float ux = (float)sin(phi), uy = (float)cos(phi);
    float bx = qx + ux * (float)(f->ref.l * cam->s), by = qy + uy * (float)(f->ref.l * cam->s);
    float bw = 10.0f * ui;
    avoid_segment(c, bx - uy * bw, by + ux * bw, bx + uy * bw, by - ux * bw, 3.0f * ui);

    float small = 14.0f * c->tu;
    place_label(c, tx, ty - 6.0f * ui, hw + 6.0f * ui, 2.0f * ui, small, "target");
    place_label(c, rx, ry, rr + 9.0f * ui, rr * 0.4f, small, "ref");
    place_label(c, bx, by, bw + 8.0f * ui, 2.0f * ui, 13.0f * c->tu, "l ref");
}

// --- HUD ---------------------------------------------------------------------------------------

// "t0 s  " and the event's longest wording that fits width px at size px
static void event_text(const Font *font, const Event *e, float width, float px, char *buf,
                       size_t n) {
    char t0[32], what[160];
    fmt_num(t0, sizeof t0, e->t0, 2);
    size_t budget = sizeof what - 1;
    do {
        size_t len = event_describe(e, what, sizeof what, budget);
        snprintf(buf, n, "%s s  %s", t0, what);
        budget = len > 1 ? len - 1 : 1;
    } while (font_text_width(font, buf, px) > width && budget > 1);
}

// HUD geometry [design px]: position, width, line spacing
#define HUD_X    16.0f
#define HUD_Y    16.0f
#define HUD_W    318.0f
#define HUD_LINE 25.0f
#define HUD_EV   20.0f
// the most of the frame's height the HUD may take
#define HUD_MAX_H 0.5f
// the enclosure's legend: a caption line and two rows
#define HUD_REACH_H (3.0f * HUD_LINE)

// the HUD's height [design px] with the rows of row, nev events (-1: no list) and, when
// hidden > 0, a line saying so
static float hud_height(const bool row[HR_COUNT], int nev, int hidden) {
    float lines = 0.0f;
    for (int i = 0; i < HR_COUNT; i++) {
        lines += row[i] && i != HR_REACH ? 1.0f : 0.0f;
    }
    float h = 14.0f + lines * HUD_LINE + (row[HR_REACH] ? HUD_REACH_H : 0.0f) + 10.0f + 8.0f;
    if (nev >= 0) {
        h += 38.0f + (float)(nev > 0 ? nev : 1) * HUD_EV;
    }
    if (hidden > 0) {
        h += nev >= 0 ? HUD_EV : 38.0f;
    }
    return h;
}

// the HUD panel's rows and extent, known before anything is drawn. Where the frame is too
// small, lines drop in this order: the event list, thrust, control, rope, swing, gust,
// wind, the enclosure's legend, tension; time always stays.
static void hud_layout(Ctx *c) {
    float tu = c->tu;
    const SceneDesc *d = c->desc;
    for (int i = 0; i < HR_COUNT; i++) {
        c->row[i] = true;
    }
    c->row[HR_CONTROL] = d->model_sha256[0] != '\0' || c->f->shield.on;
    c->row[HR_WIND] = d->windy;
    c->row[HR_GUST] = d->gusts;
    c->row[HR_REACH] = d->reach != NULL;
    c->hud_nev = c->f->nev + c->f->nnotes; // the session's commands are lines of the list
    c->hud_hidden = 0;
    c->hud_fits = (HUD_X + HUD_W) * tu <= (float)d->width;
    float budget = HUD_MAX_H * (float)d->height / tu - HUD_Y;
    static const HudRow drop[] = {HR_THRUST, HR_CONTROL, HR_ROPE,  HR_SWING,
                                  HR_GUST,   HR_WIND,    HR_REACH, HR_TENSION};
    int k = 0;
    while (hud_height(c->row, c->hud_nev, c->hud_hidden) > budget) {
        if (c->hud_nev >= 0) {
            c->hud_hidden += 1 + (c->hud_nev > 0 ? c->hud_nev : 1);
            c->hud_nev = -1;
        } else if (k < (int)(sizeof drop / sizeof drop[0])) {
            if (c->row[drop[k]]) {
                c->row[drop[k]] = false;
                c->hud_hidden++;
            }
            k++;
        } else {
            c->hud_fits = false;
            break;
        }
    }
    c->hud_x1 = (HUD_X + HUD_W) * tu;
    c->hud_y1 = c->hud_fits ? (HUD_Y + hud_height(c->row, c->hud_nev, c->hud_hidden)) * tu : 0.0f;
}

// one HUD row: label, value right-aligned, unit; returns the x where the unit starts
static float hud_row(Ctx *c, float by, const char *label, const char *value, Rgba vc,
                     const char *unit) {
    float tu = c->tu, px = 18.0f * tu;
    float lx = (HUD_X + 14.0f) * tu, vx = (HUD_X + 190.0f) * tu, ux = vx + 6.0f * tu;
    batch_text(c->b, c->font, lx, by, px, label, ALIGN_LEFT, LABEL, 0, HALO);
    batch_text(c->b, c->font, vx, by, px, value, ALIGN_RIGHT, vc, 0, HALO);
    batch_text(c->b, c->font, ux, by, px, unit, ALIGN_LEFT, LABEL, 0, HALO);
    return ux;
}

// a note at the right end of a HUD row whose unit ends at x0 [px]; left out (false) when
// it would run into the unit
static bool hud_note(Ctx *c, float by, float x0, const char *note) {
    float tu = c->tu, small = 14.5f * tu, right = (HUD_X + HUD_W - 14.0f) * tu;
    if (right - font_text_width(c->font, note, small) < x0 + 8.0f * tu) {
        return false;
    }
    batch_text(c->b, c->font, right, by, small, note, ALIGN_RIGHT, LABEL, 0, HALO);
    return true;
}

// a width [m] and a height [m] as "0.12 x 0.03 m", in millimetres when both are small
static void fmt_extent(char *buf, size_t n, double w, double h) {
    double big = fmax(w, h);
    char a[32], b[32];
    if (big < 0.1) {
        fmt_num(a, sizeof a, w * 1e3, 1);
        fmt_num(b, sizeof b, h * 1e3, 1);
        snprintf(buf, n, "%s x %s mm", a, b);
        return;
    }
    int dec = big < 10.0 ? 2 : 1;
    fmt_num(a, sizeof a, w, dec);
    fmt_num(b, sizeof b, h, dec);
    snprintf(buf, n, "%s x %s m", a, b);
}

// the enclosure's legend from the baseline by: a caption, then the drone's and the payload's
// box at the frame's time (width x height) beside a swatch of the colour they are drawn in
static void hud_reach(Ctx *c, float by) {
    Batch *b = c->b;
    const Font *font = c->font;
    const ReachSet *set = c->desc->reach;
    float tu = c->tu, small = 14.5f * tu, lx = (HUD_X + 14.0f) * tu;
    const ReachRow *r = reach_at(set, c->f->t);
    char cap[96], t[32];
    if (r != NULL) {
        snprintf(cap, sizeof cap, "enclosure of every flight, now");
    } else if (c->f->t < set->rows[0].t0) {
        fmt_num(t, sizeof t, set->rows[0].t0, 2);
        snprintf(cap, sizeof cap, "enclosure from %s s", t);
    } else {
        fmt_num(t, sizeof t, set->rows[set->n - 1].t1, 2);
        snprintf(cap, sizeof cap, "enclosure ended at %s s", t);
    }
    batch_text(b, font, lx, by, small, cap, ALIGN_LEFT, LABEL, 0, HALO);
    for (int k = 0; k < 2; k++) {
        float y = by + (float)(k + 1) * HUD_LINE * tu;
        Rgba col = k == 0 ? REACH_Q : REACH_P;
        // the swatch: the fill and the rim of the hull
        float sx = lx + 6.0f * tu, sy = y - 6.5f * tu, sh = 6.0f * tu;
        batch_box(b, sx, sy, sh + 1.2f * tu, sh + 1.2f * tu, 1, 0, 1.5f * tu, col);
        batch_box(b, sx, sy, sh - 0.8f * tu, sh - 0.8f * tu, 1, 0, 1.0f * tu,
                  rgba_mix(rgba(0.05f, 0.07f, 0.11f, 1), col, 0.45f));
        batch_text(b, font, lx + 20.0f * tu, y, 18.0f * tu, k == 0 ? "drone" : "package",
                   ALIGN_LEFT, LABEL, 0, HALO);
        char v[96] = "-";
        if (r != NULL) {
            const ReachBox *bx = k == 0 ? &r->q : &r->p;
            fmt_extent(v, sizeof v, bx->x1 - bx->x0, bx->z1 - bx->z0);
        }
        batch_text(b, font, lx + 110.0f * tu, y, 18.0f * tu, v, ALIGN_LEFT,
                   r != NULL ? WHITE : rgba(1, 1, 1, 0.6f), 0, HALO);
    }
}

static void draw_hud(Ctx *c) {
    Batch *b = c->b;
    const SceneFrame *f = c->f;
    const Font *font = c->font;
    float tu = c->tu;
    if (!c->hud_fits) {
        // say so rather than draw it illegibly small
        batch_text(b, font, 8.0f * tu, 8.0f * tu + 11.0f * tu, 14.5f * tu,
                   "HUD hidden: frame too small", ALIGN_LEFT, WHITE, halo_w(c), HALO);
        return;
    }
    float x = HUD_X * tu, y = HUD_Y * tu, w = HUD_W * tu, h = c->hud_y1 - y;
    float line = HUD_LINE * tu, small = 14.5f * tu;
    batch_panel(b, x, y, x + w, y + h, 10.0f * tu, rgba(0.05f, 0.07f, 0.11f, 0.72f));

    float lx = x + 14.0f * tu;
    float by = y + 14.0f * tu + 18.0f * tu;
    char v[80];
    // time, tension, swing, rope, thrust: label, value right-aligned, unit
    fmt_num(v, sizeof v, f->t, 2);
    hud_row(c, by, "time", v, WHITE, "s");
    by += line;

    if (c->row[HR_TENSION]) {
        Rgba rc = rope_color(f->q, c->desc->tension_max);
        fmt_num(v, sizeof v, f->q, 2);
        float ux = hud_row(c, by, "tension", v, WHITE, "N");
        const char *state = f->q <= 0.0 ? "slack" : f->q >= c->desc->tension_max ? "overload" : "";
        batch_circle(b, ux + 24.0f * tu, by - 6.0f * tu, 5.5f * tu, rc);
        if (state[0]) {
            batch_text(b, font, ux + 36.0f * tu, by, small, state, ALIGN_LEFT, rc, 0, HALO);
        }
        by += line;
    }

    if (c->row[HR_SWING]) {
        fmt_num(v, sizeof v, f->s.s[ST_PHI] * 180.0 / QT_PI, 1);
        hud_row(c, by, "swing", v, WHITE, "\xC2\xB0");
        by += line;
    }

    if (c->row[HR_ROPE]) {
        fmt_num(v, sizeof v, f->s.s[ST_L], 2);
        float ux = hud_row(c, by, "rope", v, WHITE, "m");
        fmt_num(v, sizeof v, f->ref.l, 2);
        char refl[96];
        snprintf(refl, sizeof refl, "ref %s", v);
        batch_text(b, font, ux + 22.0f * tu, by, small, refl, ALIGN_LEFT, LABEL, 0, HALO);
        by += line;
    }

    if (c->row[HR_THRUST]) {
        char t12[32], t34[32];
        fmt_num(t12, sizeof t12, f->u.u[IN_T1] + f->u.u[IN_T2], 1);
        fmt_num(t34, sizeof t34, f->u.u[IN_T3] + f->u.u[IN_T4], 1);
        snprintf(v, sizeof v, "%s | %s", t12, t34);
        float ux = hud_row(c, by, "thrust", v, THRUST, "N");
        batch_text(b, font, ux + 22.0f * tu, by, small, "(1+2 | 3+4)", ALIGN_LEFT, LABEL, 0, HALO);
        by += line;
    }
    if (c->row[HR_CONTROL]) {
        // who flies, and which network file: the start of its SHA-256
        // with the shield watching, who flies: "NN", or "NN>PID" while the fallback does
        char sha[32] = "";
        if (c->desc->model_sha256[0] != '\0') {
            snprintf(sha, sizeof sha, "sha %.8s", c->desc->model_sha256);
        }
        const char *who = f->shield.on ? f->shield.who : (f->ctrl.name ? f->ctrl.name : "");
        float ux = hud_row(c, by, "control", who, f->shield.shielded ? ROPE_OVER : WHITE, "");
        batch_text(b, font, ux, by, small, sha, ALIGN_LEFT, LABEL, 0, HALO);
        by += line;
    }
    if (c->row[HR_WIND]) {
        // the wind at the drone: its speed, then its components
        const double *wv = f->world.wind;
        fmt_num(v, sizeof v, hypot(wv[0], wv[1]), 1);
        float ux = hud_row(c, by, "wind", v, WIND, "m/s");
        char wx[32], wz[32], comp[80];
        fmt_num(wx, sizeof wx, wv[0], 1);
        fmt_num(wz, sizeof wz, wv[1], 1);
        snprintf(comp, sizeof comp, "x %s z %s", wx, wz);
        if (!hud_note(c, by, ux + font_text_width(font, "m/s", 18.0f * tu), comp)) {
            snprintf(comp, sizeof comp, "%s, %s", wx, wz); // the short form
            hud_note(c, by, ux + font_text_width(font, "m/s", 18.0f * tu), comp);
        }
        by += line;
    }
    if (c->row[HR_GUST]) {
        // the scripted gust in force: which, its peak, the time it has left; else the next
        const SnapWorld *wd = &f->world;
        char note[96], left[32];
        if (wd->gust >= 0) {
            fmt_num(v, sizeof v, hypot(wd->gust_peak[0], wd->gust_peak[1]), 1);
            fmt_num(left, sizeof left, wd->gust_left, 1);
            snprintf(note, sizeof note, "%s s left", left);
            char name[32];
            snprintf(name, sizeof name, "gust %d/%d peak", wd->gust + 1, wd->ngusts);
            float ux = hud_row(c, by, name, v, WIND, "m/s");
            hud_note(c, by, ux + font_text_width(font, "m/s", 18.0f * tu), note);
        } else {
            if (wd->gust_next >= 0.0) {
                fmt_num(left, sizeof left, wd->gust_next, 1);
                snprintf(note, sizeof note, "next at %s s", left);
            } else {
                snprintf(note, sizeof note, "none left");
            }
            hud_row(c, by, "gust", "-", rgba(1, 1, 1, 0.6f), "");
            hud_note(c, by, (HUD_X + 190.0f) * tu, note);
        }
        by += line;
    }
    if (c->row[HR_REACH]) {
        hud_reach(c, by);
        by += HUD_REACH_H * tu;
    }
    by += 10.0f * tu;

    // the latest events
    if (c->hud_nev >= 0) {
        batch_capsule(b, lx, by, x + w - 14.0f * tu, by, 0.5f * tu, rgba(1, 1, 1, 0.25f));
        by += 20.0f * tu;
        char head[48];
        snprintf(head, sizeof head, "events (%lu)", f->nevents);
        batch_text(b, font, lx, by, small, head, ALIGN_LEFT, LABEL, 0, HALO);
        by += 20.0f * tu;
        if (c->hud_nev == 0) {
            batch_text(b, font, lx, by, small, "none", ALIGN_LEFT, rgba(1, 1, 1, 0.6f), 0, HALO);
        }
        for (int i = 0; i < c->hud_nev && i < f->nnotes; i++) {
            // a replayed command, cut to the width
            char line_txt[208];
            snprintf(line_txt, sizeof line_txt, "%s", f->notes[i]);
            size_t len = strlen(line_txt);
            while (len > 4 && font_text_width(font, line_txt, small) > x + w - 14.0f * tu - lx) {
                memcpy(line_txt + len - 4, "...", 4);
                len--;
            }
            batch_text(b, font, lx, by, small, line_txt, ALIGN_LEFT, rgba(0.55f, 0.85f, 1.0f, 1), 0,
                       HALO);
            by += 20.0f * tu;
        }
        for (int i = 0; i < c->hud_nev - f->nnotes; i++) {
            char line_txt[208];
            event_text(font, &f->ev[i], x + w - 14.0f * tu - lx, small, line_txt, sizeof line_txt);
            Severity sev = event_info[f->ev[i].kind].severity;
            Rgba col = sev != SEV_INFO ? rgba(1.0f, 0.45f, 0.40f, 1)
                       : f->ev[i].open ? rgba(1.0f, 0.80f, 0.45f, 1)
                                       : rgba(1, 1, 1, 0.85f);
            batch_text(b, font, lx, by, small, line_txt, ALIGN_LEFT, col, 0, HALO);
            by += 20.0f * tu;
        }
    }
    if (c->hud_hidden > 0) {
        // said plainly: the frame has no room for everything
        char note[64];
        snprintf(note, sizeof note, "%d line%s hidden: frame too small", c->hud_hidden,
                 c->hud_hidden == 1 ? "" : "s");
        by += c->hud_nev >= 0 ? 0.0f : 20.0f * tu;
        batch_text(b, font, lx, by, small, note, ALIGN_LEFT, rgba(1.0f, 0.80f, 0.45f, 1), 0, HALO);
    }
}

// --- strip plot
// -----------------------------------------------------------------------------------

// a round number at or above v: 1, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten
static double nice_ceil(double v) {
    if (!(v > 0.0)) {
        return 1.0;
    }
    double e = pow(10.0, floor(log10(v)));
    static const double m[] = {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0};
    for (int k = 0; k < 10; k++) {
        if (m[k] * e >= v * (1.0 - 1e-9)) {
            return m[k] * e;
        }
    }
    return 10.0 * e;
}

typedef struct {
    float x0, y0, x1, y1; // strip rectangle [px]
    double lo, hi;        // value range
} Strip;

static float strip_y(const Strip *s, double v) {
    double f = (v - s->lo) / (s->hi - s->lo);
    f = fmin(fmax(f, 0.0), 1.0);
    return s->y1 - (float)f * (s->y1 - s->y0);
}

static void draw_strip(Ctx *c, const Strip *s, int which, const char *title, Rgba col) {
    Batch *b = c->b;
    const SceneFrame *f = c->f;
    float ui = c->tu;
    float small = 13.0f * ui;
    batch_panel(b, s->x0, s->y0, s->x1, s->y1, 3.0f * ui, rgba(1, 1, 1, 0.06f));
    char txt[32];
    fmt_tick(txt, sizeof txt, s->hi, s->hi - s->lo >= 5.0 ? 1.0 : 0.1);
    batch_text(b, c->font, s->x0 - 6.0f * ui, s->y0 + 9.0f * ui, small, txt, ALIGN_RIGHT, LABEL, 0,
               HALO);
    fmt_tick(txt, sizeof txt, s->lo, s->hi - s->lo >= 5.0 ? 1.0 : 0.1);
    batch_text(b, c->font, s->x0 - 6.0f * ui, s->y1, small, txt, ALIGN_RIGHT, LABEL, 0, HALO);
    batch_text(b, c->font, s->x0 + 6.0f * ui, s->y0 + 15.0f * ui, small, title, ALIGN_LEFT,
               rgba(1, 1, 1, 0.75f), 0, HALO);

    // zero line, and the overload limit on the tension strip
    if (s->lo < 0.0 && s->hi > 0.0) {
        float zy = strip_y(s, 0.0);
        batch_capsule(b, s->x0, zy, s->x1, zy, 0.5f * ui, rgba(1, 1, 1, 0.3f));
    }
    if (which == 0) {
        float my = strip_y(s, c->desc->tension_max);
        batch_dashed(b, s->x0, my, s->x1, my, 0.8f * ui, 5.0f * ui, 4.0f * ui,
                     rgba_alpha(ROPE_OVER, 0.9f));
        // named in the title row: a dash of the line, then the value
        char lim[48], txt2[64];
        snprintf(lim, sizeof lim, "%g", c->desc->tension_max);
        snprintf(txt2, sizeof txt2, "limit %s N", lim);
        float lx = s->x0 + 16.0f * ui + font_text_width(c->font, title, small);
        batch_dashed(b, lx, s->y0 + 10.0f * ui, lx + 14.0f * ui, s->y0 + 10.0f * ui, 0.8f * ui,
                     5.0f * ui, 4.0f * ui, rgba_alpha(ROPE_OVER, 0.9f));
        batch_text(b, c->font, lx + 19.0f * ui, s->y0 + 15.0f * ui, small, txt2, ALIGN_LEFT,
                   rgba(1.0f, 0.55f, 0.5f, 1), 0, HALO);
    }

    // the curve over the window, newest at the right edge
    float xy[2 * SCENE_HIST_MAX];
    Rgba cols[SCENE_HIST_MAX];
    int n = 0;
    double t0 = f->t - SCENE_PLOT_WINDOW;
    for (int i = 0; i < f->nhist; i++) {
        const HistSample *h = &f->hist[i];
        if (h->t < t0) {
            continue;
        }
        double v = which == 0 ? h->q : which == 1 ? h->phi * 180.0 / QT_PI : hypot(h->wx, h->wz);
        xy[2 * n] = s->x0 + (float)((h->t - t0) / SCENE_PLOT_WINDOW) * (s->x1 - s->x0);
        xy[2 * n + 1] = strip_y(s, v);
        cols[n] = col;
        n++;
    }
    batch_polyline(b, xy, cols, n, 1.1f * ui);
    double now = which == 0   ? f->q
                 : which == 1 ? f->s.s[ST_PHI] * 180.0 / QT_PI
                              : hypot(f->world.wind[0], f->world.wind[1]);
    batch_circle(b, s->x1, strip_y(s, now), 2.8f * ui, col);
}

// where the plot goes, and whether it has room beside the HUD
static void plot_layout(Ctx *c) {
    float tu = c->tu;
    double w, h;
    plot_size(c->desc, &w, &h);
    c->plot_x0 = (float)c->cam.w - 16.0f * tu - (float)w * tu;
    c->plot_y1 = (16.0f + (float)h) * tu;
    float left = c->hud_y1 > 0.0f ? c->hud_x1 + 8.0f * tu : 0.0f;
    c->plot_fits = c->plot_x0 >= left;
}

static void draw_plot(Ctx *c) {
    const SceneFrame *f = c->f;
    float ui = c->tu;
    if (!c->plot_fits) {
        // said plainly rather than drawn over the HUD
        batch_text(c->b, c->font, (float)c->cam.w - 8.0f * ui, 8.0f * ui + 11.0f * ui, 14.5f * ui,
                   "plot hidden: frame too narrow", ALIGN_RIGHT, WHITE, halo_w(c), HALO);
        return;
    }
    double pw, ph;
    plot_size(c->desc, &pw, &ph);
    float w = (float)pw * ui, h = (float)ph * ui;
    float x = c->plot_x0, y = 16.0f * ui;
    batch_panel(c->b, x, y, x + w, y + h, 10.0f * ui, rgba(0.05f, 0.07f, 0.11f, 0.72f));

    // value ranges from the window: tension up to past the overload line, swing symmetric,
    // wind speed from 0
    double qmin = 0.0, qmax = c->desc->tension_max * 1.15, amax = 0.0, wmax = 0.0;
    double t0 = f->t - SCENE_PLOT_WINDOW;
    for (int i = 0; i < f->nhist; i++) {
        if (f->hist[i].t < t0) {
            continue;
        }
        qmin = fmin(qmin, f->hist[i].q);
        qmax = fmax(qmax, f->hist[i].q);
        amax = fmax(amax, fabs(f->hist[i].phi) * 180.0 / QT_PI);
        wmax = fmax(wmax, hypot(f->hist[i].wx, f->hist[i].wz));
    }
    double a = nice_ceil(fmax(amax * 1.1, 5.0));
    double qlo = qmin < 0.0 ? -nice_ceil(-qmin) : 0.0, qhi = nice_ceil(qmax);
    if (c->desc->plot_wind) {
        // three strips of 52 design px
        Strip sq = {x + 48.0f * ui, y + 14.0f * ui, x + w - 14.0f * ui, y + 66.0f * ui, qlo, qhi};
        Strip sp = {sq.x0, y + 84.0f * ui, sq.x1, y + 136.0f * ui, -a, a};
        Strip sw = {
            sq.x0, y + 154.0f * ui, sq.x1, y + 206.0f * ui, 0.0, nice_ceil(fmax(wmax * 1.1, 2.0))};
        draw_strip(c, &sq, 0, "tension [N]", PLOT_Q);
        draw_strip(c, &sp, 1, "swing [\xC2\xB0]", PLOT_PHI);
        draw_strip(c, &sw, 2, "wind [m/s]", WIND);
    } else {
        Strip sq = {x + 48.0f * ui, y + 14.0f * ui, x + w - 14.0f * ui, y + 94.0f * ui, qlo, qhi};
        Strip sp = {sq.x0, y + 112.0f * ui, sq.x1, y + 192.0f * ui, -a, a};
        draw_strip(c, &sq, 0, "tension [N]", PLOT_Q);
        draw_strip(c, &sp, 1, "swing [\xC2\xB0]", PLOT_PHI);
    }
    float small = 12.5f * ui;
    char lbl[32];
    snprintf(lbl, sizeof lbl, "-%g s", SCENE_PLOT_WINDOW);
    float sx0 = x + 48.0f * ui, sx1 = x + w - 14.0f * ui;
    batch_text(c->b, c->font, sx0, y + h - 12.0f * ui, small, lbl, ALIGN_LEFT, LABEL, 0, HALO);
    batch_text(c->b, c->font, sx1, y + h - 12.0f * ui, small, "now", ALIGN_RIGHT, LABEL, 0, HALO);
}

// --- the frame ----------------------------------------------------------------------------------

static bool frame_finite(const SceneFrame *f) {
    double sum = f->t + f->q + f->ref.x + f->ref.z + f->ref.l;
    for (int i = 0; i < ST_COUNT; i++) {
        sum += f->s.s[i];
    }
    for (int i = 0; i < IN_COUNT; i++) {
        sum += f->u.u[i];
    }
    for (int i = 0; i < f->nhist; i++) {
        sum += f->hist[i].t + f->hist[i].xp + f->hist[i].zp + f->hist[i].q + f->hist[i].phi;
    }
    return isfinite(sum);
}

int scene_build(const SceneDesc *desc, const Font *font, const SceneFrame *f, Batch *sky, Batch *bg,
                Batch *out, char *err, size_t errsz) {
    batch_clear(sky);
    batch_clear(bg);
    batch_clear(out);
    if (!frame_finite(f)) {
        char st[400];
        sim_format_state(&f->s, st, sizeof st);
        snprintf(err, errsz, "frame at t=%.6g s holds a value that is not finite; state: %s", f->t,
                 st);
        return -1;
    }
    Ctx c = {.desc = desc, .font = font, .f = f, .b = bg, .ui = (float)desc->height / 720.0f};
    c.tu = fmaxf(c.ui, TEXT_MIN_UI);
    c.cam = scene_camera(desc, f);
    // the HUD and the plot are laid out first so the tick labels can keep clear of them
    if (desc->hud) {
        hud_layout(&c);
    }
    if (desc->plot) {
        plot_layout(&c);
    }
    // layer by layer, each one's text above its shapes: the sky, fixed in the frame; what
    // changes only with the camera and the references; then what moves
    batch_rect(sky, 0, 0, (float)desc->width, (float)desc->height, SKY_TOP, SKY_LOW);
    draw_background(&c);
    batch_layer(bg);
    draw_markers(&c);
    batch_layer(bg);
    c.b = out;
    draw_streaks(&c);
    bool reach_oom = draw_reach(&c) != 0;
    draw_shadows(&c);
    draw_trail(&c);
    draw_rope_payload(&c);
    batch_layer(out);
    draw_drone(&c);
    draw_wind(&c);
    draw_labels(&c);
    batch_layer(out);
    if (desc->hud) {
        draw_hud(&c);
        batch_layer(out);
    }
    if (desc->plot) {
        draw_plot(&c);
        batch_layer(out);
    }
    if (out->oom || bg->oom || sky->oom || reach_oom) {
        snprintf(err, errsz, "out of memory building the frame");
        return -1;
    }
    return 0;
}
