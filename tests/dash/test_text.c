// The dashboard without a terminal: number formatting, parsing typed gains, the key table,
// the speed ladder, layouts, the braille/ASCII canvas, and whole screens drawn into a grid
// from a made-up snapshot. No curses here.
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../harness.h"
#include "config/config.h"
#include "core/numfmt.h"
#include "dash/canvas.h"
#include "dash/fmt.h"
#include "dash/grid.h"
#include "dash/layout.h"
#include "dash/ui.h"
#include "dash/view.h"
#include "sim/channel.h"

// --- formatting -----------------------------------------------------------------------------

static void test_fixed(void) {
    char b[64];
    fmt_fixed(b, sizeof b, 4.905, 7, 2, false);
    ENSURE_STR(b, "   4.91");
    fmt_fixed(b, sizeof b, 1.5, 8, 3, true);
    ENSURE_STR(b, "  +1.500");
    fmt_fixed(b, sizeof b, -0.2664, 8, 3, true);
    ENSURE_STR(b, "  -0.266");
    // too wide for the decimals: fewer of them, then an exponent, never wider than asked
    fmt_fixed(b, sizeof b, 12345.678, 8, 3, true);
    ENSURE_STR(b, "+12345.7");
    fmt_fixed(b, sizeof b, 1.5e12, 8, 3, true);
    ENSURE_STR(b, "+1.5e+12");
    ENSURE(strlen(b) == 8);
    fmt_fixed(b, sizeof b, -1.5e300, 6, 3, true);
    ENSURE(strlen(b) == 6);
    fmt_fixed(b, sizeof b, -0.0004, 8, 3, true);
    ENSURE_STR(b, "  +0.000"); // no negative zero
    fmt_fixed(b, sizeof b, -0.0004, 6, 2, false);
    ENSURE_STR(b, "  0.00");
    fmt_fixed(b, sizeof b, NAN, 6, 2, true);
    ENSURE_STR(b, "   nan");
    fmt_fixed(b, sizeof b, -INFINITY, 6, 2, true);
    ENSURE_STR(b, "  -inf");
}

static void test_compact(void) {
    char b[32];
    fmt_compact(b, sizeof b, 0.35, 7);
    ENSURE_STR(b, "0.35");
    fmt_compact(b, sizeof b, 25.0, 7);
    ENSURE_STR(b, "25");
    fmt_compact(b, sizeof b, 0.0, 7);
    ENSURE_STR(b, "0");
    fmt_compact(b, sizeof b, 1.2e-5, 7);
    ENSURE_STR(b, "1.2e-05");
    fmt_compact(b, sizeof b, 123456.0, 6);
    ENSURE(strlen(b) <= 6);
    ENSURE_NEAR(strtod(b, NULL), 123456.0, 5e4);
    fmt_compact(b, sizeof b, 123456.0, 3);
    ENSURE_STR(b, "1e5");
}

static void test_round_sig(void) {
    ENSURE_NEAR(fmt_round_sig(0.2 * 1.2, 4), 0.24, 0.0);
    ENSURE_NEAR(fmt_round_sig(0.24 / 1.2, 4), 0.2, 0.0); // x1.2 then /1.2 comes back exactly
    ENSURE_NEAR(fmt_round_sig(25.0 * 1.05, 4), 26.25, 0.0);
    ENSURE_NEAR(fmt_round_sig(0.123456, 4), 0.1235, 0.0);
    ENSURE_NEAR(fmt_round_sig(0.0, 4), 0.0, 0.0);
    char b[32];
    numfmt_double(fmt_round_sig(0.2 * 1.2 * 1.2, 4), b, sizeof b);
    ENSURE_STR(b, "0.288"); // what s writes into the file stays short
}

static void test_speed_text(void) {
    char b[32];
    fmt_speed(b, sizeof b, 0.1);
    ENSURE_STR(b, "0.1x");
    fmt_speed(b, sizeof b, 1.0);
    ENSURE_STR(b, "1x");
    fmt_speed(b, sizeof b, SPEED_MAX);
    ENSURE_STR(b, "max");
    fmt_rtf(b, sizeof b, 0.996);
    ENSURE_STR(b, "1.00x");
    fmt_rtf(b, sizeof b, 12.34);
    ENSURE_STR(b, "12.3x");
    fmt_rtf(b, sizeof b, 4210.4);
    ENSURE_STR(b, "4210x");
}

static void test_path_tail(void) {
    char b[128];
    fmt_path_tail(b, sizeof b, "config.yaml", 20, true);
    ENSURE_STR(b, "config.yaml");
    fmt_path_tail(b, sizeof b, "/home/someone/projects/quadtether/config.yaml", 20, true);
    ENSURE(utf8_width(b) <= 20);
    ENSURE_CONTAINS(b, "config.yaml");
    ENSURE(strncmp(b, "…", strlen("…")) == 0);
    fmt_path_tail(b, sizeof b, "/home/someone/projects/quadtether/config.yaml", 20, false);
    ENSURE(strlen(b) <= 20);
    ENSURE(strncmp(b, "...", 3) == 0);
}

