// Text for the dashboard: numbers that fit a column, speeds, paths, parsing typed
// gains. Pure functions, no curses; unit-tested in tests/dash/test_fmt.c.
#pragma once

#include <stdbool.h>
#include <stddef.h>

// v right-aligned in exactly width columns with at most decimals digits after the point
// (fewer when it does not fit, then an exponent, then '#'s); plus adds '+' to v >= 0.
void fmt_fixed(char *buf, size_t n, double v, int width, int decimals, bool plus);

// v in at most width columns with about four significant digits ("0.35", "25", "1.2e-05")
void fmt_compact(char *buf, size_t n, double v, int width);

// v rounded to digits significant digits (0 stays 0)
double fmt_round_sig(double v, int digits);

// a requested speed: "0.1x", "1x", "10x", "max" (SPEED_MAX)
void fmt_speed(char *buf, size_t n, double speed);

// a measured real-time factor: "0.98x", "12.3x", "4210x"
void fmt_rtf(char *buf, size_t n, double rtf);

// path in at most width columns, keeping its end ("…/dir/config.yaml"; "..." without unicode)
void fmt_path_tail(char *buf, size_t n, const char *path, int width, bool unicode);

// parse a typed gain: a finite number >= 0 and <= 1e9, spaces around allowed. Returns 0 with
// *out set, or -1 with the reason in err.
int fmt_parse_gain(const char *text, double *out, char *err, size_t errsz);

// can braille and box-drawing characters be shown? codeset from nl_langinfo(CODESET),
// term from $TERM (NULL = unset)
bool fmt_unicode_ok(const char *codeset, const char *term);
