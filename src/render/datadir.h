// Where the shaders and the font atlas live: --data-dir, else $QUADTETHER_DATA, else the
// source tree when the program runs from its build tree, else the installed data folder.
#pragma once

#include <stddef.h>

// find the data folder into out. opt is the --data-dir value (NULL when not given).
// A folder named explicitly (option or variable) must hold shaders/scene.vert.glsl.
// Returns 0, or -1 with the reason in err.
int datadir_find(const char *opt, char *out, size_t n, char *err, size_t errsz);
