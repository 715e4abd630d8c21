// wide-character curses (ncursesw) for UTF-8 output; only this file needs the X/Open names
#define _XOPEN_SOURCE_EXTENDED 1
#include "term.h"

#include <langinfo.h>
#include <locale.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <curses.h>

#include "fmt.h"
#include "ui.h"

struct Term {
    SCREEN *scr;
    bool color;
    attr_t attr[STY_COUNT]; // what each style looks like here
    Grid prev;              // what the terminal shows, to send only the rows that changed
};

// colour pairs, one per style that has a colour
enum {
    PAIR_GOOD = 1,
    PAIR_WARN,
    PAIR_BAD,
    PAIR_REF,
    PAIR_PLOT,
    PAIR_PLOTREF,
    PAIR_QUAD,
    PAIR_LOAD,
};

static void set_styles(Term *t) {
    attr_t *a = t->attr;
    // monochrome: every meaning is also in the text, attributes only make it easier to see
    a[STY_NORMAL] = A_NORMAL;
    a[STY_DIM] = A_DIM;
    a[STY_BOLD] = A_BOLD;
    a[STY_TITLE] = A_BOLD | A_UNDERLINE;
    a[STY_BAR] = A_REVERSE;
    a[STY_SEL] = A_REVERSE | A_BOLD;
    a[STY_GOOD] = A_NORMAL;
    a[STY_WARN] = A_BOLD;
    a[STY_BAD] = A_BOLD | A_UNDERLINE;
    a[STY_ALERT] = A_REVERSE | A_BOLD;
    a[STY_REF] = A_BOLD;
    a[STY_PLOT] = A_BOLD;
    a[STY_PLOTREF] = A_DIM;
    a[STY_KEY] = A_BOLD;
    a[STY_QUAD] = A_BOLD;
    a[STY_LOAD] = A_BOLD;
    if (!t->color) {
        return;
    }
    short bg = -1;
    if (use_default_colors() != OK) {
        bg = COLOR_BLACK;
    }
    init_pair(PAIR_GOOD, COLOR_GREEN, bg);
    init_pair(PAIR_WARN, COLOR_YELLOW, bg);
    init_pair(PAIR_BAD, COLOR_RED, bg);
    init_pair(PAIR_REF, COLOR_MAGENTA, bg);
    init_pair(PAIR_PLOT, COLOR_CYAN, bg);
    init_pair(PAIR_PLOTREF, COLOR_YELLOW, bg);
    init_pair(PAIR_QUAD, COLOR_CYAN, bg);
    init_pair(PAIR_LOAD, COLOR_YELLOW, bg);
    a[STY_GOOD] = COLOR_PAIR(PAIR_GOOD);
    a[STY_WARN] = A_BOLD | COLOR_PAIR(PAIR_WARN);
    a[STY_BAD] = A_BOLD | COLOR_PAIR(PAIR_BAD);
    a[STY_ALERT] = A_REVERSE | A_BOLD | COLOR_PAIR(PAIR_BAD);
    a[STY_REF] = A_BOLD | COLOR_PAIR(PAIR_REF);
    a[STY_PLOT] = COLOR_PAIR(PAIR_PLOT);
    a[STY_PLOTREF] = COLOR_PAIR(PAIR_PLOTREF);
    a[STY_QUAD] = A_BOLD | COLOR_PAIR(PAIR_QUAD);
    a[STY_LOAD] = A_BOLD | COLOR_PAIR(PAIR_LOAD);
}

