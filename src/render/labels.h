// Placing a label next to its anchor where it covers nothing that matters: a few candidate
// spots around the anchor are tried in a fixed order and the first free one is kept, so the
// same layout always gives the same placement. Pure geometry, pixels, y down; no GL.
#pragma once

#include <stdbool.h>

// an axis-aligned box [px]
typedef struct {
    float x0, y0, x1, y1;
} LabelBox;

#define LABEL_CANDIDATES 16 // spots tried around an anchor

// whether a and b share any area (touching edges do not count)
bool label_overlap(const LabelBox *a, const LabelBox *b);

// the box of a w x h label [px] at candidate k (0 .. LABEL_CANDIDATES-1) around the anchor
// (ax, ay), gx across and gy up or down [px] clear of it: above right, below right, above
// left, below left, above, below, right, left, then the same twice as far out
LabelBox label_candidate(float ax, float ay, float w, float h, float gx, float gy, int k);

// place a w x h label near (ax, ay): the first candidate inside bounds (NULL: anywhere) that
// overlaps none of the n boxes in avoid. Returns true with it in *out; when every candidate
// collides, false with the one covering the least area (the first of equals) in *out.
bool label_place(float ax, float ay, float w, float h, float gx, float gy, const LabelBox *avoid,
                 int n, const LabelBox *bounds, LabelBox *out);
