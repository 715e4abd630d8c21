#include "report.h"

#include <math.h>
#include <string.h>

#include "core/dynamics.h"
#include "io/json.h"

#define RAD2DEG (180.0 / QT_PI)

void report_csv_header(FILE *f, const Sim *sim) {
    fputs("t", f);
    for (int i = 0; i < ST_COUNT; i++) {
        fprintf(f, ",%s", state_names[i]);
    }
    fputs(",Q", f);
    for (int i = 0; i < IN_COUNT; i++) {
        fprintf(f, ",%s", input_names[i]);
    }
    fputs(",x_ref,z_ref,l_ref,x_p,z_p,xdot_p,zdot_p,r,tether,landed,wind_x,wind_z,"
          "T1_act,T2_act,T3_act,T4_act,saturated",
          f);
    for (int j = 0; sim->def.nn.net != NULL && j < sim->def.nn.nout; j++) {
        fprintf(f, ",nn_%d", j);
    }
    fputc('\n', f);
}

void report_csv_row(FILE *f, const Sim *sim) {
    double pos[2], vel[2];
    sim_payload(sim, pos, vel);
    fprintf(f, "%.17g", sim_time(sim));
    for (int i = 0; i < ST_COUNT; i++) {
        fprintf(f, ",%.17g", sim->s.s[i]);
    }
    fprintf(f, ",%.17g", sim->q);
    for (int i = 0; i < IN_COUNT; i++) {
        fprintf(f, ",%.17g", sim->u.u[i]);
    }
    // tether: 0 taut, 1 free (slack, payload in the air), 2 resting on the ground
    fprintf(f, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,%.17g,%.17g", sim->ref.x,
            sim->ref.z, sim->ref.l, pos[0], pos[1], vel[0], vel[1], sim->r, (int)sim->tether,
            sim->landed ? 1 : 0, sim->wind[0], sim->wind[1]);
    bool lag = sim->p.rotor_tau > 0.0;
    for (int i = 0; i < 4; i++) {
        fprintf(f, ",%.17g", lag ? sim->x[X_T1 + i] : sim->u.u[IN_T1 + i]);
    }
    fprintf(f, ",%d", sim->saturated ? 1 : 0);
    if (sim->def.nn.net != NULL) {
        // the network's raw outputs, nan while the cascade flies instead
        const double *y = sim_network_outputs(sim);
        for (int j = 0; j < sim->def.nn.nout; j++) {
            if (y != NULL && !isnan(y[j])) {
                fprintf(f, ",%.17g", y[j]);
            } else {
                fputs(",nan", f);
            }
        }
    }
    fputc('\n', f);
}

// the name of what set e off ("" for none)
static const char *event_cause(const Event *e) {
    return e->cause >= 0 && e->cause < EV_KIND_COUNT ? event_info[e->cause].name : "";
}

// the shield has watched in this run (configured on, or toggled on at some time)
static bool shield_watched(const Sim *sim) {
    return sim->def.shield.enabled || sim->shield.on || sim->shield.checks > 0;
}

void report_events_csv(FILE *f, const Sim *sim) {
    // with the shield, a seventh column names the rule a shield event was predicted to break
    bool cause = shield_watched(sim);
    fputs(cause ? "kind,severity,start,end,peak,unit,cause\n"
                : "kind,severity,start,end,peak,unit\n",
          f);
    unsigned long n = sim->log.count;
    for (unsigned long seq = n > SIM_EVENT_CAP ? n - SIM_EVENT_CAP : 0; seq < n; seq++) {
        const Event *e = sim_event(sim, seq);
        fprintf(f, "%s,%s,%.17g,%.17g,%.17g,%s", event_info[e->kind].name,
                event_severity_names[event_info[e->kind].severity], e->t0, e->t1, e->peak,
                event_info[e->kind].unit);
        if (cause) {
            fprintf(f, ",%s", event_cause(e));
        }
        fputc('\n', f);
    }
}

// the share of the time the shield watched that the primary flew (1 before any time)
static double shield_share(const Shield *sh) {
    double all = sh->t_primary + sh->t_fallback;
    return all > 0.0 ? sh->t_primary / all : 1.0;
}

// an angle state is shown in degrees
static bool is_angle(int i) {
    return i == ST_TH || i == ST_THD || i == ST_PHI || i == ST_PHID;
}

static const char *const state_units[ST_COUNT] = {
    "m", "m", "deg", "m/s", "m/s", "deg/s", "m", "deg", "m/s", "deg/s",
};

