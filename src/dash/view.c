#include "view.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/numfmt.h"
#include "core/status.h"
#include "fmt.h"

#define DEG       (180.0 / QT_PI)
#define PLOT_SPAN 10.0 // seconds of history in the plots
#define GUTTER    7    // columns left of each plot for its name and range

// the characters of one look: Unicode or plain ASCII
typedef struct {
    const char *vline, *hline, *full, *empty, *slack, *mark, *ell;
    const char *eighths[8]; // "" then partial blocks 1/8 .. 7/8
    const char *box[6];     // corners tl tr bl br, horizontal, vertical
} Glyphs;

static const Glyphs uni = {
    .vline = "│",
    .hline = "─",
    .full = "█",
    .empty = "░",
    .slack = "░",
    .mark = "┃",
    .ell = "…",
    .eighths = {"", "▏", "▎", "▍", "▌", "▋", "▊", "▉"},
    .box = {"┌", "┐", "└", "┘", "─", "│"},
};

static const Glyphs ascii = {
    .vline = "|",
    .hline = "-",
    .full = "#",
    .empty = ".",
    .slack = " ",
    .mark = "|",
    .ell = "...",
    .eighths = {"", "", "", "", "", "", "", ""},
    .box = {"+", "+", "+", "+", "-", "|"},
};

static const Glyphs *glyphs(const View *v) {
    return v->unicode ? &uni : &ascii;
}

// text written left to right along one line, up to a limit
typedef struct {
    Grid *g;
    int x, y, end;
} Pen;

static bool pen_put(Pen *p, const char *s, Style st) {
    int w = utf8_width(s);
    if (p->x + w > p->end) {
        return false;
    }
    grid_text(p->g, p->x, p->y, s, st, -1);
    p->x += w;
    return true;
}

static double clampd(double v, double lo, double hi) {
    return v < lo ? lo : (v > hi ? hi : v);
}

// --- lifecycle ----------------------------------------------------------------------------

void view_init(View *v, bool unicode) {
    memset(v, 0, sizeof *v);
    v->unicode = unicode;
}

void view_fini(View *v) {
    for (int i = 0; i < LAYOUT_PLOTS; i++) {
        canvas_fini(&v->plot[i]);
    }
    canvas_fini(&v->side);
}

int view_layout(View *v, int cols, int rows) {
    v->lay = layout_compute_note(cols, rows, v->note);
    v->side_m = 0.0;
    if (v->lay.too_small) {
        return 0;
    }
    for (int i = 0; i < LAYOUT_PLOTS; i++) {
        Rect r = v->lay.plot[i];
        if (canvas_resize(&v->plot[i], r.w - GUTTER, r.h, v->unicode) != 0) {
            return -1;
        }
    }
    return canvas_resize(&v->side, v->lay.side.w, v->lay.side.h, v->unicode);
}

// --- header ---------------------------------------------------------------------------------

// one piece of the header: its text, style and rank (0 is kept longest)
typedef struct {
    char text[96];
    Style st;
    int rank;
} HeadField;

// the header's ranks, in the order the fields drop when the line is full: the config path
// first (it only takes the room left), then the program name, rtf, speed, the network hash,
// the scenario step, the controller, REC, the time; the run state and HOLD / MANUAL stay
enum {
    HR_KEEP,  // RUNNING / PAUSED / the stop reason, HOLD, MANUAL
    HR_TIME,  // t
    HR_REC,   // REC frames and drops
    HR_CTRL,  // the controller's name
    HR_SCN,   // scenario name and step
    HR_HASH,  // the network file's hash prefix
    HR_SPEED, // requested speed
    HR_RTF,   // measured real-time factor
    HR_NAME,  // "quadtether"
    HR_RANKS
};

static void head_add(HeadField *f, int *n, Style st, int rank, const char *text) {
    if (*n < 16) {
        snprintf(f[*n].text, sizeof f[*n].text, "%.*s", (int)sizeof f[*n].text - 1, text);
        f[*n].st = st;
        f[*n].rank = rank;
        (*n)++;
    }
}

static void draw_header(View *v, const Ui *ui, Grid *g) {
    Rect r = v->lay.header;
    const Snapshot *s = &ui->snap;
    grid_fill(g, r, " ", STY_BAR);
    HeadField f[16];
    int n = 0;
    char b[160], sp[24], rtf[24];
    head_add(f, &n, STY_BAR, HR_NAME, " quadtether  ");
    snprintf(b, sizeof b, "t %.3f s  ", s->t);
    head_add(f, &n, STY_BAR, HR_TIME, b);
    fmt_speed(sp, sizeof sp, ui->speed);
    fmt_rtf(rtf, sizeof rtf, s->rtf);
    snprintf(b, sizeof b, "speed %s  ", sp);
    head_add(f, &n, STY_BAR, HR_SPEED, b);
    snprintf(b, sizeof b, "rtf %s  ", rtf);
    head_add(f, &n, STY_BAR, HR_RTF, b);
    if (s->status != SIM_OK) {
        snprintf(b, sizeof b, " %s ", sim_status_info[s->status].display);
        head_add(f, &n, STY_ALERT, HR_KEEP, b);
    } else if (ui->paused) {
        head_add(f, &n, STY_WARN, HR_KEEP, " PAUSED ");
    } else {
        head_add(f, &n, STY_GOOD, HR_KEEP, " RUNNING ");
    }
    if (s->script_on) {
        head_add(f, &n, STY_BAR, HR_KEEP, " ");
        head_add(f, &n, STY_WARN, HR_KEEP, s->script_over ? " REPLAY END " : " REPLAY ");
    }
    snprintf(b, sizeof b, "  %s", s->ctrl.name ? s->ctrl.name : "");
    head_add(f, &n, STY_BAR, HR_CTRL, b);
    if (s->ctrl.net.present && ui->setup->model_sha256 != NULL) {
        // which file flies (or waits for n): the start of its hash
        snprintf(b, sizeof b, " (nn %.8s)", ui->setup->model_sha256);
        head_add(f, &n, STY_BAR, HR_HASH, b);
    }
    head_add(f, &n, STY_BAR, HR_CTRL, "  ");
    // with the shield watching: who flies, the primary or (after '>') the fallback
    if (s->shield.on) {
        snprintf(b, sizeof b, " %s ", s->shield.who);
        head_add(f, &n, s->shield.shielded ? STY_ALERT : STY_GOOD, HR_KEEP, b);
        head_add(f, &n, STY_BAR, HR_KEEP, "  ");
    }
    // who has the references: the scenario, a person, or the safety hold
    if (s->hold) {
        head_add(f, &n, STY_ALERT, HR_KEEP, " HOLD ");
        head_add(f, &n, STY_BAR, HR_KEEP, "  ");
    } else if (s->scn_steps > 0) {
        const char *name = ui->setup->scenario_name[0] ? ui->setup->scenario_name : "scenario";
        if (s->manual) {
            head_add(f, &n, STY_WARN, HR_KEEP, " MANUAL "); // 'a' gives the references back
            head_add(f, &n, STY_BAR, HR_KEEP, "  ");
        } else {
            int step = s->scn_step < s->scn_steps ? s->scn_step + 1 : s->scn_steps;
            snprintf(b, sizeof b, "%s %d/%d%s  ", name, step, s->scn_steps,
                     s->scn_step >= s->scn_steps ? " done" : "");
            head_add(f, &n, STY_BAR, HR_SCN, b);
        }
    }
    if (ui->recording) {
        snprintf(b, sizeof b, " REC %ld fr %ld drop ", ui->rec_frames, ui->rec_dropped);
        head_add(f, &n, STY_ALERT, HR_REC, b);
        head_add(f, &n, STY_BAR, HR_REC, "  ");
    }
    // the lowest ranks drop until the rest fits
    int width = 0;
    for (int i = 0; i < n; i++) {
        width += utf8_width(f[i].text);
    }
    int keep = HR_RANKS;
    while (width > r.w && keep > HR_TIME) {
        keep--;
        for (int i = 0; i < n; i++) {
            width -= f[i].rank == keep ? utf8_width(f[i].text) : 0;
        }
    }
    Pen p = {g, r.x, r.y, r.x + r.w};
    for (int i = 0; i < n; i++) {
        if (f[i].rank < keep) {
            pen_put(&p, f[i].text, f[i].st);
        }
    }
    // the config file at the right end, shortened from the left when needed
    int room = r.x + r.w - p.x - 1;
    if (room >= 8) {
        fmt_path_tail(b, sizeof b, ui->setup->config_path, room, v->unicode);
        grid_text_right(g, r.x + r.w - 1, r.y, b, STY_BAR);
    }
}

