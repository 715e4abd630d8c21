// Helpers the config module's files share: one error formatter, reading a whole file with
// one clear message, and showing a value's text on one line.
#pragma once

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

// format into err (n bytes) and return -1, so `return cfg_errf(...)` reports and fails.
int cfg_errf(char *err, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

// open path for reading, refusing a folder ("is a directory"); NULL with the error in err.
FILE *cfg_open_read(const char *path, char *err, size_t n);

// the bytes of path in a new NUL-terminated buffer (free() it), the length in *len; NULL
// with "PATH: what" in err.
char *cfg_read_all(const char *path, size_t *len, char *err, size_t n);

// parse text as a whole finite number into *v: true when all of text is one. Underflow is a
// number (a subnormal, or 0 below the smallest: the nearest double, as any YAML reader takes
// it); overflow to an infinity is not.
bool cfg_parse_double(const char *text, double *v);

// true when text (len bytes) is well-formed UTF-8, as every YAML file must be
bool cfg_utf8_valid(const char *text, size_t len);

// text as it may appear inside one line of a message: control characters escaped (\n, \t,
// \xNN, and every byte from 0x80 when text is not UTF-8), a NUL shown as \0 up to len bytes, cut
// with "..." when longer than buf.
void cfg_show(const char *text, size_t len, char *buf, size_t n);

// path collapsed lexically in place, as a reader would write it: empty and "." parts go, a
// "dir/.." pair goes ("./scenarios/../controllers/x.onnx" is "controllers/x.onnx"); a leading
// "/" stays ("/.." is "/"), leading ".." parts of a relative path stay, nothing left is "." (""
// stays ""). It names the same file unless a dir it drops is a symlink or missing: see
// cfg_same_file.
void cfg_path_tidy(char *path);

// true when a and b both exist and are the same file (device and inode)
bool cfg_same_file(const char *a, const char *b);