static void test_parse_gain(void) {
    static const struct {
        const char *text;
        int rc;
        double v;
        const char *err;
    } cases[] = {
        {"2.5", 0, 2.5, NULL},
        {"  12 ", 0, 12.0, NULL},
        {"1e-3", 0, 1e-3, NULL},
        {"0", 0, 0.0, NULL},
        {"-0", 0, 0.0, NULL},
        {"abc", -1, 0, "not a number"},
        {"1.5x", -1, 0, "not a number"},
        {"", -1, 0, "type a number"},
        {"-1", -1, 0, ">= 0"},
        {"inf", -1, 0, "out of range"},
        {"nan", -1, 0, "out of range"},
        {"1e400", -1, 0, "out of range"},
        {"2e9", -1, 0, "too large"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double v = -99.0;
        char err[128] = "";
        int rc = fmt_parse_gain(cases[i].text, &v, err, sizeof err);
        ENSURE(rc == cases[i].rc);
        if (rc == 0) {
            ENSURE_NEAR(v, cases[i].v, 0.0);
            ENSURE(!signbit(v));
        } else {
            ENSURE_CONTAINS(err, cases[i].err);
            ENSURE_NEAR(v, -99.0, 0.0); // untouched
        }
    }
}

static void test_unicode_choice(void) {
    ENSURE(fmt_unicode_ok("UTF-8", "xterm-256color"));
    ENSURE(fmt_unicode_ok("utf8", "tmux-256color"));
    ENSURE(fmt_unicode_ok("UTF-8", "screen"));
    ENSURE(!fmt_unicode_ok("ANSI_X3.4-1968", "xterm")); // the C locale
    ENSURE(!fmt_unicode_ok("ISO-8859-1", "xterm"));
    ENSURE(!fmt_unicode_ok("UTF-8", "linux"));
    ENSURE(!fmt_unicode_ok("UTF-8", "vt100"));
    ENSURE(!fmt_unicode_ok("UTF-8", "vt220"));
    ENSURE(!fmt_unicode_ok("UTF-8", "dumb"));
    ENSURE(!fmt_unicode_ok("UTF-8", NULL));
    ENSURE(!fmt_unicode_ok(NULL, "xterm"));
}

// --- keys, speeds, references ---------------------------------------------------------------

static void test_key_table(void) {
    static const struct {
        int key;
        Action act;
    } cases[] = {
        {DK_LEFT, ACT_X_LEFT},     {'h', ACT_X_LEFT},        {DK_RIGHT, ACT_X_RIGHT},
        {'l', ACT_X_RIGHT},        {DK_UP, ACT_Z_UP},        {'k', ACT_Z_UP},
        {DK_DOWN, ACT_Z_DOWN},     {'j', ACT_Z_DOWN},        {'[', ACT_ROPE_DOWN},
        {DK_PGDN, ACT_ROPE_DOWN},  {']', ACT_ROPE_UP},       {DK_PGUP, ACT_ROPE_UP},
        {'\t', ACT_GAIN_NEXT},     {DK_BTAB, ACT_GAIN_PREV}, {'+', ACT_GAIN_MUL},
        {'-', ACT_GAIN_DIV},       {'*', ACT_GAIN_FINE_UP},  {'/', ACT_GAIN_FINE_DOWN},
        {DK_ENTER, ACT_GAIN_EDIT}, {'0', ACT_GAIN_ZERO},     {' ', ACT_PAUSE},
        {'.', ACT_STEP},           {'r', ACT_RESET},         {'a', ACT_AUTO},
        {'<', ACT_SLOWER},         {'>', ACT_FASTER},        {'s', ACT_SAVE},
        {'f', ACT_RECORD},         {'?', ACT_HELP},          {'q', ACT_QUIT},
        {DK_CTRL_C, ACT_QUIT},     {'x', ACT_NONE},          {'1', ACT_NONE},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ENSURE(ui_action_of(cases[i].key) == cases[i].act);
    }
    // every action has keys and words for the help overlay
    for (int a = 1; a < ACT_COUNT; a++) {
        ENSURE(ui_action_help[a].keys[0] && ui_action_help[a].what[0]);
    }
}

static void test_speed_ladder(void) {
    static const double up[] = {0.1, 0.2, 0.5, 1, 2, 5, 10, SPEED_MAX};
    double s = 0.1;
    for (int i = 1; i < 8; i++) {
        s = ui_speed_next(s, +1);
        ENSURE_NEAR(s, up[i], 0.0);
    }
    ENSURE_NEAR(ui_speed_next(SPEED_MAX, +1), SPEED_MAX, 0.0);
    ENSURE_NEAR(ui_speed_next(SPEED_MAX, -1), 10.0, 0.0);
    ENSURE_NEAR(ui_speed_next(0.1, -1), 0.1, 0.0);
    ENSURE_NEAR(ui_speed_next(3.0, +1), 5.0, 0.0); // a config speed between rungs
    ENSURE_NEAR(ui_speed_next(3.0, -1), 2.0, 0.0);
}

static void test_ref_move(void) {
    ENSURE_NEAR(ui_ref_move(1.0, 0.5, 0.2, 10.0), 1.5, 0.0);
    ENSURE_NEAR(ui_ref_move(0.25, -0.1, 0.2, 10.0), 0.2, 0.0); // clamped at the limit
    ENSURE_NEAR(ui_ref_move(9.95, 0.1, 0.2, 10.0), 10.0, 0.0);
    ENSURE_NEAR(ui_ref_move(0.1, -0.1, 0.2, 10.0), 0.1, 0.0);  // outside: never further out
    ENSURE_NEAR(ui_ref_move(0.1, 0.1, 0.2, 10.0), 0.2, 1e-15); // but may come back in
}

// --- layout ---------------------------------------------------------------------------------

static bool inside(Rect r, int cols, int rows) {
    return r.x >= 0 && r.y >= 0 && r.w > 0 && r.h > 0 && r.x + r.w <= cols && r.y + r.h <= rows;
}

static bool overlap(Rect a, Rect b) {
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

static void test_layout_sizes(void) {
    ENSURE(layout_compute(79, 24).too_small);
    ENSURE(layout_compute(80, 23).too_small);
    ENSURE(layout_compute(20, 5).too_small);
    static const int sizes[][2] = {{80, 24},  {81, 25}, {100, 30}, {120, 40},
                                   {200, 60}, {80, 60}, {300, 24}, {90, 27}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        int c = sizes[i][0], r = sizes[i][1];
        Layout l = layout_compute(c, r);
        ENSURE(!l.too_small);
        Rect all[] = {l.header, l.state, l.tension, l.gains, l.plots, l.side, l.events, l.footer};
        int n = (int)(sizeof all / sizeof all[0]);
        for (int a = 0; a < n; a++) {
            ENSURE(inside(all[a], c, r));
            for (int b = a + 1; b < n; b++) {
                ENSURE(!overlap(all[a], all[b]));
            }
        }
        for (int p = 0; p < LAYOUT_PLOTS; p++) {
            ENSURE(inside(l.plot[p], c, r));
            ENSURE(l.plot[p].h >= 3);
            ENSURE(l.plot[p].w >= 20);
            ENSURE(l.plot[p].x >= l.plots.x && l.plot[p].x + l.plot[p].w <= l.plots.x + l.plots.w);
        }
        ENSURE(l.footer.y == r - 1);
        ENSURE(l.events.h >= 1);
        ENSURE(l.side.w >= 24 && l.side.h >= 9);
    }
    // more room goes to plots and events
    Layout a = layout_compute(80, 24), b = layout_compute(160, 50);
    ENSURE(b.plot[0].w > a.plot[0].w && b.plot[0].h > a.plot[0].h);
    ENSURE(b.events.h > a.events.h);
    ENSURE(b.tension.w > a.tension.w);
}

// --- grid and canvas ------------------------------------------------------------------------

static void test_grid_text(void) {
    Grid g;
    ENSURE(grid_init(&g, 10, 2) == 0);
    ENSURE(grid_text(&g, 2, 0, "a°b─c", STY_BOLD, -1) == 5);
    char row[128];
    grid_row_text(&g, 0, row, sizeof row);
    ENSURE_STR(row, "  a°b─c   ");
    ENSURE(grid_at(&g, 3, 0)->style == STY_BOLD);
    // clipped at the edge and to maxw; a control character never reaches the terminal
    ENSURE(grid_text(&g, 8, 1, "xyz", STY_NORMAL, -1) == 2);
    ENSURE(grid_text(&g, 0, 1, "\tq", STY_NORMAL, 1) == 1);
    grid_row_text(&g, 1, row, sizeof row);
    ENSURE_STR(row, "?       xy");
    ENSURE(grid_text(&g, 0, 5, "off", STY_NORMAL, -1) == 0);
    ENSURE(utf8_width("a°b") == 3);
    ENSURE(utf8_prefix("°°x", 2) == 4);
    grid_fini(&g);
}

static void test_canvas_braille(void) {
    Canvas c;
    ENSURE(canvas_init(&c, 2, 1, true) == 0);
    ENSURE(canvas_width(&c) == 4 && canvas_height(&c) == 4);
    ENSURE_NEAR(canvas_aspect(&c), 1.0, 0.0); // braille dots are square
    Grid g;
    ENSURE(grid_init(&g, 2, 1) == 0);
    CanvasInk ink = {.style = {STY_NORMAL, STY_PLOT, STY_BAD}};
    canvas_dot(&c, 0, 0, 1);           // top-left dot: U+2801
    canvas_line(&c, 2, 0, 2, 3, 2, 0); // left column of the second cell: U+2847
    canvas_blit(&c, &g, 0, 0, &ink);
    ENSURE_STR(grid_at(&g, 0, 0)->g, "⠁");
    ENSURE_STR(grid_at(&g, 1, 0)->g, "⡇");
    ENSURE(grid_at(&g, 1, 0)->style == STY_BAD);
    // far-away and non-finite lines are clipped, not drawn wild
    canvas_clear(&c);
    canvas_line_f(&c, -1e9, 1.5, 1e9, 1.5, 1, 0);
    canvas_line_f(&c, NAN, 0, 1, 1, 1, 0);
    canvas_line_f(&c, -1e300, -1e300, 1e300, 1e300, 1, 0); // lands somewhere sane or nowhere
    canvas_line_f(&c, 1e300, 0, INFINITY, 0, 1, 0);
    grid_clear(&g);
    canvas_blit(&c, &g, 0, 0, &ink);
    ENSURE_CONTAINS(grid_at(&g, 0, 0)->g, "\xe2\xa0"); // braille (U+28xx) or untouched
    canvas_clear(&c);
    canvas_line_f(&c, -1e9, 1.5, 1e9, 1.5, 1, 0);
    grid_clear(&g);
    canvas_blit(&c, &g, 0, 0, &ink);
    ENSURE_STR(grid_at(&g, 0, 0)->g, "⠒"); // the row y = 1 across both cells
    ENSURE_STR(grid_at(&g, 1, 0)->g, "⠒");
    canvas_fini(&c);
    grid_fini(&g);
}

static void test_canvas_ascii(void) {
    Canvas c;
    ENSURE(canvas_init(&c, 3, 1, false) == 0);
    ENSURE(canvas_height(&c) == 3);
    canvas_dot(&c, 0, 0, 1);           // top: '
    canvas_dot(&c, 1, 2, 1);           // bottom: .
    canvas_line(&c, 2, 0, 2, 2, 2, 0); // all three: |
    Grid g;
    ENSURE(grid_init(&g, 3, 1) == 0);
    CanvasInk ink = {.style = {STY_NORMAL, STY_PLOT, STY_PLOT}};
    canvas_blit(&c, &g, 0, 0, &ink);
    char row[32];
    grid_row_text(&g, 0, row, sizeof row);
    ENSURE_STR(row, "'.|");
    ink.ascii[2] = 'O'; // a layer with its own character
    canvas_blit(&c, &g, 0, 0, &ink);
    grid_row_text(&g, 0, row, sizeof row);
    ENSURE_STR(row, "'.O");
    canvas_fini(&c);
    grid_fini(&g);
}

// --- whole screens ----------------------------------------------------------------------------

// a hovering drone: the default config with the reference at the initial state
static void hover_config(Config *cfg) {
    cfg_defaults(cfg);
    cfg->sim.initial.s[ST_ZQ] = 5.0;
    cfg->sim.initial.s[ST_L] = 1.0;
    cfg->sim.ref = (Reference){.x = 0.0, .z = 5.0, .l = 1.0};
    snprintf(cfg->path, sizeof cfg->path, "config.yaml");
}

// the gains into cfg's file, as the app's saver does
static int save_gains(void *user, const PidGains gains[LOOP_COUNT], char *err, size_t errsz) {
    const Config *c = user;
    return cfg_save_gains(c->path, gains, err, errsz);
}

// a network hash and a scenario name for the next setups (NULL: the config's)
static const char *setup_sha, *setup_scn;

// what the app hands the dashboard for cfg (one at a time: the next call replaces it)
static const DashSetup *setup_of(const Config *cfg) {
    static DashSetup ds;
    ds = (DashSetup){.settings = cfg->dash,
                     .params = cfg->sim.params,
                     .tension_max = cfg->sim.safety.tension_max,
                     .config_path = cfg->path,
                     .scenario_name = cfg->scenario_name,
                     .save_gains = save_gains,
                     .save_user = (void *)cfg};
    memcpy(ds.gains, cfg->sim.gains, sizeof ds.gains);
    ds.model_sha256 = setup_sha;
    if (setup_scn != NULL) {
        ds.scenario_name = setup_scn;
    }
    return &ds;
}

// publish a snapshot of a Sim initialised from cfg
static void publish_sim(Channel *ch, const Config *cfg, void (*tweak)(Snapshot *)) {
    static Sim sim;
    ENSURE(sim_init(&sim, &cfg->sim) == 0);
    Snapshot *s = chan_back(ch);
    memset(s, 0, sizeof *s);
    s->seq = 1;
    s->t = sim_time(&sim);
    s->dt = sim.def.dt;
    s->s = sim.s;
    s->u = sim.u;
    s->q = sim.q;
    s->ref = s->ref0 = sim.ref;
    for (int k = 0; k < LOOP_COUNT; k++) {
        s->gains[k] = sim.def.gains[k];
    }
    ctrl_observe(&sim.ctrl, &s->ctrl);
    s->speed = 1.0;
    s->rtf = 1.0;
    s->hist_dt = SNAP_HIST_DT;
    for (int k = 0; k < 300; k++) {
        s->hist[k] = (HistSample){.t = 0.02 * k,
                                  .x = (float)(0.001 * k),
                                  .z = 5.0f,
                                  .z_ref = 5.0f,
                                  .q = 4.905f,
                                  .l = 1.0f,
                                  .l_ref = 1.0f};
    }
    s->hist_count = 300;
    if (tweak) {
        tweak(s);
    }
    chan_publish(ch);
}

static bool screen_has(const Grid *g, const char *needle) {
    char row[4096];
    for (int y = 0; y < g->h; y++) {
        grid_row_text(g, y, row, sizeof row);
        if (strstr(row, needle)) {
            return true;
        }
    }
    return false;
}

static void draw_screen(bool unicode, int cols, int rows, void (*tweak)(Snapshot *), Grid *g,
                        Ui *ui) {
    static Config cfg;
    hover_config(&cfg);
    Channel *ch = chan_create();
    publish_sim(ch, &cfg, tweak);
    ui_init(ui, setup_of(&cfg), ch, NULL);
    View v;
    view_init(&v, unicode);
    grid_init(g, cols, rows);
    view_layout(&v, cols, rows);
    view_draw(&v, ui, g);
    view_fini(&v);
    chan_destroy(ch);
    ui->chan = NULL;
}

static Ui the_ui;

static void test_screen_hover(void) {
    Grid g;
    draw_screen(true, 80, 24, NULL, &g, &the_ui);
    ENSURE(screen_has(&g, "RUNNING"));
    ENSURE(screen_has(&g, "TENSION Q   4.91 N  ok") || screen_has(&g, "TENSION Q   4.90 N  ok"));
    ENSURE(screen_has(&g, "x_q     +0.000 m    +0.000  +0.000"));
    ENSURE(screen_has(&g, "GAINS"));
    ENSURE(screen_has(&g, "q quit"));
    ENSURE(screen_has(&g, "config.yaml"));
    ENSURE(screen_has(&g, "SIDE"));
    // every row is exactly as wide as the screen
    char row[4096];
    for (int y = 0; y < g.h; y++) {
        grid_row_text(&g, y, row, sizeof row);
        ENSURE(utf8_width(row) == 80);
    }
    grid_fini(&g);
}

static void test_screen_ascii(void) {
    Grid g;
    draw_screen(false, 100, 30, NULL, &g, &the_ui);
    ENSURE(screen_has(&g, "TENSION"));
    char row[4096];
    for (int y = 0; y < g.h; y++) {
        grid_row_text(&g, y, row, sizeof row);
        for (const char *p = row; *p; p++) {
            ENSURE((unsigned char)*p < 0x80); // nothing but ASCII
        }
    }
    grid_fini(&g);
}

// the row of the screen holding needle, or "" when none does
static void row_with(const Grid *g, const char *needle, char *row, size_t n) {
    for (int y = 0; y < g->h; y++) {
        grid_row_text(g, y, row, n);
        if (strstr(row, needle)) {
            return;
        }
    }
    row[0] = '\0';
}

static void windy(Snapshot *s) {
    s->world.windy = true;
    s->world.wind[0] = 5.0;
    s->world.wind[1] = 0.0;
}

static void test_screen_wind(void) {
    // the wind figure ends the tension title, the side view draws and names the arrow
    Grid g;
    char row[4096];
    draw_screen(true, 80, 24, windy, &g, &the_ui);
    row_with(&g, "TENSION", row, sizeof row);
    ENSURE_CONTAINS(row, "wind 5.0");
    ENSURE(screen_has(&g, "SIDE wind"));
    grid_fini(&g);
    draw_screen(true, 120, 30, windy, &g, &the_ui);
    row_with(&g, "TENSION", row, sizeof row);
    ENSURE_CONTAINS(row, "wind 5.0 m/s  max");
    grid_fini(&g);
    // without wind: the limit as before, no arrow named
    draw_screen(true, 80, 24, NULL, &g, &the_ui);
    row_with(&g, "TENSION", row, sizeof row);
    ENSURE(strstr(row, "wind") == NULL);
    ENSURE(!screen_has(&g, "SIDE wind"));
    grid_fini(&g);
}

static void sensors(Snapshot *s) {
    s->world.noise = true;
    s->world.sensor_delay = 0.02;
    s->world.rotor_tau = 0.03;
}

static void test_screen_sensors(void) {
    Grid g;
    char row[4096];
    // one line, short words at 80 columns, with the events still below it
    draw_screen(true, 80, 24, sensors, &g, &the_ui);
    row_with(&g, "SENSORS", row, sizeof row);
    ENSURE_CONTAINS(row, "noise");
    ENSURE_CONTAINS(row, "delay 20 ms");
    ENSURE_CONTAINS(row, "lag 30 ms");
    ENSURE(screen_has(&g, "EVENTS"));
    for (int y = 0; y < g.h; y++) {
        grid_row_text(&g, y, row, sizeof row);
        ENSURE(utf8_width(row) == 80);
    }
    grid_fini(&g);
    // long words where they fit
    draw_screen(true, 120, 30, sensors, &g, &the_ui);
    ENSURE(screen_has(&g, "measured values are not the truth: sensor noise, sensor delay 20 ms, "
                          "rotor lag 30 ms"));
    grid_fini(&g);
    // none without sensor effects
    draw_screen(true, 80, 24, NULL, &g, &the_ui);
    ENSURE(!screen_has(&g, "SENSORS"));
    grid_fini(&g);
}

static void flown_by_network(Snapshot *s) {
    s->ctrl.net.present = true;
    s->ctrl.name = "nn";
    s->scn_steps = 3;
    s->scn_step = 1;
}

static void test_header_drop_order(void) {
    Grid g;
    char row[4096];
    setup_sha = "8403737a0123456789abcdef";
    // one field too many: the program name goes first, the network hash stays
    setup_scn = "deliver";
    draw_screen(true, 80, 24, flown_by_network, &g, &the_ui);
    grid_row_text(&g, 0, row, sizeof row);
    fprintf(stderr, "  [%s]\n", row);
    ENSURE(strstr(row, "quadtether") == NULL);
    ENSURE_CONTAINS(row, "rtf 1.00x");
    ENSURE_CONTAINS(row, "nn (nn 8403737a)");
    ENSURE_CONTAINS(row, "deliver 2/3");
    grid_fini(&g);
    // a long scenario name: rtf, then speed, then the hash give way; the state stays
    setup_scn = "a-scenario-with-a-very-long-name";
    draw_screen(true, 80, 24, flown_by_network, &g, &the_ui);
    grid_row_text(&g, 0, row, sizeof row);
    fprintf(stderr, "  [%s]\n", row);
    ENSURE(strstr(row, "rtf") == NULL);
    ENSURE(strstr(row, "speed") == NULL);
    ENSURE_CONTAINS(row, "(nn 8403737a)");
    ENSURE_CONTAINS(row, "RUNNING");
    ENSURE_CONTAINS(row, "t 0.000 s");
    ENSURE_CONTAINS(row, "a-scenario-with-a-very-long-name 2/3");
    grid_fini(&g);
    // wide: everything, with the config path
    draw_screen(true, 160, 30, flown_by_network, &g, &the_ui);
    grid_row_text(&g, 0, row, sizeof row);
    ENSURE_CONTAINS(row,
                    " quadtether  t 0.000 s  speed 1x  rtf 1.00x   RUNNING   nn (nn 8403737a)");
    ENSURE_CONTAINS(row, "config.yaml");
    grid_fini(&g);
    setup_sha = setup_scn = NULL;
}

static void test_screen_too_small(void) {
    Grid g;
    draw_screen(true, 60, 20, NULL, &g, &the_ui);
    ENSURE(screen_has(&g, "terminal too small"));
    ENSURE(screen_has(&g, "60 x 20"));
    ENSURE(!screen_has(&g, "TENSION"));
    grid_fini(&g);
}

static void diverge(Snapshot *s) {
    s->status = SIM_DIVERGED;
    snprintf(s->reason, sizeof s->reason, "state became NaN or Inf in the step from t=1.5 s");
}

static void test_screen_diverged(void) {
    Grid g;
    draw_screen(true, 80, 24, diverge, &g, &the_ui);
    ENSURE(screen_has(&g, "DIVERGED"));
    ENSURE(screen_has(&g, "state became NaN or Inf"));
    ENSURE(screen_has(&g, "r resets"));
    grid_fini(&g);
}

static void crash(Snapshot *s) {
    s->status = SIM_CRASHED;
    snprintf(s->reason, sizeof s->reason, "the drone hit the ground at 2.1 m/s at t=3 s");
}

static void safety_abort(Snapshot *s) {
    s->status = SIM_ABORTED;
    snprintf(s->reason, sizeof s->reason, "safety limit violated (safety.action: abort)");
}

// a crash or a safety abort is named as such in the header and the banner, never as a
// failed iteration
static void test_screen_crashed_aborted(void) {
    Grid g;
    draw_screen(true, 80, 24, crash, &g, &the_ui);
    ENSURE(screen_has(&g, " CRASHED  "));                                             // the header
    ENSURE(screen_has(&g, "\u2500 CRASHED \u2500") || screen_has(&g, "- CRASHED -")); // banner
    ENSURE(screen_has(&g, "hit the ground"));
    ENSURE(!screen_has(&g, "ITERATION FAILED"));
    grid_fini(&g);
    draw_screen(false, 100, 30, safety_abort, &g, &the_ui);
    ENSURE(screen_has(&g, " ABORTED  "));
    ENSURE(screen_has(&g, "- ABORTED -"));
    ENSURE(!screen_has(&g, "ITERATION FAILED"));
    grid_fini(&g);
}

// a run far gone: huge and non-finite numbers everywhere must neither hang nor crash
static void absurd(Snapshot *s) {
    s->s.s[ST_XQ] = 1e17;
    s->s.s[ST_ZQ] = -3e300;
    s->s.s[ST_PHI] = NAN;
    s->s.s[ST_L] = INFINITY;
    s->q = -1e308;
    s->u.u[IN_T1] = NAN;
    s->ctrl.row[LOOP_Z].p = 1e200;
    s->hist[3].x = NAN;
    s->hist[4].x = INFINITY;
    s->hist[5].q = 1e30f;
    s->hist[6].z = -1e30f;
    s->status = SIM_DIVERGED;
    s->reason[0] = '\0';
}

static void test_screen_absurd_values(void) {
    Grid g;
    draw_screen(true, 80, 24, absurd, &g, &the_ui);
    ENSURE(screen_has(&g, "DIVERGED"));
    char row[4096];
    for (int y = 0; y < g.h; y++) {
        grid_row_text(&g, y, row, sizeof row);
        ENSURE(utf8_width(row) == 80);
    }
    grid_fini(&g);
    draw_screen(false, 200, 60, absurd, &g, &the_ui);
    ENSURE(screen_has(&g, "DIVERGED"));
    grid_fini(&g);
}

static void slack(Snapshot *s) {
    s->q = -0.5;
    s->paused = true;
}

static void test_screen_slack(void) {
    Grid g;
    draw_screen(true, 80, 24, slack, &g, &the_ui);
    ENSURE(screen_has(&g, "SLACK"));
    ENSURE(screen_has(&g, "PAUSED"));
    grid_fini(&g);
}

static void test_screen_help(void) {
    static Config cfg;
    hover_config(&cfg);
    Channel *ch = chan_create();
    publish_sim(ch, &cfg, NULL);
    Ui *ui = &the_ui;
    ui_init(ui, setup_of(&cfg), ch, NULL);
    ENSURE(ui_key(ui, '?') & UI_REDRAW);
    ENSURE(ui->help);
    View v;
    view_init(&v, true);
    Grid g;
    grid_init(&g, 80, 24);
    view_layout(&v, 80, 24);
    view_draw(&v, ui, &g);
    ENSURE(screen_has(&g, "x reference left 0.5 m"));
    ENSURE(screen_has(&g, "rope longer by 0.1 m"));
    ENSURE(screen_has(&g, "Shift-Tab"));
    ENSURE(screen_has(&g, "save gains in the config"));
    ui_key(ui, 'q'); // any key closes the help, and does nothing else
    ENSURE(!ui->help);
    SimCmd cmds[4];
    ENSURE(chan_drain(ch, cmds, 4) == 0);
    grid_fini(&g);
    view_fini(&v);
    chan_destroy(ch);
}

// --- keys to commands -----------------------------------------------------------------------

static void test_keys_send_commands(void) {
    static Config cfg;
    hover_config(&cfg);
    Channel *ch = chan_create();
    publish_sim(ch, &cfg, NULL);
    Ui *ui = &the_ui;
    ui_init(ui, setup_of(&cfg), ch, NULL);
    SimCmd c[CHAN_QUEUE];

    // three presses of the right arrow: 0.5, 1.0, 1.5, shown at once
    for (int i = 0; i < 3; i++) {
        ui_key(ui, DK_RIGHT);
    }
    ENSURE_NEAR(ui->ref.x, 1.5, 1e-12);
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 3);
    for (int i = 0; i < 3; i++) {
        ENSURE(c[i].kind == CMD_REFERENCE);
        ENSURE_NEAR(c[i].ref.x, 0.5 * (i + 1), 1e-12);
    }
    // a stale snapshot (commands still in flight) does not undo what was asked
    ui_sync(ui);
    ENSURE_NEAR(ui->ref.x, 1.5, 1e-12);

    // rope: clamped at winch.length_max
    for (int i = 0; i < 200; i++) {
        ui_key(ui, ']');
        chan_drain(ch, c, CHAN_QUEUE);
    }
    ENSURE_NEAR(ui->ref.l, cfg.sim.params.length_max, 1e-9);

    // gains: the first selected is x.kp; + multiplies by 1.2, Tab moves on
    ui_key(ui, '+');
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 1);
    ENSURE(c[0].kind == CMD_GAINS && c[0].gains.loop == LOOP_X);
    ENSURE_NEAR(c[0].gains.g.kp, 0.24, 0.0);
    ENSURE_NEAR(c[0].gains.g.kd, 0.35, 0.0); // the rest of the loop as it was
    ui_key(ui, '\t');
    ui_key(ui, '\t'); // x.kd
    ui_key(ui, '0');
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 1);
    ENSURE_NEAR(c[0].gains.g.kd, 0.0, 0.0);
    ENSURE_NEAR(c[0].gains.g.kp, 0.24, 0.0);
    ui_key(ui, DK_BTAB); // back to x.ki, which is 0: + cannot scale it
    ui_key(ui, '+');
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 0);
    ENSURE_CONTAINS(ui->flash, "press Enter");

    // the line editor: invalid input is refused with a message, a number is sent
    ui_key(ui, DK_ENTER);
    ENSURE(ui->editing);
    ui_key(ui, 'x');
    ui_key(ui, DK_ENTER);
    ENSURE(ui->editing);
    ENSURE_CONTAINS(ui->edit_err, "not a number");
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 0);
    ui_key(ui, DK_BACKSPACE);
    ui_key(ui, '0');
    ui_key(ui, '.');
    ui_key(ui, '5');
    ui_key(ui, DK_ENTER);
    ENSURE(!ui->editing);
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 1);
    ENSURE_NEAR(c[0].gains.g.ki, 0.5, 0.0);
    ui_key(ui, DK_ENTER);
    ui_key(ui, '7');
    ui_key(ui, DK_ESC); // cancelled: nothing sent
    ENSURE(!ui->editing);
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 0);

    // pause, step only while paused, speed, reset
    ui_key(ui, '.');
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 0);
    ui_key(ui, ' ');
    ui_key(ui, '.');
    ui_key(ui, '>');
    ui_key(ui, 'r');
    ENSURE(chan_drain(ch, c, CHAN_QUEUE) == 4);
    ENSURE(c[0].kind == CMD_PAUSE && c[0].paused);
    ENSURE(c[1].kind == CMD_STEP);
    ENSURE(c[2].kind == CMD_SPEED);
    ENSURE_NEAR(c[2].speed, 2.0, 0.0);
    ENSURE(c[3].kind == CMD_RESET);
    ENSURE_NEAR(ui->ref.x, 0.0, 0.0); // back to the config's references
    ENSURE(ui->paused);

    // f without a renderer says so in the event list
    ui_key(ui, 'f');
    ENSURE(ui_log_get(ui, 0) != NULL);
    ENSURE_CONTAINS(ui_log_get(ui, 0)->text, "renderer not built");

    // a full queue is reported, not blocked on
    for (int i = 0; i < CHAN_QUEUE; i++) {
        ui_key(ui, 'k');
    }
    double z = ui->ref.z;
    ui_key(ui, 'k');
    ENSURE_NEAR(ui->ref.z, z, 0.0); // refused: the shown value stays what the sim will get
    ENSURE_CONTAINS(ui->flash, "key ignored");

    ENSURE(ui_key(ui, 'q') & UI_QUIT);
    ENSURE(ui_key(ui, DK_CTRL_C) & UI_QUIT);
    chan_destroy(ch);
}