// --- states ---------------------------------------------------------------------------------

static void draw_state(View *v, const Ui *ui, Grid *g) {
    Rect r = v->lay.state;
    const Snapshot *s = &ui->snap;
    const char *deg = v->unicode ? "°" : "deg";
    const char *degs = v->unicode ? "°/s" : "deg/s";
    int x = r.x, y = r.y;
    grid_text(g, x, y, "STATE", STY_TITLE, -1);
    grid_text_right(g, x + 14, y, "actual", STY_TITLE);
    grid_text_right(g, x + 26, y, "ref", STY_TITLE);
    grid_text_right(g, x + 34, y, "error", STY_TITLE);
    grid_text_right(g, x + 42, y, "rate", STY_TITLE);

    struct {
        const char *name;
        int st, rate;
        double ref, scale;
        bool user; // a reference the keys move
        Loop loop;
    } rows[5] = {
        {"x_q", ST_XQ, ST_XQD, ui->ref.x, 1.0, true, LOOP_X},
        {"z_q", ST_ZQ, ST_ZQD, ui->ref.z, 1.0, true, LOOP_Z},
        {"theta", ST_TH, ST_THD, s->ctrl.pitch_ref, DEG, false, LOOP_THETA},
        {"phi", ST_PHI, ST_PHID, 0.0, DEG, false, LOOP_PHI},
        {"l", ST_L, ST_LD, ui->ref.l, 1.0, true, LOOP_L},
    };
    for (int i = 0; i < 5; i++) {
        char b[32];
        bool ang = rows[i].scale != 1.0;
        int dec = ang ? 2 : 3;
        double act = s->s.s[rows[i].st];
        double err = rows[i].ref - act;
        y = r.y + 1 + i;
        grid_text(g, x, y, rows[i].name, STY_BOLD, 6);
        fmt_fixed(b, sizeof b, act * rows[i].scale, 8, dec, true);
        grid_text(g, x + 6, y, b, STY_BOLD, 8);
        grid_text(g, x + 15, y, ang ? deg : "m", STY_DIM, 3);
        fmt_fixed(b, sizeof b, rows[i].ref * rows[i].scale, 8, dec, true);
        grid_text(g, x + 18, y, b, rows[i].user ? STY_REF : STY_DIM, 8);
        fmt_fixed(b, sizeof b, err * rows[i].scale, 8, dec, true);
        bool settled = fabs(err) <= sim_settle_band[rows[i].loop];
        grid_text(g, x + 26, y, b, settled ? STY_GOOD : STY_NORMAL, 8);
        fmt_fixed(b, sizeof b, s->s.s[rows[i].rate] * rows[i].scale, 8, ang ? 1 : 3, true);
        grid_text(g, x + 34, y, b, STY_NORMAL, 8);
        grid_text(g, x + 43, y, ang ? degs : "m/s", STY_DIM, 5);
    }
}

// --- tension and actuators --------------------------------------------------------------

// a horizontal bar of w cells filled to frac (0..1) in style st, partial cells in eighths
static void draw_bar(const Glyphs *gl, Grid *g, int x, int y, int w, double frac, Style st) {
    double cells = clampd(isfinite(frac) ? frac : 0.0, 0.0, 1.0) * w;
    int full = (int)floor(cells);
    int part = (int)floor((cells - full) * 8.0);
    for (int i = 0; i < w; i++) {
        if (i < full) {
            grid_text(g, x + i, y, gl->full, st, 1);
        } else if (i == full && part > 0 && gl->eighths[part][0]) {
            grid_text(g, x + i, y, gl->eighths[part], st, 1);
        } else {
            grid_text(g, x + i, y, gl->empty, STY_DIM, 1);
        }
    }
}

// the style and word of a tension zone
static Style tension_zone(double q, double qmax, const char **word) {
    if (!(q > 0.0)) {
        *word = "SLACK";
        return STY_BAD;
    }
    if (q > qmax) {
        *word = "OVERLOAD";
        return STY_BAD;
    }
    if (q > 0.8 * qmax) {
        *word = "high";
        return STY_WARN;
    }
    *word = "ok";
    return STY_GOOD;
}

