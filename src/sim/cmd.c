#include "cmd.h"

#include <stdio.h>
#include <string.h>

#include "core/numfmt.h"

// --- how each kind is applied and told ----------------------------------------------------

static bool apply_reference(Sim *sim, const SimCmd *c) {
    sim_set_reference(sim, &c->ref);
    return false;
}

// only the three tunable gains come from the command; the limits stay the Sim's, so a
// replayed command (which carries kp, ki, kd alone) does exactly what the live one did
static bool apply_gains(Sim *sim, const SimCmd *c) {
    if (c->gains.loop < 0 || c->gains.loop >= LOOP_COUNT) {
        return false;
    }
    PidGains g = sim->def.gains[c->gains.loop];
    g.kp = c->gains.g.kp;
    g.ki = c->gains.g.ki;
    g.kd = c->gains.g.kd;
    sim_set_gains(sim, c->gains.loop, &g);
    return false;
}

static bool apply_reset(Sim *sim, const SimCmd *c) {
    (void)c;
    sim_reset(sim);
    return true;
}

static bool apply_resume(Sim *sim, const SimCmd *c) {
    (void)c;
    sim_resume_scenario(sim);
    return false;
}

static bool apply_network(Sim *sim, const SimCmd *c) {
    sim_set_network(sim, c->network);
    return false;
}

static bool apply_shield(Sim *sim, const SimCmd *c) {
    sim_set_shield(sim, c->shield);
    return false;
}

static void num(char *buf, size_t n, double v) {
    numfmt_double(v, buf, n);
}

static void tell_reference(const SimCmd *c, const Sim *before, char *buf, size_t n) {
    static const char *const names[] = {"x", "z", "l"};
    const double was[] = {before->ref.x, before->ref.z, before->ref.l};
    const double now[] = {c->ref.x, c->ref.z, c->ref.l};
    size_t o = 0;
    buf[0] = '\0';
    for (int i = 0; i < 3 && o < n; i++) {
        if (was[i] != now[i]) {
            char a[32], b[32];
            num(a, sizeof a, was[i]);
            num(b, sizeof b, now[i]);
            int w = snprintf(buf + o, n - o, "%sref.%s %s -> %s", o ? ", " : "", names[i], a, b);
            o += w > 0 ? (size_t)w : 0;
        }
    }
    if (o == 0) {
        snprintf(buf, n, "references unchanged");
    }
}

static void tell_gains(const SimCmd *c, const Sim *before, char *buf, size_t n) {
    int loop = c->gains.loop;
    if (loop < 0 || loop >= LOOP_COUNT) {
        snprintf(buf, n, "gains of no loop");
        return;
    }
    size_t o = 0;
    buf[0] = '\0';
    for (int k = 0; k < PID_TERM_COUNT && o < n; k++) {
        double was = pid_gain_get(&before->def.gains[loop], (PidTerm)k);
        double now = pid_gain_get(&c->gains.g, (PidTerm)k);
        if (was != now) {
            char a[32], b[32];
            num(a, sizeof a, was);
            num(b, sizeof b, now);
            int w = snprintf(buf + o, n - o, "%s%s.%s %s -> %s", o ? ", " : "", loop_names[loop],
                             pid_term_names[k], a, b);
            o += w > 0 ? (size_t)w : 0;
        }
    }
    if (o == 0) {
        snprintf(buf, n, "%s gains unchanged", loop_names[loop]);
    }
}

static void tell_pause(const SimCmd *c, const Sim *before, char *buf, size_t n) {
    (void)before;
    snprintf(buf, n, "%s", c->paused ? "paused" : "resumed");
}

static void tell_speed(const SimCmd *c, const Sim *before, char *buf, size_t n) {
    (void)before;
    if (c->speed == SPEED_MAX) {
        snprintf(buf, n, "speed max");
    } else {
        char a[32];
        num(a, sizeof a, c->speed);
        snprintf(buf, n, "speed %sx", a);
    }
}