static char tmp_config[256];

static bool copy_file(const char *from, const char *to) {
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    bool ok = a && b;
    char buf[4096];
    size_t n;
    while (ok && (n = fread(buf, 1, sizeof buf, a)) > 0) {
        ok = fwrite(buf, 1, n, b) == n;
    }
    if (a) {
        fclose(a);
    }
    if (b) {
        ok = fclose(b) == 0 && ok;
    }
    return ok;
}

static void test_save_waits_for_the_sim(void) {
    const char *src = getenv("QT_CONFIG_YAML");
    if (src == NULL) {
        SKIP("QT_CONFIG_YAML not set");
    }
    snprintf(tmp_config, sizeof tmp_config, "/tmp/qt-test-save-%d.yaml", (int)getpid());
    ENSURE(copy_file(src, tmp_config));
    static Config cfg;
    char err[512];
    cfg_defaults(&cfg);
    ENSURE(cfg_load(&cfg, tmp_config, err, sizeof err) == 0);
    ENSURE(cfg_finish(&cfg, err, sizeof err) == 0);
    Channel *ch = chan_create();
    publish_sim(ch, &cfg, NULL);
    Ui *ui = &the_ui;
    ui_init(ui, setup_of(&cfg), ch, NULL);
    ui_key(ui, '+'); // x.kp 0.2 -> 0.24, not yet applied
    ui_key(ui, 's');
    ui_sync(ui);
    ENSURE(ui->save_pending); // the snapshot does not have the new gain yet

    // the sim applies the command and publishes
    SimCmd c[4];
    ENSURE(chan_drain(ch, c, 4) == 1);
    Snapshot *s = chan_back(ch);
    chan_latest(ch, s);
    s->gains[LOOP_X] = c[0].gains.g;
    s->cmd_seq = c[0].seq;
    chan_publish(ch);
    ui_sync(ui);
    ENSURE(!ui->save_pending);
    ENSURE_CONTAINS(ui_log_get(ui, 0)->text, "gains saved");

    Config back;
    cfg_defaults(&back);
    ENSURE(cfg_load(&back, tmp_config, err, sizeof err) == 0);
    ENSURE_NEAR(back.sim.gains[LOOP_X].kp, 0.24, 0.0);
    ENSURE_NEAR(back.sim.gains[LOOP_Z].kp, cfg.sim.gains[LOOP_Z].kp, 0.0);
    unlink(tmp_config);
    chan_destroy(ch);
}