static void draw_tension(View *v, const Ui *ui, Grid *g) {
    const Glyphs *gl = glyphs(v);
    Rect r = v->lay.tension;
    const Snapshot *s = &ui->snap;
    const Params *p = &ui->setup->params;
    double qmax = ui->setup->tension_max;
    double nominal = p->m_p * p->g;
    char b[64];

    // separator between the states and this panel
    for (int y = r.y; y < r.y + r.h; y++) {
        grid_text(g, r.x - 1, y, gl->vline, STY_DIM, 1);
    }

    // value and zone
    const char *word;
    Style zs = tension_zone(s->q, qmax, &word);
    Pen pen = {g, r.x, r.y, r.x + r.w};
    pen_put(&pen, "TENSION ", STY_TITLE);
    fmt_fixed(b, sizeof b, s->q, 7, 2, false);
    pen_put(&pen, "Q", STY_NORMAL);
    pen_put(&pen, b, STY_BOLD);
    const SnapWorld *wd = &s->world;
    pen_put(&pen, wd->windy ? " N " : " N  ", STY_DIM);
    pen_put(&pen, word, zs);
    // the right end: the wind at the drone when there is any (the cause of a swing), then
    // the limit, as much as fits: the wind in full, short, or as a bare figure
    int room = r.x + r.w - pen.x;
    char lim[32];
    snprintf(lim, sizeof lim, "max %g", qmax);
    if (wd->windy) {
        char ws[24], wind[3][48];
        fmt_fixed(ws, sizeof ws, hypot(wd->wind[0], wd->wind[1]), 4, 1, false);
        const char *wsp = ws + strspn(ws, " ");
        snprintf(wind[0], sizeof wind[0], "wind %s m/s  %s", wsp, lim);
        snprintf(wind[1], sizeof wind[1], "wind %s m/s", wsp);
        snprintf(wind[2], sizeof wind[2], "wind %s", wsp);
        for (int k = 0; k < 3; k++) {
            if (1 + utf8_width(wind[k]) <= room) {
                int x = r.x + r.w - utf8_width(wind[k]);
                grid_text(g, x, r.y, "wind", STY_NORMAL, 4);
                grid_text(g, x + 5, r.y, wind[k] + 5, STY_BOLD, -1);
                if (k == 0) {
                    grid_text_right(g, r.x + r.w, r.y, lim, STY_DIM);
                }
                break;
            }
        }
    } else if (2 + utf8_width(lim) <= room) {
        grid_text_right(g, r.x + r.w, r.y, lim, STY_DIM);
    }

    // the gauge: slack left of 0, the nominal m_p g and the overload limit marked
    int w = r.w;
    double top = fmax(qmax, nominal);
    double lo = -0.15 * top, hi = 1.15 * top;
    double per = (hi - lo) / w;
    int c0 = (int)floor((0.0 - lo) / per);
    int cn = (int)floor((nominal - lo) / per);
    int cm = (int)floor((qmax - lo) / per);
    int y = r.y + 1;
    for (int i = 0; i < w; i++) {
        double a = lo + i * per, m = a + 0.5 * per;
        bool filled = s->q > 0.0 ? (m >= 0.0 && m <= s->q) : (m <= 0.0 && m >= s->q);
        const char *ch = a + per <= 0.0 ? gl->slack : gl->empty;
        Style st = a + per <= 0.0 ? STY_BAD : STY_DIM;
        if (i == c0 || i == cn || i == cm) {
            ch = gl->mark;
            st = i == cm ? STY_WARN : STY_DIM;
        }
        if (filled) {
            ch = gl->full;
            st = zs;
        }
        grid_text(g, r.x + i, y, ch, st, 1);
    }
    if (s->q > hi || s->q < lo) {
        grid_text(g, s->q > hi ? r.x + w - 1 : r.x, y, s->q > hi ? ">" : "<", STY_BAD, 1);
    }
    // labels under the marks
    y = r.y + 2;
    grid_text(g, r.x + c0, y, "0", STY_DIM, 1);
    int nx = cn - 2 > c0 + 2 ? cn - 2 : c0 + 2;
    int lx = cm - 2 + 5 <= w ? cm - 2 : w - 5;
    if (nx + 6 <= lx) {
        grid_text(g, r.x + nx, y, "m_p g", STY_DIM, 5);
    }
    grid_text(g, r.x + lx, y, "limit", STY_WARN, 5);

    // rotors: 1, 2 on the -x side (left), 3, 4 on the +x side (right)
    int hw = r.w / 2;
    static const int order[4] = {IN_T1, IN_T3, IN_T2, IN_T4};
    for (int k = 0; k < 4; k++) {
        int i = order[k];
        int x = r.x + (k % 2) * hw, yy = r.y + 3 + k / 2;
        double t = s->u.u[i];
        bool sat = t >= p->thrust_max * (1.0 - 1e-9) || t <= 0.0;
        grid_text(g, x, yy, input_names[i], STY_NORMAL, 2);
        int bw = hw - 3 - 7; // "T1 ", the bar, "8.00", a mark, a space
        draw_bar(gl, g, x + 3, yy, bw, t / p->thrust_max, sat ? STY_WARN : STY_GOOD);
        fmt_fixed(b, sizeof b, t, 5, 2, false);
        grid_text(g, x + 3 + bw, yy, b, sat ? STY_WARN : STY_BOLD, 5);
        grid_text(g, x + 3 + bw + 5, yy, sat ? "!" : " ", STY_WARN, 1);
    }

    // winch and rope
    Pen wp = {g, r.x, r.y + 5, r.x + r.w};
    double ul = s->u.u[IN_UL];
    bool wsat = fabs(ul) >= p->winch_rate_max * (1.0 - 1e-9);
    pen_put(&wp, "winch", STY_NORMAL);
    fmt_fixed(b, sizeof b, ul, 6, 2, true);
    pen_put(&wp, b, wsat ? STY_WARN : STY_BOLD);
    pen_put(&wp, wsat ? " m/s!" : " m/s ", wsat ? STY_WARN : STY_DIM);
    pen_put(&wp, " rope", STY_NORMAL);
    double l = s->s.s[ST_L];
    fmt_fixed(b, sizeof b, l, 6, 3, false);
    pen_put(&wp, b, STY_BOLD);
    pen_put(&wp, " m", STY_DIM);
    if (l <= p->length_min * (1.0 + 1e-9) || l >= p->length_max * (1.0 - 1e-9)) {
        pen_put(&wp, " LIMIT", STY_WARN);
    }
}

// --- gains ----------------------------------------------------------------------------------

// what the gain rows tune: the loops of the cascade (config controller.pid), with the unit
// of their output, shown when the controller has no row of its own there
static const char *const loop_out_unit[LOOP_COUNT] = {"rad", "N", "N m", "rad", "m/s"};
static const char *const loop_what[LOOP_COUNT] = {
    "x error [m] -> tilt toward +x [rad]", "z error [m] -> thrust above hover [N]",
    "pitch error [rad] -> torque [N m]",   "swing [rad] -> tilt toward it [rad]",
    "rope error [m] -> winch [m/s]",
};

