#include "dash.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "grid.h"
#include "term.h"
#include "ui.h"
#include "view.h"

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

// size the view and the grid to the terminal
static int relayout(Term *t, View *v, Grid *g) {
    int cols, rows;
    term_size(t, &cols, &rows);
    if (grid_resize(g, cols, rows) != 0 || view_layout(v, cols, rows) != 0) {
        return -1;
    }
    return 0;
}

int dash_run(const DashArgs *a, char *err, size_t errsz) {
    Ui *ui = malloc(sizeof *ui);
    if (ui == NULL) {
        snprintf(err, errsz, "out of memory");
        return DASH_ERR_RUNTIME;
    }
    bool unicode = false;
    Term *t = term_open(&unicode, err, errsz);
    if (t == NULL) {
        free(ui);
        return DASH_ERR_TERMINAL;
    }
    ui_init(ui, a->setup, a->chan, a->rec);
    View view;
    view_init(&view, unicode);
    Grid grid = {0};
    int rc = 0;
    if (relayout(t, &view, &grid) != 0) {
        snprintf(err, errsz, "out of memory");
        rc = DASH_ERR_RUNTIME;
    }

    // the screen is drawn every period, and at once after keys
    double period = 1.0 / a->setup->settings.refresh_hz;
    double next = now_s();
    bool full = true;
    while (rc == 0 && *a->quit == 0) {
        double now = now_s();
        int wait_ms = next > now ? (int)ceil((next - now) * 1000.0) : 0;
        int key = term_key(t, wait_ms);
        unsigned flags = 0;
        bool resized = false;
        ui->now = now_s();
        // a burst of keys (a paste, key repeat) is handled before drawing once
        while (key != DK_NONE && !(flags & UI_QUIT)) {
            if (key == DK_RESIZE) {
                resized = true;
            } else {
                flags |= ui_key(ui, key);
            }
            key = term_key(t, 0);
        }
        if (flags & UI_QUIT) {
            break;
        }
        if (resized) {
            if (relayout(t, &view, &grid) != 0) {
                snprintf(err, errsz, "out of memory");
                rc = DASH_ERR_RUNTIME;
                break;
            }
            full = true;
        }
        now = now_s();
        bool due = now >= next;
        if (due) {
            next += period;
            if (next < now) {
                next = now + period; // late: no catching up
            }
        }
        if (due || flags || resized) {
            ui->now = now;
            ui_sync(ui);
            view_draw(&view, ui, &grid);
            term_draw(t, &grid, full);
            full = false;
        }
    }

    ui_stop_recording(ui);
    term_close(t);
    grid_fini(&grid);
    view_fini(&view);
    free(ui);
    return rc;
}
