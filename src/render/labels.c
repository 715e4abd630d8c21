#include "labels.h"

#include <math.h>
#include <stddef.h>

bool label_overlap(const LabelBox *a, const LabelBox *b) {
    return a->x0 < b->x1 && b->x0 < a->x1 && a->y0 < b->y1 && b->y0 < a->y1;
}

LabelBox label_candidate(float ax, float ay, float w, float h, float gx, float gy, int k) {
    // offsets of the label's centre in units of (half width + gap, half height + gap)
    static const float dir[8][2] = {{1, -1}, {1, 1}, {-1, -1}, {-1, 1},
                                    {0, -1}, {0, 1}, {1, 0},   {-1, 0}};
    int d = k % 8;
    float far = k >= 8 ? 2.0f : 1.0f;
    float cx = ax + dir[d][0] * (0.5f * w + far * gx);
    float cy = ay + dir[d][1] * (0.5f * h + far * gy);
    return (LabelBox){cx - 0.5f * w, cy - 0.5f * h, cx + 0.5f * w, cy + 0.5f * h};
}

// the area a shares with b [px^2]
static float shared_area(const LabelBox *a, const LabelBox *b) {
    float w = fminf(a->x1, b->x1) - fmaxf(a->x0, b->x0);
    float h = fminf(a->y1, b->y1) - fmaxf(a->y0, b->y0);
    return w > 0.0f && h > 0.0f ? w * h : 0.0f;
}

bool label_place(float ax, float ay, float w, float h, float gx, float gy, const LabelBox *avoid,
                 int n, const LabelBox *bounds, LabelBox *out) {
    float best = INFINITY;
    for (int k = 0; k < LABEL_CANDIDATES; k++) {
        LabelBox c = label_candidate(ax, ay, w, h, gx, gy, k);
        // what lies outside the frame counts as covered
        float cost = 0.0f;
        if (bounds != NULL) {
            cost += w * h - shared_area(&c, bounds);
        }
        for (int i = 0; i < n; i++) {
            cost += shared_area(&c, &avoid[i]);
        }
        bool inside = bounds == NULL || (c.x0 >= bounds->x0 && c.y0 >= bounds->y0 &&
                                         c.x1 <= bounds->x1 && c.y1 <= bounds->y1);
        bool free_ = inside;
        for (int i = 0; i < n && free_; i++) {
            free_ = !label_overlap(&c, &avoid[i]);
        }
        if (free_) {
            *out = c;
            return true;
        }
        if (cost < best) {
            best = cost;
            *out = c;
        }
    }
    return false;
}