static void draw_gains(View *v, const Ui *ui, Grid *g) {
    const Glyphs *gl = glyphs(v);
    Rect r = v->lay.gains;
    const CtrlView *cv = &ui->snap.ctrl;
    int x = r.x, y = r.y;
    bool unsaved = false;
    grid_text(g, x, y, "GAINS", STY_TITLE, -1);
    for (int j = 0; j < PID_TERM_COUNT; j++) {
        grid_text_right(g, x + 14 + 8 * j, y, pid_term_names[j], STY_TITLE);
    }
    grid_text_right(g, x + 41, y, "P", STY_TITLE);
    grid_text_right(g, x + 49, y, "I", STY_TITLE);
    grid_text_right(g, x + 57, y, "D", STY_TITLE);
    grid_text_right(g, x + 65, y, "out", STY_TITLE);
    for (int k = 0; k < LOOP_COUNT; k++) {
        char b[32];
        // the controller's row beside the loop's gains; zeros where it has none
        const CtrlViewRow none = {0};
        const CtrlViewRow *t = k < cv->nrows ? &cv->row[k] : &none;
        y = r.y + 1 + k;
        grid_text(g, x, y, t->label ? t->label : loop_names[k], STY_BOLD, 7);
        for (int j = 0; j < 3; j++) {
            double val = pid_gain_get(&ui->gains[k], (PidTerm)j);
            fmt_compact(b, sizeof b, val, 7);
            char cell[40];
            snprintf(cell, sizeof cell, "%7s", b);
            bool sel = ui->sel == k * 3 + j;
            grid_text(g, x + 7 + 8 * j, y, cell, sel ? STY_SEL : STY_NORMAL, 7);
            if (val != pid_gain_get(&ui->saved[k], (PidTerm)j)) {
                grid_text(g, x + 14 + 8 * j, y, "*", STY_WARN, 1);
                unsaved = true;
            }
        }
        grid_text(g, x + 32, y, gl->vline, STY_DIM, 1);
        const double terms[4] = {t->p, t->i, t->d, t->out};
        for (int j = 0; j < 4; j++) {
            fmt_fixed(b, sizeof b, terms[j], 8, 3, true);
            grid_text(g, x + 34 + 8 * j, y, b, j == 3 ? STY_BOLD : STY_NORMAL, 8);
        }
        grid_text(g, x + 67, y, t->unit ? t->unit : loop_out_unit[k], STY_DIM, 3);
        if (t->saturated) {
            grid_text(g, x + 71, y, "SAT", STY_WARN, 3);
        }
        if (t->frozen) {
            grid_text(g, x + 75, y, "FRZ", STY_WARN, 3);
        }
        // what the loop maps to what, where every row's wording fits whole
        size_t longest = 0;
        for (int l = 0; l < LOOP_COUNT; l++) {
            longest = strlen(loop_what[l]) > longest ? strlen(loop_what[l]) : longest;
        }
        if (r.w - 81 >= (int)longest) {
            grid_text(g, x + 80, y, loop_what[k], STY_DIM, r.w - 81);
        }
    }
    // the header line's right end: whether the gains are in use and saved
    y = r.y;
    if (!cv->tunable) {
        char b[64];
        snprintf(b, sizeof b, "%s controller: gains unused", cv->name ? cv->name : "");
        grid_text_right(g, r.x + r.w, y, b, STY_WARN);
    } else if (ui->save_pending) {
        grid_text_right(g, r.x + r.w, y, "saving...", STY_WARN);
    } else if (unsaved) {
        grid_text_right(g, r.x + r.w, y, "* unsaved (s saves)", STY_WARN);
    }
}

// --- the network ----------------------------------------------------------------------------

// in place of the gains table while a network flies: its file and hash, each input signal
// with its value and what the network read (after offset and scale), each output as the
// command it gave, and the loops the cascade still flies with their gains (still tunable)
static void draw_network(View *v, const Ui *ui, Grid *g) {
    Rect r = v->lay.gains;
    const CtrlNetView *nv = &ui->snap.ctrl.net;
    const char *arrow = v->unicode ? "→" : ">";
    char b[200], name[64], num[32], num2[32];
    int x = r.x, y = r.y;
    grid_text(g, x, y, "NETWORK", STY_TITLE, -1);
    // the file's name (its folder is in the summary; the hash says which file it is)
    const char *path = ui->setup->model_path ? ui->setup->model_path : "";
    const char *base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    fmt_path_tail(name, sizeof name, base, 30, v->unicode);
    snprintf(b, sizeof b, "%s  sha256 %.12s", name,
             ui->setup->model_sha256 ? ui->setup->model_sha256 : "");
    grid_text(g, x + 9, y, b, STY_BOLD, r.w - 10);

    // the loops the cascade flies beside the network: a column of their gains when it fits,
    // else their names on the title line
    int nloops = 0;
    char loops[64] = "";
    for (int k = 0; k < LOOP_COUNT; k++) {
        if (nv->flown & (1u << k)) {
            size_t l = strlen(loops);
            snprintf(loops + l, sizeof loops - l, "%s%s", nloops++ ? " " : "", loop_names[k]);
        }
    }
    const int cellw = 26, gainw = 27;
    int cells_w = r.w;
    if (nloops > 0 && r.w >= 3 * cellw + gainw) {
        cells_w = r.w - gainw;
        int gx = r.x + cells_w;
        grid_text(g, gx, y, "PID", STY_TITLE, -1);
        for (int j = 0; j < PID_TERM_COUNT; j++) {
            grid_text_right(g, gx + 12 + 7 * j, y, pid_term_names[j], STY_TITLE);
        }
        int row = 1;
        for (int k = 0; k < LOOP_COUNT && row < r.h; k++) {
            if (!(nv->flown & (1u << k))) {
                continue;
            }
            grid_text(g, gx, r.y + row, loop_names[k], STY_BOLD, 6);
            for (int j = 0; j < PID_TERM_COUNT; j++) {
                fmt_compact(num, sizeof num, pid_gain_get(&ui->gains[k], (PidTerm)j), 6);
                snprintf(b, sizeof b, "%6s", num);
                grid_text(g, gx + 6 + 7 * j, r.y + row, b,
                          ui->sel == k * 3 + j ? STY_SEL : STY_NORMAL, 6);
            }
            row++;
        }
    } else {
        // no room for the column: the loops, and the gain Tab has selected
        int sl = ui->sel / 3, sj = ui->sel % 3;
        numfmt_double(pid_gain_get(&ui->gains[sl], (PidTerm)sj), num, sizeof num);
        if (nloops) {
            snprintf(b, sizeof b, "PID flies %s  %s.%s %s", loops, loop_names[sl],
                     pid_term_names[sj], num);
        } else {
            snprintf(b, sizeof b, "no PID loop flies");
        }
        grid_text_right(g, r.x + r.w, y, b, STY_DIM);
    }

    // the cells, column by column: the inputs, then the outputs
    int rows = r.h - 1, cols = cells_w / cellw;
    int cap = rows * (cols > 0 ? cols : 0), total = nv->nin + nv->nout;
    for (int c = 0; c < total && c < cap; c++) {
        int cx = r.x + (c / rows) * cellw, cy = r.y + 1 + c % rows;
        if (c == cap - 1 && total > cap) {
            snprintf(b, sizeof b, "+%d more", total - cap + 1);
            grid_text(g, cx, cy, b, STY_DIM, cellw - 1);
            break;
        }
        if (c < nv->nin) {
            fmt_fixed(num, sizeof num, nv->in_value[c], 7, 3, true);
            fmt_fixed(num2, sizeof num2, nv->in_norm[c], 7, 3, true);
            grid_text(g, cx, cy, nv->in_name[c], STY_BOLD, 9);
            snprintf(b, sizeof b, "%s %s%s", num, arrow, num2);
            grid_text(g, cx + 9, cy, b, STY_NORMAL, cellw - 9);
        } else {
            int j = c - nv->nin;
            fmt_fixed(num, sizeof num, nv->out_cmd[j], 7, 3, true);
            snprintf(b, sizeof b, "%s ", arrow);
            grid_text(g, cx, cy, b, STY_DIM, 2);
            grid_text(g, cx + 2, cy, nv->out_name[j], STY_BOLD, 9);
            snprintf(b, sizeof b, "%s %s", num, nv->out_unit[j]);
            grid_text(g, cx + 11, cy, b, STY_NORMAL, cellw - 12);
        }
    }
}