Term *term_open(bool *unicode, char *err, size_t errsz) {
    // the user's locale for the character set, but C numbers: a gain saved as "0,24" would
    // not be YAML's number
    setlocale(LC_ALL, "");
    setlocale(LC_NUMERIC, "C");
    *unicode = fmt_unicode_ok(nl_langinfo(CODESET), getenv("TERM"));

    Term *t = calloc(1, sizeof *t);
    if (t == NULL) {
        snprintf(err, errsz, "out of memory");
        return NULL;
    }
    // newterm, unlike initscr, returns NULL instead of exiting when the terminal is unusable
    t->scr = newterm(NULL, stdout, stdin);
    if (t->scr == NULL) {
        const char *term = getenv("TERM");
        snprintf(err, errsz, "cannot use the terminal (TERM=%s)", term ? term : "(unset)");
        free(t);
        return NULL;
    }
    set_term(t->scr);
    // a terminal that cannot move the cursor (TERM=dumb, say) would only scroll garbage
    const char *cup = tigetstr("cup");
    if (cup == NULL || cup == (const char *)-1) {
        const char *term = getenv("TERM");
        endwin();
        delscreen(t->scr);
        free(t);
        snprintf(err, errsz, "the terminal (TERM=%s) cannot move the cursor", term ? term : "");
        return NULL;
    }
    cbreak();
    noecho();
    nonl();
    keypad(stdscr, TRUE);
    intrflush(stdscr, FALSE);
    set_escdelay(25);
    curs_set(0);
    const char *nc = getenv("NO_COLOR");
    t->color = has_colors() && (nc == NULL || nc[0] == '\0');
    if (t->color) {
        start_color();
    }
    set_styles(t);
    return t;
}

void term_close(Term *t) {
    if (t == NULL) {
        return;
    }
    curs_set(1);
    endwin();
    delscreen(t->scr);
    grid_fini(&t->prev);
    free(t);
}

int term_key(Term *t, int timeout_ms) {
    (void)t;
    timeout(timeout_ms);
    int c = getch();
    switch (c) {
    case ERR:
        return DK_NONE;
    case KEY_LEFT:
        return DK_LEFT;
    case KEY_RIGHT:
        return DK_RIGHT;
    case KEY_UP:
        return DK_UP;
    case KEY_DOWN:
        return DK_DOWN;
    case KEY_PPAGE:
        return DK_PGUP;
    case KEY_NPAGE:
        return DK_PGDN;
    case KEY_BTAB:
        return DK_BTAB;
    case KEY_ENTER:
    case '\r':
    case '\n':
        return DK_ENTER;
    case KEY_BACKSPACE:
    case 127:
    case 8:
        return DK_BACKSPACE;
    case 27:
        return DK_ESC;
    case 3:
        return DK_CTRL_C;
    case KEY_RESIZE:
        return DK_RESIZE;
    default:
        return c >= 0 && c < 0x100 ? c : DK_NONE - 1; // other function keys: unbound
    }
}

void term_size(Term *t, int *cols, int *rows) {
    (void)t;
    int y, x;
    getmaxyx(stdscr, y, x);
    *cols = x;
    *rows = y;
}

static bool row_same(const Grid *a, const Grid *b, int y) {
    const Cell *ra = &a->cells[(size_t)y * (size_t)a->w];
    const Cell *rb = &b->cells[(size_t)y * (size_t)b->w];
    for (int x = 0; x < a->w; x++) {
        if (ra[x].style != rb[x].style || strcmp(ra[x].g, rb[x].g) != 0) {
            return false;
        }
    }
    return true;
}

void term_draw(Term *t, const Grid *g, bool full) {
    int cols, rows;
    term_size(t, &cols, &rows);
    if (t->prev.w != g->w || t->prev.h != g->h) {
        if (grid_resize(&t->prev, g->w, g->h) != 0) {
            grid_fini(&t->prev);
        }
        full = true;
    }
    if (full) {
        clearok(stdscr, TRUE);
    }
    char buf[1024];
    for (int y = 0; y < g->h && y < rows; y++) {
        if (!full && t->prev.cells != NULL && row_same(g, &t->prev, y)) {
            continue;
        }
        // runs of one style go out as one string
        const Cell *row = &g->cells[(size_t)y * (size_t)g->w];
        int x = 0, w = g->w < cols ? g->w : cols;
        while (x < w) {
            int st = row[x].style, x0 = x;
            size_t n = 0;
            while (x < w && row[x].style == st && n + 5 < sizeof buf) {
                size_t l = strlen(row[x].g);
                memcpy(buf + n, row[x].g, l);
                n += l;
                x++;
            }
            buf[n] = '\0';
            attrset(t->attr[st]);
            // the last cell of the screen cannot be written without scrolling: curses
            // reports an error but draws it
            mvaddstr(y, x0, buf);
        }
    }
    attrset(A_NORMAL);
    if (t->prev.cells != NULL) {
        memcpy(t->prev.cells, g->cells, sizeof *g->cells * (size_t)g->w * (size_t)g->h);
    }
    wnoutrefresh(stdscr);
    doupdate();
}
