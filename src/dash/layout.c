#include "layout.h"

static int clampi(int v, int lo, int hi) {
    return v < lo ? lo : (v > hi ? hi : v);
}

Layout layout_compute(int cols, int rows) {
    return layout_compute_note(cols, rows, false);
}

Layout layout_compute_note(int cols, int rows, bool note) {
    Layout l = {.cols = cols, .rows = rows};
    if (cols < LAYOUT_MIN_COLS || rows < LAYOUT_MIN_ROWS) {
        l.too_small = true;
        return l;
    }
    l.header = (Rect){0, 0, cols, 1};
    l.footer = (Rect){0, rows - 1, cols, 1};

    // top band: states on the left, a separator column, tension and actuators on the right
    l.state = (Rect){0, 1, LAYOUT_STATE_W, 6};
    l.tension = (Rect){LAYOUT_STATE_W + 1, 1, cols - LAYOUT_STATE_W - 1, 6};
    l.gains = (Rect){0, 7, cols, 6};

    // what is left: plots and side view, then events; 9 + 1 rows at 24, the events get the
    // first extra rows, then a third of the rest
    int rest = rows - 14;
    int extra = rest - 10;
    int ev = 1 + (extra < 3 ? extra : 3) + (extra > 3 ? (extra - 3) / 3 : 0);
    ev = clampi(ev, 1, 12);
    int nh = note ? 1 : 0;
    int mid = rest - ev - nh;
    int side_w = clampi(cols * 3 / 10, 24, 72);
    l.plots = (Rect){0, 13, cols - side_w - 1, mid};
    l.side = (Rect){cols - side_w, 13, side_w, mid};
    l.note = (Rect){0, 13 + mid, cols, nh};
    l.events = (Rect){0, 13 + mid + nh, cols, ev};

    // 2 x 3 plots, the left column takes the odd column
    int lw = (l.plots.w + 1) / 2, rw = l.plots.w - lw - 1;
    int y = l.plots.y;
    for (int r = 0; r < 3; r++) {
        int h = mid / 3 + (r < mid % 3 ? 1 : 0);
        l.plot[r] = (Rect){0, y, lw, h};
        l.plot[3 + r] = (Rect){lw + 1, y, rw, h};
        y += h;
    }
    return l;
}