// --- plots ----------------------------------------------------------------------------------

typedef enum { F_X, F_XREF, F_Z, F_ZREF, F_TH, F_THREF, F_PHI, F_Q, F_L, F_LREF, F_NONE } Field;

static double hs_get(const HistSample *h, Field f) {
    switch (f) {
    case F_X:
        return h->x;
    case F_XREF:
        return h->x_ref;
    case F_Z:
        return h->z;
    case F_ZREF:
        return h->z_ref;
    case F_TH:
        return h->theta * DEG;
    case F_THREF:
        return h->theta_ref * DEG;
    case F_PHI:
        return h->phi * DEG;
    case F_Q:
        return h->q;
    case F_L:
        return h->l;
    case F_LREF:
        return h->l_ref;
    case F_NONE:
        break;
    }
    return NAN;
}

typedef struct {
    const char *name, *name_ascii;
    Field val, ref;
    double min_span; // smallest range shown [unit]
} PlotDef;

// in layout order: left column x, z, l; right column phi, Q, theta
static const PlotDef plots[LAYOUT_PLOTS] = {
    {"x [m]", "x [m]", F_X, F_XREF, 0.5}, {"z [m]", "z [m]", F_Z, F_ZREF, 0.5},
    {"l [m]", "l [m]", F_L, F_LREF, 0.2}, {"phi[°]", "phi[d]", F_PHI, F_NONE, 2.0},
    {"Q [N]", "Q [N]", F_Q, F_NONE, 1.0}, {"th [°]", "th [d]", F_TH, F_THREF, 2.0},
};

static void draw_plot(View *v, const Ui *ui, Grid *g, int i) {
    const PlotDef *pd = &plots[i];
    const Snapshot *s = &ui->snap;
    Rect r = v->lay.plot[i];
    Canvas *c = &v->plot[i];
    canvas_clear(c);

    // the window: the last PLOT_SPAN seconds (or the first ones, while they fill)
    unsigned long n = s->hist_count < SNAP_HISTORY ? s->hist_count : SNAP_HISTORY;
    unsigned long k0 = s->hist_count - n;
    double t_end = n ? s->hist[(s->hist_count - 1) % SNAP_HISTORY].t : s->t;
    t_end = fmax(t_end, PLOT_SPAN);
    double t0 = t_end - PLOT_SPAN;

    double lo = INFINITY, hi = -INFINITY;
    for (unsigned long k = k0; k < s->hist_count; k++) {
        const HistSample *h = &s->hist[k % SNAP_HISTORY];
        if (h->t < t0) {
            continue;
        }
        for (int j = 0; j < 2; j++) {
            double val = hs_get(h, j ? pd->ref : pd->val);
            if (isfinite(val)) {
                lo = fmin(lo, val);
                hi = fmax(hi, val);
            }
        }
    }
    if (!(lo <= hi)) {
        lo = -0.5 * pd->min_span;
        hi = 0.5 * pd->min_span;
    }
    if (hi - lo < pd->min_span) {
        double mid = 0.5 * (lo + hi);
        lo = mid - 0.5 * pd->min_span;
        hi = mid + 0.5 * pd->min_span;
    } else {
        double pad = 0.06 * (hi - lo);
        lo -= pad;
        hi += pad;
    }

    int W = canvas_width(c), H = canvas_height(c);
    double sx = (W - 1) / PLOT_SPAN, sy = (H - 1) / (hi - lo);
    double gap = 5.0 * fmax(s->hist_dt, s->dt);
    for (int j = 1; j >= 0; j--) {
        Field f = j ? pd->ref : pd->val;
        if (f == F_NONE) {
            continue;
        }
        double px = NAN, py = NAN, pt = -INFINITY;
        for (unsigned long k = k0; k < s->hist_count; k++) {
            const HistSample *h = &s->hist[k % SNAP_HISTORY];
            if (h->t < t0 - 1.0) {
                continue;
            }
            double x = (h->t - t0) * sx, y = (hi - hs_get(h, f)) * sy;
            if (h->t - pt <= gap && isfinite(px)) {
                canvas_line_f(c, px, py, x, y, j ? 1 : 2, j ? 2 : 0);
            } else {
                canvas_line_f(c, x, y, x, y, j ? 1 : 2, 0);
            }
            px = x;
            py = y;
            pt = h->t;
        }
    }
    // Q: the slack line
    if (pd->val == F_Q && lo < 0.0 && hi > 0.0) {
        canvas_line_f(c, 0, hi * sy, W - 1, hi * sy, 1, 1);
    }
    CanvasInk ink = {.style = {STY_NORMAL, STY_PLOTREF, STY_PLOT}};
    canvas_blit(c, g, r.x + GUTTER, r.y, &ink);

    // the gutter: range and name
    char b[16];
    snprintf(b, sizeof b, "%.3g", hi);
    if (utf8_width(b) > GUTTER - 1) {
        fmt_compact(b, sizeof b, hi, GUTTER - 1);
    }
    grid_text_right(g, r.x + GUTTER - 1, r.y, b, STY_DIM);
    snprintf(b, sizeof b, "%.3g", lo);
    if (utf8_width(b) > GUTTER - 1) {
        fmt_compact(b, sizeof b, lo, GUTTER - 1);
    }
    grid_text_right(g, r.x + GUTTER - 1, r.y + r.h - 1, b, STY_DIM);
    int ny = r.y + r.h / 2;
    grid_text(g, r.x, ny, v->unicode ? pd->name : pd->name_ascii, STY_PLOT, GUTTER - 1);
    if (pd->val == F_Q && lo < 0.0 && hi > 0.0) {
        grid_text(g, r.x + GUTTER, r.y + (int)floor(hi * sy / c->dh), "slack", STY_BAD, -1);
    }
}

// --- side view ------------------------------------------------------------------------------

// the smallest of 1, 2, 5 x 10^k that is >= v
static double nice_up(double v) {
    double e = pow(10.0, floor(log10(v)));
    double m = v / e;
    return (m <= 1.0 ? 1.0 : m <= 2.0 ? 2.0 : m <= 5.0 ? 5.0 : 10.0) * e;
}

// world [m] to side-view dots: centre (cx, cz), m metres per dot across, asp a dot's
// height over its width, W x H dots
typedef struct {
    double cx, cz, m, asp;
    int W, H;
} SideMap;