static void test_events_listed(void) {
    static Config cfg;
    hover_config(&cfg);
    Channel *ch = chan_create();
    publish_sim(ch, &cfg, NULL);
    Ui *ui = &the_ui;
    ui_init(ui, setup_of(&cfg), ch, NULL);

    // two events, the second still open
    Snapshot *s = chan_back(ch);
    chan_latest(ch, s);
    s->event_count = 2;
    s->nevents = 2;
    s->events[0] = (Event){.kind = EV_SLACK, .t0 = 1.0, .t1 = 1.1, .peak = -0.3};
    s->events[1] = (Event){.kind = EV_SATURATION, .t0 = 2.0, .t1 = 2.0, .peak = 8, .open = true};
    chan_publish(ch);
    ui_sync(ui);
    ENSURE(ui->log_count == 2);
    ENSURE(ui_log_get(ui, 0)->ev.kind == EV_SATURATION);
    ENSURE(ui_log_get(ui, 0)->ev.open);

    // the open one closes: the entry follows, nothing is added
    s = chan_back(ch);
    chan_latest(ch, s);
    s->events[1].open = false;
    s->events[1].t1 = 2.5;
    chan_publish(ch);
    ui_sync(ui);
    ENSURE(ui->log_count == 2);
    ENSURE(!ui_log_get(ui, 0)->ev.open);
    ENSURE_NEAR(ui_log_get(ui, 0)->ev.t1, 2.5, 0.0);

    // a reset starts the core's count again
    s = chan_back(ch);
    chan_latest(ch, s);
    s->epoch = 1;
    s->event_count = 1;
    s->nevents = 1;
    s->events[0] = (Event){.kind = EV_LENGTH_LIMIT, .t0 = 0.5, .t1 = 0.5, .peak = 0.2};
    chan_publish(ch);
    ui_sync(ui);
    ENSURE(ui->log_count == 4);
    ENSURE(ui_log_get(ui, 0)->ev.kind == EV_LENGTH_LIMIT);
    ENSURE_CONTAINS(ui_log_get(ui, 1)->text, "reset");
    chan_destroy(ch);
}

