#include "capture.h"

#include <ctype.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

// v as a float; beyond float's range it becomes an infinity (a plain cast would be undefined)
static float to_float(double v) {
    if (v > FLT_MAX) {
        return INFINITY;
    }
    if (v < -FLT_MAX) {
        return -INFINITY;
    }
    return (float)v;
}

HistSample snap_sample(const Sim *sim) {
    CtrlView cv;
    ctrl_observe(&sim->ctrl, &cv);
    double p[2], v[2];
    sim_payload(sim, p, v);
    const double *w = sim->wind; // set between steps for the step from t
    const double *s = sim->s.s;
    return (HistSample){
        .t = sim_time(sim),
        .x = to_float(s[ST_XQ]),
        .x_ref = to_float(sim->ref.x),
        .z = to_float(s[ST_ZQ]),
        .z_ref = to_float(sim->ref.z),
        .theta = to_float(s[ST_TH]),
        .theta_ref = to_float(cv.pitch_ref),
        .phi = to_float(s[ST_PHI]),
        .q = to_float(sim->q),
        .l = to_float(s[ST_L]),
        .l_ref = to_float(sim->ref.l),
        .xp = to_float(p[0]),
        .zp = to_float(p[1]),
        .wx = to_float(w[0]),
        .wz = to_float(w[1]),
    };
}

// the disturbances of sim at its current time, as a viewer shows them
// the shield: whether it watches and who flies, the primary's name in capitals ("NN", "PID")
// and, while the fallback flies, ">" and the fallback's ("NN>PID", "NN>HOLD")
static SnapShield snap_shield(const Sim *sim, const CtrlView *v) {
    const Shield *sh = &sim->shield;
    SnapShield out = {
        .can = sh->ok, .on = sh->on, .shielded = sh->shielded, .interventions = sh->interventions};
    if (!sh->on) {
        return out;
    }
    char prim[16];
    const char *name = v->name != NULL ? v->name : "?";
    size_t i = 0;
    for (; name[i] != '\0' && i + 1 < sizeof prim; i++) {
        prim[i] = (char)toupper((unsigned char)name[i]);
    }
    prim[i] = '\0';
    if (sh->shielded) {
        snprintf(out.who, sizeof out.who, "%s>%s", prim,
                 sim->def.shield.fallback == SHIELD_FALLBACK_HOLD ? "HOLD" : "PID");
    } else {
        snprintf(out.who, sizeof out.who, "%s", prim);
    }
    return out;
}

static SnapWorld snap_world(const Sim *sim) {
    const Disturb *d = &sim->def.disturb;
    double t = sim_time(sim);
    SnapWorld w = {
        .windy = d->wind[0] != 0.0 || d->wind[1] != 0.0 || d->ngusts > 0 || d->turb_sigma > 0.0,
        .ngusts = d->ngusts,
        .gust = wind_gust_active(d, t),
        .gust_next = -1.0,
        .noise = sim->noisy || d->noise_q > 0.0,
        .sensor_delay = d->sensor_delay,
        .act_delay = d->actuator_delay,
        .rotor_tau = sim->p.rotor_tau,
    };
    w.wind[0] = sim->wind[0];
    w.wind[1] = sim->wind[1];
    if (w.gust >= 0) {
        const Gust *g = &d->gusts[w.gust];
        w.gust_peak[0] = g->vx;
        w.gust_peak[1] = g->vz;
        w.gust_left = g->t0 + g->duration - t;
    }
    int next = wind_gust_next(d, t);
    if (next >= 0) {
        w.gust_next = d->gusts[next].t0;
    }
    return w;
}

void snap_history_init(SnapHistory *h, double interval, double dt) {
    h->interval = interval;
    h->every = (long)fmax(1.0, round(interval / dt));
    h->count = 0;
}

void snap_history_clear(SnapHistory *h) {
    h->count = 0;
}

void snap_history_push(SnapHistory *h, const Sim *sim) {
    h->ring[h->count % SNAP_HISTORY] = snap_sample(sim);
    h->count++;
}

void snap_history_step(SnapHistory *h, const Sim *sim) {
    if (sim->step % h->every == 0) {
        snap_history_push(h, sim);
    }
}

void snap_capture(Snapshot *out, const Sim *sim, const SnapHistory *h) {
    out->t = sim_time(sim);
    out->step = sim->step;
    out->dt = sim->def.dt;
    out->s = sim->s;
    out->u = sim->u;
    out->q = sim->q;
    out->ref = sim->ref;
    out->ref0 = sim->def.ref;
    memcpy(out->gains, sim->def.gains, sizeof out->gains);
    ctrl_observe(&sim->ctrl, &out->ctrl);
    out->saturated = sim->saturated;
    out->status = sim->status;
    snprintf(out->reason, sizeof out->reason, "%s", sim->reason);
    double vel[2];
    sim_payload(sim, out->pay, vel);
    out->pay[2] = vel[0];
    out->pay[3] = vel[1];
    out->tether = sim->tether;
    out->landed = sim->landed;
    out->released = sim->released;
    out->package[0] = sim->package[0];
    out->package[1] = sim->package[1];
    out->scn_step = sim->player.step;
    out->scn_steps = sim->def.scenario.nsteps;
    out->manual = sim->manual;
    out->hold = sim->hold;
    out->now = snap_sample(sim);
    out->world = snap_world(sim);
    out->shield = snap_shield(sim, &out->ctrl);

    // the latest events, oldest first
    unsigned long count = sim->log.count;
    int n = count < SNAP_EVENTS ? (int)count : SNAP_EVENTS;
    out->event_count = count;
    out->nevents = n;
    for (int i = 0; i < n; i++) {
        out->events[i] = *sim_event(sim, count - (unsigned long)n + (unsigned long)i);
    }

    out->hist_dt = h != NULL ? h->interval : 0.0;
    out->hist_count = h != NULL ? h->count : 0;
    if (h != NULL) {
        memcpy(out->hist, h->ring, sizeof out->hist);
    }
}

SimStatus snap_advance(Sim *sim, double t_end) {
    long total = sim_steps_total(sim);
    while (sim->status == SIM_OK && sim->step < total &&
           (double)(sim->step + 1) * sim->def.dt <= t_end) {
        sim_step(sim);
    }
    return sim->status;
}