static double side_x(const SideMap *s, double wx) {
    return (wx - s->cx) / s->m + 0.5 * s->W;
}

static double side_y(const SideMap *s, double wz) {
    return 0.5 * s->H - (wz - s->cz) / (s->m * s->asp); // screen y points down
}

static void draw_side(View *v, const Ui *ui, Grid *g) {
    Rect r = v->lay.side;
    const Snapshot *s = &ui->snap;
    const Params *p = &ui->setup->params;
    Canvas *c = &v->side;
    canvas_clear(c);
    const double *st = s->s.s;
    const double pos[2] = {s->pay[0], s->pay[1]};
    double xq = st[ST_XQ], zq = st[ST_ZQ], th = st[ST_TH];
    double xr = ui->ref.x, zr = ui->ref.z, lr = ui->ref.l;

    // fit quad, payload and the reference (with the payload's place under it), the ground
    // below them and a released package
    bool windy = hypot(s->world.wind[0], s->world.wind[1]) >= 0.05;
    double xs[6] = {xq, pos[0], xr, xr, xq, s->package[0]};
    double zs[6] = {
        zq, pos[1], zr, zr - lr, p->ground ? p->ground_z : NAN, s->released ? s->package[1] : NAN};
    double x0 = INFINITY, x1 = -INFINITY, z0 = INFINITY, z1 = -INFINITY;
    for (int i = 0; i < 6; i++) {
        if (isfinite(xs[i]) && isfinite(zs[i])) {
            x0 = fmin(x0, xs[i]);
            x1 = fmax(x1, xs[i]);
            z0 = fmin(z0, zs[i]);
            z1 = fmax(z1, zs[i]);
        }
    }
    if (!(x0 <= x1)) {
        x0 = x1 = z0 = z1 = 0.0;
    }
    int W = canvas_width(c), H = canvas_height(c);
    double asp = canvas_aspect(c); // a dot's height over its width
    double margin = 0.6;
    double need = fmax((x1 - x0 + 2 * margin) / (W - 2), (z1 - z0 + 2 * margin) / ((H - 2) * asp));
    // metres per dot across: kept while the scene fits and does not shrink to less than half,
    // so the picture does not breathe with every swing
    need = fmax(need, 1e-3);
    if (!(v->side_m > 0.0) || need > v->side_m || need < 0.5 * v->side_m) {
        v->side_m = 1.2 * need;
    }
    double m = v->side_m;
    const SideMap sm = {0.5 * (x0 + x1), 0.5 * (z0 + z1), m, asp, W, H};

    // the ground (when there is one) and a tick every metre or more (world-fixed, so
    // motion shows)
    double gy = p->ground ? side_y(&sm, p->ground_z) : INFINITY;
    if (gy >= 0 && gy < H) {
        canvas_line_f(c, 0, gy, W - 1, gy, 1, 0);
    }
    double tick = nice_up(fmax(1.0, 6.0 * m));
    double bottom = fmin(gy, H - 1);
    // (a bounded count: far from the origin tx + tick may round back to tx)
    double tx = ceil((sm.cx - 0.5 * W * m) / tick) * tick;
    for (int k = 0; k < W && side_x(&sm, tx) < W; k++, tx += tick) {
        canvas_line_f(c, side_x(&sm, tx), bottom, side_x(&sm, tx), bottom - 1, 1, 0);
    }

    // the reference: a cross where the quad should be, a bar where the payload should hang
    double rx = side_x(&sm, xr), ry = side_y(&sm, zr), ly = side_y(&sm, zr - lr);
    canvas_line_f(c, rx - 2, ry, rx + 2, ry, 3, 0);
    canvas_line_f(c, rx, ry - 2, rx, ry + 2, 3, 0);
    canvas_line_f(c, rx - 2, ly, rx + 2, ly, 3, 0);

    // the rope, dashed when slack
    double ax = side_x(&sm, xq), az = side_y(&sm, zq);
    double px = side_x(&sm, pos[0]), py = side_y(&sm, pos[1]);
    bool taut = s->tether == TETHER_TAUT && s->q > 0.0;
    canvas_line_f(c, ax, az, px, py, 2, taut ? 0 : 1);
    // a released package where it was set down
    if (s->released) {
        double kx = side_x(&sm, s->package[0]), ky = side_y(&sm, s->package[1]);
        for (int dy = -1; dy <= 1; dy++) {
            canvas_line_f(c, kx - 1, ky + dy, kx + 1, ky + dy, 4, 0);
        }
    }

    // the payload, a small block
    for (int dy = -1; dy <= 1; dy++) {
        canvas_line_f(c, px - 1, py + dy, px + 1, py + dy, 4, 0);
    }

    // the drone: the arm along b_x (at least a few dots long) and the rotor posts along b_z
    double arm = fmax(p->d / m, 3.0);
    double bx = cos(th), bz = sin(th);
    double ex = arm * bx, ez = -arm * bz / asp;
    double ux = -bz * 1.5, uz = -bx * 1.5 / asp; // b_z = [-sin th, cos th], up on screen
    canvas_line_f(c, ax - ex, az - ez, ax + ex, az + ez, 5, 0);
    canvas_line_f(c, ax - ex, az - ez, ax - ex + ux, az - ez + uz, 5, 0);
    canvas_line_f(c, ax + ex, az + ez, ax + ex + ux, az + ez + uz, 5, 0);

    // the wind at the drone: an arrow along it, longer for more, above the drone, or on its
    // upwind side pointing at it where the title row leaves no room above
    double wx = s->world.wind[0], wz = s->world.wind[1], ws = hypot(wx, wz);
    if (windy) {
        double len = fmin(fmax(1.5 * ws, 3.0), 14.0);
        double dx = wx / ws, dy = -wz / ws / asp;
        double n = hypot(dx, dy);
        dx /= n;
        dy /= n;
        double cx = ax, cy = az - fmax(6.0, 3.0 / asp);
        if (cy < (double)c->dh + 1.0) {
            double side = wx >= 0.0 ? -1.0 : 1.0;
            cx = ax + side * (fabs(ex) + 2.0 + 0.5 * len * fabs(dx));
            cy = fmax(az - 1.0, (double)c->dh + 1.0);
        }
        double hx0 = cx + 0.5 * len * dx, hy0 = cy + 0.5 * len * dy;
        canvas_line_f(c, cx - 0.5 * len * dx, cy - 0.5 * len * dy, hx0, hy0, 6, 0);
        // the head: two strokes back from the tip, 35 degrees off the shaft
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            double ca = cos(0.6), sa = sgn * sin(0.6);
            double hx = -(dx * ca - dy * sa), hy = -(dx * sa + dy * ca);
            canvas_line_f(c, hx0, hy0, hx0 + 2.5 * hx, hy0 + 2.5 * hy, 6, 0);
        }
    }

    CanvasInk ink = {
        .style = {STY_NORMAL, STY_DIM, taut ? STY_NORMAL : STY_BAD, STY_REF, STY_LOAD, STY_QUAD,
                  STY_WARN},
        .ascii = {0, 0, 0, '+', 'O', '=', 0},
    };
    canvas_blit(c, g, r.x, r.y, &ink);

    // the separator, a title and the scale
    for (int y = r.y; y < r.y + r.h; y++) {
        grid_text(g, r.x - 1, y, glyphs(v)->vline, STY_DIM, 1);
    }
    grid_text(g, r.x, r.y, "SIDE", STY_TITLE, -1);
    char b[32];
    snprintf(b, sizeof b, "tick %g m", tick);
    grid_text_right(g, r.x + r.w, r.y, b, STY_DIM);
    if (windy && utf8_width(b) + 11 <= r.w) {
        // what the arrow over the drone means, in its colour
        grid_text(g, r.x + 5, r.y, "wind", STY_WARN, -1);
    }
}