// a recorder that only counts, standing in for the renderer
typedef struct {
    int starts, stops;
    bool fail;
} FakeRec;

static int fake_start(void *user, char *err, size_t errsz) {
    FakeRec *f = user;
    if (f->fail) {
        snprintf(err, errsz, "frames: cannot create the folder");
        return -1;
    }
    f->starts++;
    return 0;
}

static void fake_stop(void *user) {
    ((FakeRec *)user)->stops++;
}

static void fake_stats(void *user, long *frames, long *dropped) {
    (void)user;
    *frames = 12;
    *dropped = 1;
}

static void test_recording(void) {
    static Config cfg;
    hover_config(&cfg);
    Channel *ch = chan_create();
    publish_sim(ch, &cfg, NULL);
    FakeRec f = {0};
    DashRecorder rec = {fake_start, fake_stop, fake_stats, &f};
    Ui *ui = &the_ui;
    ui_init(ui, setup_of(&cfg), ch, &rec);
    ui_key(ui, 'f');
    ENSURE(ui->recording && f.starts == 1);
    ui_sync(ui);
    View v;
    view_init(&v, true);
    Grid g;
    grid_init(&g, 100, 30);
    view_layout(&v, 100, 30);
    view_draw(&v, ui, &g);
    ENSURE(screen_has(&g, "REC 12 fr 1 drop"));
    ui_key(ui, 'f');
    ENSURE(!ui->recording && f.stops == 1);
    ENSURE_CONTAINS(ui_log_get(ui, 0)->text, "recording stopped: 12 frames, 1 dropped");
    view_draw(&v, ui, &g);
    ENSURE(!screen_has(&g, "REC"));
    // a failed start is reported, nothing is recording
    f.fail = true;
    ui_key(ui, 'f');
    ENSURE(!ui->recording);
    ENSURE_CONTAINS(ui_log_get(ui, 0)->text, "cannot create the folder");
    // quitting while recording stops it
    f.fail = false;
    ui_key(ui, 'f');
    ui_stop_recording(ui);
    ENSURE(f.stops == 2);
    grid_fini(&g);
    view_fini(&v);
    chan_destroy(ch);
}