static void tell_network(const SimCmd *c, const Sim *before, char *buf, size_t n) {
    (void)before;
    snprintf(buf, n, "%s", c->network ? "the network flies" : "the PID cascade flies");
}

static void tell_shield(const SimCmd *c, const Sim *before, char *buf, size_t n) {
    (void)before;
    snprintf(buf, n, "%s", c->shield ? "the shield watches" : "the shield is off");
}

// --- the table ------------------------------------------------------------------------------

#define F(k, t, member)                                                                            \
    { k, t, offsetof(SimCmd, member) }

const CmdKindInfo cmd_kinds[CMD_KIND_COUNT] = {
    [CMD_REFERENCE] = {"ref",
                       apply_reference,
                       tell_reference,
                       NULL,
                       3,
                       {F("x", CF_NUM, ref.x), F("z", CF_NUM, ref.z), F("l", CF_NUM, ref.l)}},
    [CMD_GAINS] = {"gains",
                   apply_gains,
                   tell_gains,
                   NULL,
                   4,
                   {F("loop", CF_LOOP, gains.loop), F("kp", CF_NUM, gains.g.kp),
                    F("ki", CF_NUM, gains.g.ki), F("kd", CF_NUM, gains.g.kd)}},
    [CMD_PAUSE] = {"pause", NULL, tell_pause, NULL, 1, {F("on", CF_BOOL, paused)}},
    [CMD_STEP] = {"step", NULL, NULL, "one step", 0, {{0}}},
    [CMD_RESET] = {"reset", apply_reset, NULL, "reset to t = 0", 0, {{0}}},
    [CMD_SPEED] = {"speed", NULL, tell_speed, NULL, 1, {F("x", CF_NUM, speed)}},
    [CMD_HOOK_ON] = {"record_on", NULL, NULL, "PNG recording started", 0, {{0}}},
    [CMD_HOOK_OFF] = {"record_off", NULL, NULL, "PNG recording stopped", 0, {{0}}},
    [CMD_RESUME] = {"auto", apply_resume, NULL, "references back to the scenario", 0, {{0}}},
    [CMD_NETWORK] = {"network", apply_network, tell_network, NULL, 1, {F("on", CF_BOOL, network)}},
    [CMD_SHIELD] = {"shield", apply_shield, tell_shield, NULL, 1, {F("on", CF_BOOL, shield)}},
    [CMD_SAVED] = {"save", NULL, NULL, "gains saved", 0, {{0}}},
    [CMD_TAKEOVER] = {"takeover", NULL, NULL, "taken over from the replay", 0, {{0}}},
};

SimCmdKind cmd_kind_named(const char *name) {
    for (int k = 0; k < CMD_KIND_COUNT; k++) {
        if (cmd_kinds[k].name != NULL && strcmp(cmd_kinds[k].name, name) == 0) {
            return (SimCmdKind)k;
        }
    }
    return CMD_KIND_COUNT;
}

bool cmd_physics(const SimCmd *c) {
    return c->kind < CMD_KIND_COUNT && cmd_kinds[c->kind].apply != NULL;
}

bool cmd_apply(Sim *sim, const SimCmd *c) {
    if (!cmd_physics(c)) {
        return false;
    }
    return cmd_kinds[c->kind].apply(sim, c);
}

void cmd_describe(const SimCmd *c, const Sim *before, char *buf, size_t n) {
    if (n == 0) {
        return;
    }
    buf[0] = '\0';
    if (c->kind >= CMD_KIND_COUNT) {
        return;
    }
    if (cmd_kinds[c->kind].describe != NULL) {
        cmd_kinds[c->kind].describe(c, before, buf, n);
    } else if (cmd_kinds[c->kind].words != NULL) {
        snprintf(buf, n, "%s", cmd_kinds[c->kind].words);
    }
}
