// The terminal: every curses set-up and tear-down call lives in term.c, the only file of
// quadtether that includes curses. Keys come out as ui.h's DK_* codes, a Grid goes in.
// Main thread only (curses is not thread-safe).
#pragma once

#include <stdbool.h>
#include <stddef.h>

#include "grid.h"

typedef struct Term Term;

// take over the terminal on stdin/stdout: locale, curses, keys, colours (none when NO_COLOR is
// set or the terminal has none). *unicode says whether braille and box drawing may be used.
// Returns NULL with a message in err when the terminal cannot be used (no TERM, unknown, or
// without cursor addressing); the terminal is left as it was.
Term *term_open(bool *unicode, char *err, size_t errsz);

// give the terminal back as it was; safe to call with NULL.
void term_close(Term *t);

// the next key, waiting at most timeout_ms (0: do not wait); DK_NONE when there is none,
// DK_RESIZE after the terminal changed size.
int term_key(Term *t, int timeout_ms);

// the terminal's size in cells
void term_size(Term *t, int *cols, int *rows);

// show g; only rows that changed since the last call are sent, all of them when full.
void term_draw(Term *t, const Grid *g, bool full);