static const TestCase cases[] = {
    {"fixed", test_fixed},
    {"compact", test_compact},
    {"round_sig", test_round_sig},
    {"speed_text", test_speed_text},
    {"path_tail", test_path_tail},
    {"parse_gain", test_parse_gain},
    {"unicode_choice", test_unicode_choice},
    {"key_table", test_key_table},
    {"speed_ladder", test_speed_ladder},
    {"ref_move", test_ref_move},
    {"layout_sizes", test_layout_sizes},
    {"grid_text", test_grid_text},
    {"canvas_braille", test_canvas_braille},
    {"canvas_ascii", test_canvas_ascii},
    {"screen_hover", test_screen_hover},
    {"screen_ascii", test_screen_ascii},
    {"screen_too_small", test_screen_too_small},
    {"screen_diverged", test_screen_diverged},
    {"screen_crashed_aborted", test_screen_crashed_aborted},
    {"screen_slack", test_screen_slack},
    {"screen_wind", test_screen_wind},
    {"screen_sensors", test_screen_sensors},
    {"header_drop_order", test_header_drop_order},
    {"screen_absurd_values", test_screen_absurd_values},
    {"screen_help", test_screen_help},
    {"keys_send_commands", test_keys_send_commands},
    {"save_waits_for_the_sim", test_save_waits_for_the_sim},
    {"events_listed", test_events_listed},
    {"recording", test_recording},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