// --- events and footer ------------------------------------------------------------------

static Style note_style(NoteLevel l) {
    return l == NOTE_GOOD   ? STY_GOOD
           : l == NOTE_WARN ? STY_WARN
           : l == NOTE_BAD  ? STY_BAD
                            : STY_NORMAL;
}

static void draw_events(View *v, const Ui *ui, Grid *g) {
    const Glyphs *gl = glyphs(v);
    Rect r = v->lay.events;
    if (ui->log_count == 0) {
        grid_text(g, r.x, r.y, "EVENTS", STY_TITLE, -1);
        grid_text(g, r.x + 7, r.y, " none yet (slack, saturation, limits, saves show here)",
                  STY_DIM, r.w - 8);
        return;
    }
    for (int i = 0; i < r.h; i++) {
        const LogEntry *e = ui_log_get(ui, (unsigned long)i);
        if (e == NULL) {
            break;
        }
        char t[32], text[UI_NOTE_LEN];
        fmt_fixed(t, sizeof t, e->sim ? e->ev.t0 : e->t, 9, 2, false);
        int y = r.y + i;
        grid_text(g, r.x, y, t, STY_DIM, -1);
        grid_text(g, r.x + 9, y, " s ", STY_DIM, -1);
        int room = r.w - 12;
        if (e->sim) {
            event_describe(&e->ev, text, sizeof text, room > 0 ? (size_t)room : 1);
        } else {
            snprintf(text, sizeof text, "%s", e->text);
        }
        if (utf8_width(text) > room && room > 3) {
            size_t cut = utf8_prefix(text, room - utf8_width(gl->ell));
            snprintf(text + cut, sizeof text - cut, "%s", gl->ell);
        }
        grid_text(g, r.x + 12, y, text, note_style(e->level), room);
    }
}

static void draw_footer(View *v, const Ui *ui, Grid *g) {
    Rect r = v->lay.footer;
    grid_fill(g, r, " ", STY_NORMAL);
    Pen p = {g, r.x, r.y, r.x + r.w};
    char b[UI_NOTE_LEN + 64];
    if (ui->editing) {
        int loop = ui->sel / 3, which = ui->sel % 3;
        char cur[40];
        numfmt_double(pid_gain_get(&ui->gains[loop], (PidTerm)which), cur, sizeof cur);
        snprintf(b, sizeof b, " set %s.%s = ", loop_names[loop], pid_term_names[which]);
        pen_put(&p, b, STY_TITLE);
        pen_put(&p, ui->edit, STY_SEL);
        pen_put(&p, "_", STY_SEL);
        if (ui->edit_err[0]) {
            snprintf(b, sizeof b, "  %s", ui->edit_err);
            pen_put(&p, b, STY_BAD);
        } else {
            snprintf(b, sizeof b, "   now %s   Enter sets  Esc cancels", cur);
            pen_put(&p, b, STY_DIM);
        }
        return;
    }
    if (ui->flash[0] && ui->now < ui->flash_until) {
        snprintf(b, sizeof b, " %s", ui->flash);
        grid_text(g, r.x, r.y, b, STY_WARN, r.w);
        return;
    }
    // the keys that matter most, as many as fit, shown in their usual order
    bool pick[32] = {false};
    int used = 1;
    for (int prio = 1; prio <= 9; prio++) {
        for (int i = 0; i < ui_footer_count && i < 32; i++) {
            const FooterItem *f = &ui_footer[i];
            int w = utf8_width(v->unicode ? f->keys : f->keys_ascii) + 1 + utf8_width(f->what) + 2;
            if (f->prio == prio && used + w <= r.w) {
                pick[i] = true;
                used += w;
            }
        }
    }
    pen_put(&p, " ", STY_NORMAL);
    for (int i = 0; i < ui_footer_count && i < 32; i++) {
        const FooterItem *f = &ui_footer[i];
        if (!pick[i]) {
            continue;
        }
        pen_put(&p, v->unicode ? f->keys : f->keys_ascii, STY_KEY);
        snprintf(b, sizeof b, " %s  ", f->what);
        pen_put(&p, b, STY_DIM);
    }
}

// --- overlays -------------------------------------------------------------------------------

static void draw_box(View *v, Grid *g, Rect r, Style st) {
    const Glyphs *gl = glyphs(v);
    grid_fill(g, r, " ", STY_NORMAL);
    for (int x = r.x + 1; x < r.x + r.w - 1; x++) {
        grid_text(g, x, r.y, gl->box[4], st, 1);
        grid_text(g, x, r.y + r.h - 1, gl->box[4], st, 1);
    }
    for (int y = r.y + 1; y < r.y + r.h - 1; y++) {
        grid_text(g, r.x, y, gl->box[5], st, 1);
        grid_text(g, r.x + r.w - 1, y, gl->box[5], st, 1);
    }
    grid_text(g, r.x, r.y, gl->box[0], st, 1);
    grid_text(g, r.x + r.w - 1, r.y, gl->box[1], st, 1);
    grid_text(g, r.x, r.y + r.h - 1, gl->box[2], st, 1);
    grid_text(g, r.x + r.w - 1, r.y + r.h - 1, gl->box[3], st, 1);
}

// an action's help line, with the configured steps filled in
static void help_text(const Ui *ui, Action a, char *buf, size_t n) {
    const char *w = ui_action_help[a].what;
    const char *ph = strchr(w, '{');
    if (ph == NULL) {
        snprintf(buf, n, "%s", w);
        return;
    }
    double step =
        strncmp(ph, "{ref}", 5) == 0 ? ui->setup->settings.ref_step : ui->setup->settings.rope_step;
    const char *rest = strchr(ph, '}') + 1;
    snprintf(buf, n, "%.*s%g m%s", (int)(ph - w), w, step, rest);
}