void report_summary_text(FILE *f, const Sim *sim, const ReportInfo *info) {
    const SimStats *st = &sim->stats;
    const SimDef *d = &sim->def;
    fprintf(f, "%s%s%s: %s controller, %.6g s simulated (%ld steps of %g s) in %.3f s wall",
            info->config, info->scenario[0] ? " + " : "", info->scenario,
            ctrl_type_names[sim->def.controller], sim_time(sim), sim->step, d->dt, info->wall);
    if (info->wall > 0) {
        fprintf(f, " (%.3g steps/s)", (double)sim->step / info->wall);
    }
    fputc('\n', f);
    if (info->name[0]) {
        fprintf(f, "scenario    %s: %s\n", info->name, info->description);
    }
    if (d->scenario.nsteps > 0) {
        int done = sim->player.step;
        fprintf(f, "            step %d of %d%s%s\n", done < d->scenario.nsteps ? done + 1 : done,
                d->scenario.nsteps, done >= d->scenario.nsteps ? " (done)" : "",
                sim->hold ? ", safety hold" : "");
    }
    if (info->nn != NULL && sim->def.nn.net != NULL) {
        fprintf(f, "network     %s (%s, sha256 %s), %s at the end\n", info->model,
                nn_format_name(info->nn->format), info->nn->sha256,
                sim_network_outputs(sim) ? "flying" : "handed to the cascade");
    }
    if (sim->status != SIM_OK) {
        fprintf(f, "status      %s: %s\n", sim_status_info[sim->status].name, sim->reason);
    }
    fputs("final      ", f);
    for (int i = 0; i < ST_COUNT; i++) {
        double v = is_angle(i) ? sim->s.s[i] * RAD2DEG : sim->s.s[i];
        fprintf(f, " %s=%.4f %s", state_names[i], v, state_units[i]);
        if (i == ST_THD) {
            fputs("\n           ", f);
        }
    }
    fputc('\n', f);
    fprintf(f, "reference   x=%.4f m  z=%.4f m  l=%.4f m\n", sim->ref.x, sim->ref.z, sim->ref.l);
    fprintf(f, "tension     min %.4f N  max %.4f N  (hover m_p g = %.4f N, limit %.4g N)\n",
            st->q_min, st->q_max, d->params.m_p * d->params.g, d->safety.tension_max);
    if (st->touchdown_speed >= 0.0) {
        fprintf(f, "payload     touched down at x = %.3f m (target %.3f m) at %.3f m/s%s\n",
                st->touchdown_x, d->target_x, st->touchdown_speed,
                sim->released ? ", released" : "");
    }
    fprintf(f, "swing       max |phi| %.3f deg\n", st->phi_absmax * RAD2DEG);
    fprintf(f, "saturation  %.4f s with an actuator at a limit\n", st->sat_time);
    fputs("settling   ", f);
    for (int k = 0; k < LOOP_COUNT; k++) {
        if (st->settled[k]) {
            fprintf(f, " %s %.3f s", loop_names[k], st->settle[k]);
        } else {
            fprintf(f, " %s not settled", loop_names[k]);
        }
        fputc(k + 1 < LOOP_COUNT ? ',' : '\n', f);
    }
    fputs("            (bands: x 5 cm, z 2 cm, theta 1 deg, phi 2 deg, l 2 cm)\n", f);
    fprintf(f, "slack       %lu event%s\n", st->slack_count, st->slack_count == 1 ? "" : "s");
    if (shield_watched(sim)) {
        const Shield *sh = &sim->shield;
        const ShieldDef *sd = &d->shield;
        fprintf(f,
                "shield      %s, fallback %s, horizon %g s at margin %g: the primary flew %.1f %% "
                "of the time, %lu intervention%s, %lu checks%s\n",
                sh->on ? "on" : "off", shield_fallback_names[sd->fallback], sd->horizon, sd->margin,
                100.0 * shield_share(sh), sh->interventions, sh->interventions == 1 ? "" : "s",
                sh->checks, sh->shielded ? ", the fallback flies at the end" : "");
    }
    unsigned long nviol = 0;
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        nviol += event_info[k].severity == SEV_VIOLATION ? sim->log.per_kind[k] : 0;
    }
    fprintf(f, "safety      %lu violation%s", nviol, nviol == 1 ? "" : "s");
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        if (event_info[k].severity == SEV_VIOLATION && sim->log.per_kind[k] > 0) {
            fprintf(f, "; %s x%lu, worst %.4g %s", event_info[k].name, sim->log.per_kind[k],
                    sim->log.worst[k], event_info[k].unit);
        }
    }
    fputc('\n', f);

    unsigned long n = sim->log.count;
    fprintf(f, "events      %lu\n", n);
    unsigned long first = n > SIM_EVENT_CAP ? n - SIM_EVENT_CAP : 0;
    unsigned long shown = 0;
    for (unsigned long seq = first; seq < n && shown < 40; seq++, shown++) {
        const Event *e = sim_event(sim, seq);
        fprintf(f, "  %-16s %10.4f - %-10.4f s  peak %.6g %s%s%s%s%s\n", event_info[e->kind].name,
                e->t0, e->t1, e->peak, event_info[e->kind].unit, e->cause >= 0 ? "  cause " : "",
                event_cause(e),
                event_info[e->kind].severity == SEV_VIOLATION ? "  [violation]" : "",
                e->open ? "  (still on at the end)" : "");
    }
    if (n - first > shown) {
        fprintf(f, "  ... %lu more\n", n - first - shown);
    }
}

