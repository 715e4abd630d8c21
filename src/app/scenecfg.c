#include "scenecfg.h"

#include <math.h>
#include <stdio.h>

#include "core/dynamics.h"

SceneDesc scenecfg_desc(const Config *cfg) {
    const SimDef *d = &cfg->sim;
    SceneDesc desc = {
        .width = cfg->render.width,
        .height = cfg->render.height,
        .fps = cfg->render.fps,
        .camera = cfg->render.camera,
        .hud = cfg->render.hud,
        .plot = cfg->render.plot,
        .trail = cfg->render.trail,
        .tension_max = d->safety.tension_max,
        .params = d->params,
        .initial = d->initial,
        .ref = d->ref,
        .ground_z = d->params.ground ? d->params.ground_z : 0.0,
        .has_target = d->target_x != d->pad_x,
        .target_x = d->target_x,
    };
    const Disturb *dist = &d->disturb;
    desc.windy =
        dist->wind[0] != 0.0 || dist->wind[1] != 0.0 || dist->ngusts > 0 || dist->turb_sigma > 0.0;
    desc.gusts = dist->ngusts > 0;
    desc.plot_wind = cfg->render.plot_wind == PLOT_WIND_ON ||
                     (cfg->render.plot_wind == PLOT_WIND_AUTO && desc.windy);
    double v0[2];
    dyn_payload(&d->initial, desc.pay0, v0);
    // the box of every reference the schedule will fly, the package hanging under it
    Reference r = d->ref;
    double *f = desc.fit;
    f[0] = f[1] = r.x;
    f[2] = f[3] = r.z;
    for (int k = -1; k < d->scenario.nsteps; k++) {
        if (k >= 0) {
            const ScnStep *st = &d->scenario.steps[k];
            r.x = st->has[0] ? st->target[0] : r.x;
            r.z = st->has[1] ? st->target[1] : r.z;
            r.l = st->has[2] ? st->target[2] : r.l;
        }
        f[0] = fmin(f[0], r.x);
        f[1] = fmax(f[1], r.x);
        f[2] = fmin(f[2], fmax(r.z - r.l, desc.ground_z));
        f[3] = fmax(f[3], r.z);
    }
    if (desc.has_target) {
        f[0] = fmin(f[0], desc.target_x);
        f[1] = fmax(f[1], desc.target_x);
    }
    if (cfg->net != NULL) {
        snprintf(desc.model_sha256, sizeof desc.model_sha256, "%s", cfg->nn_info.sha256);
    }
    return desc;
}
