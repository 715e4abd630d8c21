// The label placer (render/labels.c): over random layouts a placed label never overlaps a
// box it was told to avoid nor leaves the frame, the same layout gives the same spot, the
// first free candidate is the one kept, and a label with no free spot reports so.
#include <stdint.h>
#include <stdio.h>

#include "../harness.h"
#include "render/labels.h"

// a small deterministic generator for the layouts
static uint64_t lcg_state = 0x853C49E6748FEA9Bull;

static float rnd(float lo, float hi) {
    lcg_state = lcg_state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * (float)(lcg_state >> 40) / (float)(1ull << 24);
}

static LabelBox rnd_box(float W, float H, float maxw, float maxh) {
    float x = rnd(0.0f, W), y = rnd(0.0f, H);
    return (LabelBox){x, y, x + rnd(2.0f, maxw), y + rnd(2.0f, maxh)};
}

static bool inside(const LabelBox *b, const LabelBox *frame) {
    return b->x0 >= frame->x0 && b->y0 >= frame->y0 && b->x1 <= frame->x1 && b->y1 <= frame->y1;
}

static void test_random_layouts(void) {
    const float W = 1280.0f, H = 720.0f;
    LabelBox frame = {0.0f, 0.0f, W, H};
    int placed = 0, trials = 4000;
    for (int t = 0; t < trials; t++) {
        // a drone, a package, a rope's boxes and a few labels: 1 to 24 boxes
        LabelBox avoid[32];
        int n = 1 + (int)rnd(0.0f, 24.0f);
        for (int i = 0; i < n; i++) {
            avoid[i] = rnd_box(W, H, 160.0f, 90.0f);
        }
        float ax = rnd(0.0f, W), ay = rnd(0.0f, H), w = rnd(10.0f, 80.0f), h = rnd(8.0f, 20.0f);
        float gx = rnd(0.0f, 30.0f), gy = rnd(0.0f, 30.0f);
        LabelBox out, again;
        bool ok = label_place(ax, ay, w, h, gx, gy, avoid, n, &frame, &out);
        // deterministic
        bool ok2 = label_place(ax, ay, w, h, gx, gy, avoid, n, &frame, &again);
        ENSURE(ok == ok2 && out.x0 == again.x0 && out.y0 == again.y0);
        ENSURE_NEAR(out.x1 - out.x0, w, 1e-3);
        ENSURE_NEAR(out.y1 - out.y0, h, 1e-3);
        if (ok) {
            placed++;
            ENSURE(inside(&out, &frame));
            for (int i = 0; i < n; i++) {
                if (label_overlap(&out, &avoid[i])) {
                    fprintf(stderr, "  trial %d: the label overlaps box %d\n", t, i);
                }
                ENSURE(!label_overlap(&out, &avoid[i]));
            }
            // and it is the first free candidate
            for (int k = 0; k < LABEL_CANDIDATES; k++) {
                LabelBox c = label_candidate(ax, ay, w, h, gx, gy, k);
                bool free_ = inside(&c, &frame);
                for (int i = 0; i < n && free_; i++) {
                    free_ = !label_overlap(&c, &avoid[i]);
                }
                if (free_) {
                    ENSURE(c.x0 == out.x0 && c.y0 == out.y0);
                    break;
                }
            }
        } else {
            // no candidate is free
            for (int k = 0; k < LABEL_CANDIDATES; k++) {
                LabelBox c = label_candidate(ax, ay, w, h, gx, gy, k);
                bool free_ = inside(&c, &frame);
                for (int i = 0; i < n && free_; i++) {
                    free_ = !label_overlap(&c, &avoid[i]);
                }
                ENSURE(!free_);
            }
        }
    }
    fprintf(stderr, "  %d of %d random layouts had a free spot\n", placed, trials);
    ENSURE(placed > trials / 2); // the candidates are not all crowded out
}

// labels placed one after the other, each avoiding the ones before: never on each other
static void test_labels_avoid_each_other(void) {
    LabelBox frame = {0.0f, 0.0f, 640.0f, 360.0f};
    for (int t = 0; t < 500; t++) {
        LabelBox boxes[16];
        int n = 0;
        boxes[n++] = rnd_box(640.0f, 360.0f, 60.0f, 40.0f); // the drone
        float ax = rnd(100.0f, 540.0f), ay = rnd(60.0f, 300.0f);
        for (int k = 0; k < 3; k++) {
            LabelBox out;
            if (label_place(ax + 5.0f * (float)k, ay, 40.0f, 14.0f, 8.0f, 4.0f, boxes, n, &frame,
                            &out)) {
                for (int i = 0; i < n; i++) {
                    ENSURE(!label_overlap(&out, &boxes[i]));
                }
            }
            boxes[n++] = out;
        }
    }
}

// the placements the scene relies on: right of the anchor first, then around it
static void test_candidate_order(void) {
    LabelBox c0 = label_candidate(100.0f, 100.0f, 40.0f, 10.0f, 5.0f, 3.0f, 0);
    ENSURE_NEAR(c0.x0, 105.0, 1e-4); // above right
    ENSURE_NEAR(c0.y1, 97.0, 1e-4);
    LabelBox c4 = label_candidate(100.0f, 100.0f, 40.0f, 10.0f, 5.0f, 3.0f, 4);
    ENSURE_NEAR(0.5 * (c4.x0 + c4.x1), 100.0, 1e-4); // straight above
    ENSURE_NEAR(c4.y1, 97.0, 1e-4);
    LabelBox far = label_candidate(100.0f, 100.0f, 40.0f, 10.0f, 5.0f, 3.0f, 8);
    ENSURE_NEAR(far.x0, 110.0, 1e-4); // twice as far out
    // an anchor inside an obstacle that covers every candidate: refused, least covered kept
    LabelBox wall = {0.0f, 0.0f, 1000.0f, 1000.0f}, out;
    ENSURE(!label_place(100.0f, 100.0f, 40.0f, 10.0f, 5.0f, 3.0f, &wall, 1, NULL, &out));
    // touching edges do not overlap
    LabelBox a = {0, 0, 10, 10}, b = {10, 0, 20, 10};
    ENSURE(!label_overlap(&a, &b));
}

static const TestCase cases[] = {
    {"random_layouts", test_random_layouts},
    {"labels_avoid_each_other", test_labels_avoid_each_other},
    {"candidate_order", test_candidate_order},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
