#include "scenario.h"

#include <stddef.h>

double scn_min_jerk(double s) {
    if (s <= 0.0) {
        return 0.0;
    }
    if (s >= 1.0) {
        return 1.0;
    }
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

void scn_start(ScnPlayer *pl, double t, const Reference *ref) {
    *pl = (ScnPlayer){.step = 0, .t_start = t, .from = *ref, .started = false};
}

static void blend(const ScnStep *st, const Reference *from, double s, Reference *ref) {
    double b = scn_min_jerk(s);
    double f[3] = {from->x, from->z, from->l}, out[3];
    for (int i = 0; i < 3; i++) {
        out[i] = st->has[i] ? f[i] + (st->target[i] - f[i]) * b : f[i];
    }
    *ref = (Reference){.x = out[0], .z = out[1], .l = out[2]};
}

const ScnStep *scn_advance(ScnPlayer *pl, const Scenario *sc, double t, bool touchdown,
                           Reference *ref) {
    const ScnStep *started = NULL;
    // a loop, because several short steps can end within one call
    while (pl->step < sc->nsteps) {
        const ScnStep *st = &sc->steps[pl->step];
        if (!pl->started) {
            pl->started = true;
            started = st;
        }
        double s = st->duration > 0.0 ? (t - pl->t_start) / st->duration : 1.0;
        bool cut = st->until == SCN_UNTIL_TOUCHDOWN && touchdown;
        if (cut) {
            // stop where the references are now, with some slack so the package stays down
            blend(st, &pl->from, s, ref);
            if (st->has[2]) {
                ref->l += sc->touchdown_slack;
            }
        } else if (s < 1.0) {
            blend(st, &pl->from, s, ref);
            return started;
        } else {
            blend(st, &pl->from, 1.0, ref);
        }
        // the step is over: the next starts from here, at its scheduled time (or now if cut)
        pl->t_start = cut ? t : pl->t_start + st->duration;
        pl->from = *ref;
        pl->step++;
        pl->started = false;
        if (started != NULL) {
            return started; // one step's actions at a time; the next call starts the next
        }
    }
    return started;
}

double scn_duration(const Scenario *sc) {
    double d = 0.0;
    for (int k = 0; k < sc->nsteps; k++) {
        d += sc->steps[k].duration;
    }
    return d;
}