static void json_string(FILE *f, const char *s) {
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            fprintf(f, "\\%c", c);
        } else if (c < 0x20) {
            fprintf(f, "\\u%04x", c);
        } else {
            fputc(c, f);
        }
    }
    fputc('"', f);
}

void report_summary_json(FILE *f, const Sim *sim, const ReportInfo *info) {
    const SimStats *st = &sim->stats;
    fputs("{\"config\":", f);
    json_string(f, info->config);
    fputs(",\"scenario\":", f);
    json_string(f, info->name);
    fputs(",\"scenario_file\":", f);
    json_string(f, info->scenario);
    fprintf(f, ",\"controller\":\"%s\",\"status\":\"%s\",\"reason\":",
            ctrl_type_names[sim->def.controller], sim_status_info[sim->status].name);
    json_string(f, sim->reason);
    if (info->nn != NULL && sim->def.nn.net != NULL) {
        const NnSpec *nn = &sim->def.nn;
        fputs(",\"network\":{\"model\":", f);
        json_string(f, info->model);
        fprintf(f, ",\"model_sha256\":\"%s\",\"format\":\"%s\",\"inputs\":[", info->nn->sha256,
                nn_format_name(info->nn->format));
        for (int i = 0; i < nn->nin; i++) {
            fprintf(f, "%s\"%s\"", i ? "," : "", nn_signal_names[nn->in[i]]);
        }
        fputs("],\"outputs\":[", f);
        for (int j = 0; j < nn->nout; j++) {
            fprintf(f, "%s\"%s\"", j ? "," : "", nn_output_names[nn->out[j]]);
        }
        fputs("],\"period\":", f);
        io_json_num(f, IO_JSON_EXACT, nn->period > 0.0 ? nn->period : sim->def.control_dt);
        fprintf(f, ",\"flying_at_end\":%s}", sim_network_outputs(sim) ? "true" : "false");
    }
    fputs(",\"t\":", f);
    io_json_num(f, IO_JSON_EXACT, sim_time(sim));
    fprintf(f, ",\"steps\":%ld,\"dt\":", sim->step);
    io_json_num(f, IO_JSON_EXACT, sim->def.dt);
    fputs(",\"wall_s\":", f);
    io_json_num(f, IO_JSON_EXACT, info->wall);
    fputs(",\"final\":{", f);
    for (int i = 0; i < ST_COUNT; i++) {
        fprintf(f, "%s\"%s\":", i ? "," : "", state_names[i]);
        io_json_num(f, IO_JSON_EXACT, sim->s.s[i]);
    }
    fputs("},\"reference\":{\"x\":", f);
    io_json_num(f, IO_JSON_EXACT, sim->ref.x);
    fputs(",\"z\":", f);
    io_json_num(f, IO_JSON_EXACT, sim->ref.z);
    fputs(",\"l\":", f);
    io_json_num(f, IO_JSON_EXACT, sim->ref.l);
    fputs("},\"tension\":{\"min\":", f);
    io_json_num(f, IO_JSON_EXACT, st->q_min);
    fputs(",\"max\":", f);
    io_json_num(f, IO_JSON_EXACT, st->q_max);
    fputs(",\"limit\":", f);
    io_json_num(f, IO_JSON_EXACT, sim->def.safety.tension_max);
    fputs("},\"phi_absmax_deg\":", f);
    io_json_num(f, IO_JSON_EXACT, st->phi_absmax * RAD2DEG);
    fputs(",\"saturation_s\":", f);
    io_json_num(f, IO_JSON_EXACT, st->sat_time);
    fputs(",\"settling_s\":{", f);
    for (int k = 0; k < LOOP_COUNT; k++) {
        fprintf(f, "%s\"%s\":", k ? "," : "", loop_names[k]);
        if (st->settled[k]) {
            io_json_num(f, IO_JSON_EXACT, st->settle[k]);
        } else {
            fputs("null", f);
        }
    }
    fputs("},\"touchdown\":", f);
    if (st->touchdown_speed >= 0.0) {
        fputs("{\"x\":", f);
        io_json_num(f, IO_JSON_EXACT, st->touchdown_x);
        fputs(",\"speed\":", f);
        io_json_num(f, IO_JSON_EXACT, st->touchdown_speed);
        fputs(",\"target_x\":", f);
        io_json_num(f, IO_JSON_EXACT, sim->def.target_x);
        fprintf(f, ",\"released\":%s}", sim->released ? "true" : "false");
    } else {
        fputs("null", f);
    }
    fprintf(f, ",\"scenario_step\":%d,\"scenario_steps\":%d,\"hold\":%s,\"landed\":%s",
            sim->player.step, sim->def.scenario.nsteps, sim->hold ? "true" : "false",
            sim->landed ? "true" : "false");
    fputs(",\"safety\":{", f);
    bool first = true;
    unsigned long nviol = 0;
    for (int k = 0; k < EV_KIND_COUNT; k++) {
        if (event_info[k].severity != SEV_VIOLATION) {
            continue;
        }
        nviol += sim->log.per_kind[k];
        fprintf(f, "%s\"%s\":{\"count\":%lu,\"worst\":", first ? "" : ",", event_info[k].name,
                sim->log.per_kind[k]);
        if (sim->log.per_kind[k] > 0) {
            io_json_num(f, IO_JSON_EXACT, sim->log.worst[k]);
        } else {
            fputs("null", f);
        }
        fputc('}', f);
        first = false;
    }
    fprintf(f, "},\"violations\":%lu", nviol);
    if (shield_watched(sim)) {
        const Shield *sh = &sim->shield;
        const ShieldDef *sd = &sim->def.shield;
        fprintf(f, ",\"shield\":{\"on\":%s,\"fallback\":\"%s\",\"horizon\":",
                sh->on ? "true" : "false", shield_fallback_names[sd->fallback]);
        io_json_num(f, IO_JSON_EXACT, sd->horizon);
        fputs(",\"margin\":", f);
        io_json_num(f, IO_JSON_EXACT, sd->margin);
        fputs(",\"primary_share\":", f);
        io_json_num(f, IO_JSON_EXACT, shield_share(sh));
        fputs(",\"primary_s\":", f);
        io_json_num(f, IO_JSON_EXACT, sh->t_primary);
        fputs(",\"fallback_s\":", f);
        io_json_num(f, IO_JSON_EXACT, sh->t_fallback);
        fprintf(f, ",\"interventions\":%lu,\"checks\":%lu,\"shielded_at_end\":%s}",
                sh->interventions, sh->checks, sh->shielded ? "true" : "false");
    }
    fprintf(f, ",\"slack_count\":%lu,\"events_total\":%lu,\"events\":[", st->slack_count,
            sim->log.count);
    unsigned long n = sim->log.count;
    unsigned long first_seq = n > SIM_EVENT_CAP ? n - SIM_EVENT_CAP : 0;
    for (unsigned long seq = first_seq; seq < n; seq++) {
        const Event *e = sim_event(sim, seq);
        fprintf(f, "%s{\"kind\":\"%s\",\"start\":", seq > first_seq ? "," : "",
                event_info[e->kind].name);
        io_json_num(f, IO_JSON_EXACT, e->t0);
        fputs(",\"end\":", f);
        io_json_num(f, IO_JSON_EXACT, e->t1);
        fputs(",\"peak\":", f);
        io_json_num(f, IO_JSON_EXACT, e->peak);
        fprintf(f, ",\"unit\":\"%s\",\"severity\":\"%s\",\"open\":%s", event_info[e->kind].unit,
                event_severity_names[event_info[e->kind].severity], e->open ? "true" : "false");
        if (e->cause >= 0) {
            fprintf(f, ",\"cause\":\"%s\"", event_cause(e));
        }
        fputc('}', f);
    }
    fputs("]}\n", f);
}
