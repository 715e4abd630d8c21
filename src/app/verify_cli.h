// The words of a verify-net property on the command line (--box, --at, --require), taken out
// of argv before the other options are parsed: for verify-net and export.
#pragma once

#include "verify/property.h"

// move every --box, --at and --require of argv (as "--opt TEXT" or "--opt=TEXT") into w and
// every other argument into rest (at least argc + 1 entries), *nrest of them. Returns 0, or 2
// after a one-line message (a value missing, too many).
int verify_cli_words(int argc, char **argv, VerifyWords *w, char **rest, int *nrest);

// parse w against spec into p; prints the one-line error and returns 2 on failure
int verify_cli_property(const NnSpec *spec, const VerifyWords *w, VerifyProperty *p);
