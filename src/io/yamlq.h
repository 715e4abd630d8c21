// Text as a YAML double-quoted scalar, for the files the project writes that its YAML reader
// reads back (the effective config, session files). libc only.
#pragma once

#include <stddef.h>
#include <stdio.h>

// the len bytes of text onto f between double quotes: '"' and '\' escaped, newline, tab and
// carriage return as \n, \t and \r, any other control byte as \xHH; the rest as they are
void io_yaml_quoted(FILE *f, const char *text, size_t len);
