#include "pid.h"

void pid_init(Pid *pid, const PidGains *g) {
    *pid = (Pid){.g = *g};
}

void pid_reset(Pid *pid) {
    pid->iterm = 0.0;
    pid->dterm = 0.0;
    pid->primed = false;
    pid->last = (PidTerms){0};
}

void pid_set_gains(Pid *pid, const PidGains *g) {
    pid->g = *g;
    if (g->ki == 0.0) {
        pid->iterm = 0.0;
    }
}

double pid_update(Pid *pid, double ref, double meas, double meas_rate, double dt) {
    const PidGains *g = &pid->g;
    double e = ref - meas;

    // derivative of the error without the reference: -d(meas)/dt, optionally low-passed
    double draw = -g->kd * meas_rate;
    if (g->tf > 0.0 && pid->primed) {
        pid->dterm += dt / (g->tf + dt) * (draw - pid->dterm);
    } else {
        pid->dterm = draw;
    }
    pid->primed = true;

    double p = g->kp * e;
    double u = p + pid->iterm + pid->dterm;

    // anti-windup, seed §3.3: no integration while the output is beyond a bound and the
    // error would drive it further out
    bool frozen = (u > g->out_max && e > 0.0) || (u < g->out_min && e < 0.0);
    bool saturated = u > g->out_max || u < g->out_min;
    double out = u > g->out_max ? g->out_max : (u < g->out_min ? g->out_min : u);

    pid->last = (PidTerms){
        .ref = ref,
        .meas = meas,
        .p = p,
        .i = pid->iterm,
        .d = pid->dterm,
        .out = out,
        .saturated = saturated,
        .frozen = frozen,
    };
    if (!frozen) {
        pid->iterm += g->ki * e * dt;
    }
    return out;
}