static void draw_help(View *v, const Ui *ui, Grid *g) {
    int cols = v->lay.cols, rows = v->lay.rows;
    int per_col = (ACT_COUNT - 1 + 1) / 2;
    Rect r = {0, 0, cols < 80 ? cols : 80, per_col + 8};
    r.x = (cols - r.w) / 2;
    r.y = (rows - r.h) / 2;
    draw_box(v, g, r, STY_TITLE);
    grid_text(g, r.x + 2, r.y, " quadtether live: keys ", STY_TITLE, -1);
    int colw = (r.w - 4) / 2;
    for (int a = 1; a < ACT_COUNT; a++) {
        int i = a - 1;
        int x = r.x + 2 + (i / per_col) * colw, y = r.y + 1 + i % per_col;
        const char *k = v->unicode ? ui_action_help[a].keys : ui_action_help[a].keys_ascii;
        char b[96];
        grid_text(g, x, y, k, STY_KEY, 9);
        help_text(ui, (Action)a, b, sizeof b);
        grid_text(g, x + 10, y, b, STY_NORMAL, colw - 11);
    }
    static const char *const notes[] = {
        "Plots: the last 10 s; dashed = reference. Angles in degrees.",
        "Gains: * not saved yet; SAT output at its limit; FRZ integrator frozen.",
        "Tension: slack at Q <= 0, m_p g nominal, limit = safety.tension_max.",
        "Rotors 1, 2 on the -x side (left), 3, 4 on +x; ! at a limit.",
        "s writes only the kp, ki, kd values of the config file.",
    };
    for (int i = 0; i < 5; i++) {
        grid_text(g, r.x + 2, r.y + 1 + per_col + 1 + i, notes[i], STY_DIM, r.w - 4);
    }
    grid_text_right(g, r.x + r.w - 2, r.y + r.h - 1, " any key closes ", STY_TITLE);
}

// the reason a run stopped, wrapped into the plot area
static void draw_diverged(View *v, const Ui *ui, Grid *g) {
    const Snapshot *s = &ui->snap;
    Rect area = v->lay.plots;
    Rect r = {area.x + 2, area.y + 1, v->lay.cols - 4, area.h - 2};
    if (r.h < 4) {
        r.h = 4;
    }
    draw_box(v, g, r, STY_BAD);
    char title[48];
    snprintf(title, sizeof title, " %s ", sim_status_info[s->status].display);
    grid_text(g, r.x + 2, r.y, title, STY_ALERT, -1);
    const char *t = s->reason;
    int w = r.w - 4;
    for (int y = r.y + 1; y < r.y + r.h - 2 && *t; y++) {
        int len = (int)strlen(t);
        int cut = len <= w ? len : w;
        if (cut < len) {
            for (int i = cut; i > w / 2; i--) {
                if (t[i] == ' ') {
                    cut = i;
                    break;
                }
            }
        }
        char line[512];
        snprintf(line, sizeof line, "%.*s", cut, t);
        grid_text(g, r.x + 2, y, line, STY_NORMAL, w);
        t += cut;
        while (*t == ' ') {
            t++;
        }
    }
    grid_text(g, r.x + 2, r.y + r.h - 2, "the simulation is stopped; r resets to t = 0", STY_BOLD,
              w);
}

static void draw_too_small(View *v, Grid *g) {
    char b[96];
    int cols = v->lay.cols, rows = v->lay.rows;
    const char *lines[3] = {"terminal too small", b, "enlarge it, or press q to quit"};
    snprintf(b, sizeof b, "%d x %d, the dashboard needs %d x %d", cols, rows, LAYOUT_MIN_COLS,
             LAYOUT_MIN_ROWS);
    for (int i = 0; i < 3; i++) {
        int w = utf8_width(lines[i]);
        int x = w < cols ? (cols - w) / 2 : 0;
        grid_text(g, x, rows / 2 - 1 + i, lines[i], i == 0 ? STY_BAD : STY_NORMAL, -1);
    }
}

// whether the measured values differ from the truth: sensor noise, delays, rotor lag
static bool sensors_on(const SnapWorld *w) {
    return w->noise || w->sensor_delay > 0.0 || w->act_delay > 0.0 || w->rotor_tau > 0.0;
}

// the sensor line: what makes the measured values differ from the true ones, long words when
// they fit, short ones else
static void draw_note(View *v, const Ui *ui, Grid *g) {
    Rect r = v->lay.note;
    const SnapWorld *w = &ui->snap.world;
    if (r.h <= 0) {
        return;
    }
    char lines[2][256];
    for (int k = 0; k < 2; k++) {
        bool lng = k == 0;
        char *b = lines[k];
        size_t len = 0, cap = sizeof lines[k];
        len += (size_t)snprintf(b + len, cap - len, "%s",
                                lng ? " measured values are not the truth:" : " not the truth:");
        const char *sep = "";
        if (w->noise) {
            len += (size_t)snprintf(b + len, cap - len, " %s", lng ? "sensor noise" : "noise");
            sep = ",";
        }
        if (w->sensor_delay > 0.0 && len < cap) {
            len += (size_t)snprintf(b + len, cap - len, "%s %s %g ms", sep,
                                    lng ? "sensor delay" : "delay", 1e3 * w->sensor_delay);
            sep = ",";
        }
        if (w->act_delay > 0.0 && len < cap) {
            len += (size_t)snprintf(b + len, cap - len, "%s %s %g ms", sep,
                                    lng ? "command delay" : "cmd", 1e3 * w->act_delay);
            sep = ",";
        }
        if (w->rotor_tau > 0.0 && len < cap) {
            snprintf(b + len, cap - len, "%s %s %g ms", sep, lng ? "rotor lag" : "lag",
                     1e3 * w->rotor_tau);
        }
    }
    grid_text(g, r.x, r.y, "SENSORS", STY_TITLE, -1);
    int room = r.w - 7;
    const char *t = utf8_width(lines[0]) <= room ? lines[0] : lines[1];
    grid_text(g, r.x + 7, r.y, t, STY_WARN, room);
}

void view_draw(View *v, const Ui *ui, Grid *g) {
    grid_clear(g);
    // the sensor line takes a row when the run has sensor effects
    bool note = sensors_on(&ui->snap.world);
    if (note != v->note && !v->lay.too_small) {
        v->note = note;
        if (view_layout(v, v->lay.cols, v->lay.rows) != 0) {
            v->lay.too_small = true; // out of memory: the short message rather than a crash
        }
    }
    if (v->lay.too_small) {
        draw_too_small(v, g);
        return;
    }
    draw_header(v, ui, g);
    draw_state(v, ui, g);
    draw_tension(v, ui, g);
    if (ui->snap.ctrl.net.present && ui->snap.ctrl.net.active) {
        draw_network(v, ui, g);
    } else {
        draw_gains(v, ui, g);
    }
    for (int i = 0; i < LAYOUT_PLOTS; i++) {
        draw_plot(v, ui, g, i);
    }
    draw_side(v, ui, g);
    draw_note(v, ui, g);
    draw_events(v, ui, g);
    draw_footer(v, ui, g);
    if (ui->snap.status != SIM_OK) {
        draw_diverged(v, ui, g);
    }
    if (ui->help) {
        draw_help(v, ui, g);
    }
}
