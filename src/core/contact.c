#include "contact.h"

#include <math.h>
#include <stdio.h>

#include "safety.h"
#include "sim_internal.h"

bool contact_quad_ground(Sim *sim, double t) {
    const Params *p = &sim->p;
    State *s = &sim->s;
    double floor_z = p->ground_z + p->gear;
    if (!p->ground || s->s[ST_ZQ] > floor_z) {
        sim->landed = false;
        return true;
    }
    double speed = -s->s[ST_ZQD];
    if (speed > p->crash_speed) {
        char what[128];
        snprintf(what, sizeof what,
                 "the drone hit the ground at %.3g m/s (world.crash_speed %.3g m/s)", speed,
                 p->crash_speed);
        sim_stop(sim, SIM_CRASHED, EV_CRASH, speed, what, s);
        return false;
    }
    if (!sim->landed && speed > 0.0) {
        event_pulse(&sim->log, EV_LANDED, t, speed);
    }
    // resting on its gear: level and still; lifting off needs thrust
    s->s[ST_ZQ] = floor_z;
    s->s[ST_TH] = 0.0;
    s->s[ST_THD] = 0.0;
    if (sim->tether == TETHER_TAUT) {
        dyn_quad_velocity_set(s, 0.0, fmax(s->s[ST_ZQD], 0.0));
        dyn_payload_to_x(s, sim->x + X_XP);
    } else {
        s->s[ST_XQD] = 0.0;
        s->s[ST_ZQD] = fmax(s->s[ST_ZQD], 0.0);
    }
    sim->landed = true;
    return true;
}

// the payload at the ground: it stops there (inelastic) and rests; the rope goes slack
static void payload_ground(Sim *sim, double t) {
    const Params *p = &sim->p;
    double *pay = sim->x + X_XP;
    if (!p->ground) {
        return;
    }
    if (sim->tether == TETHER_RESTING) {
        pay[1] = p->ground_z;
        pay[3] = 0.0;
        return;
    }
    if (pay[1] >= p->ground_z) {
        return;
    }
    double speed = sqrt(pay[2] * pay[2] + pay[3] * pay[3]);
    if (!sim->released) {
        event_pulse(&sim->log, EV_TOUCHDOWN, t, speed);
        if (sim->stats.touchdown_speed < 0.0) {
            sim->stats.touchdown_speed = speed;
            sim->stats.touchdown_x = pay[0];
        }
        sim->touchdown_now = speed;
        safety_check_contact(sim, t);
    }
    pay[1] = p->ground_z;
    pay[3] = 0.0;
    sim->tether = TETHER_RESTING;
    sim->r = dyn_line_from_payload(&sim->s, pay, &sim->rdot);
}

// a slack rope straight again snaps taut
static void snap(Sim *sim, double t) {
    double *pay = sim->x + X_XP;
    if (!(sim->tether != TETHER_TAUT && sim->r >= sim->s.s[ST_L])) {
        return;
    }
    bool taut;
    double j = dyn_snap(&sim->p, &sim->s, pay, &taut);
    if (j > 0.0) {
        event_pulse(&sim->log, EV_SNAP, t, j);
    }
    sim->r = sim->s.s[ST_L];
    if (taut) {
        sim->tether = TETHER_TAUT;
        dyn_payload_to_x(&sim->s, pay);
    }
}

bool contact_resolve(Sim *sim, double t, double vx_before) {
    double *pay = sim->x + X_XP;
    // the payload on the taut rope, or where its flight took it
    if (sim->tether == TETHER_TAUT) {
        // the step's end state's trig, kept for the controller and the next step (sim.h)
        const QtTrig *tr = qt_trig(&sim->trig, sim->s.s[ST_TH], sim->s.s[ST_PHI]);
        dyn_payload_to_x_sc(&sim->s, tr->sph, tr->cph, pay);
        sim->r = sim->s.s[ST_L];
        sim->rdot = sim->s.s[ST_LD];
    } else {
        if (sim->tether == TETHER_RESTING && vx_before * pay[2] < 0.0) {
            pay[2] = 0.0; // friction stops the slide; it does not reverse it
        }
        sim->r = dyn_line_from_payload(&sim->s, pay, &sim->rdot);
    }

    if (!contact_quad_ground(sim, t)) {
        return false;
    }
    payload_ground(sim, t);
    if (sim->tether != TETHER_TAUT) {
        sim->r = dyn_line_from_payload(&sim->s, pay, &sim->rdot);
    }
    snap(sim, t);
    return true;
}
