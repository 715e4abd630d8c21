// The session file without a terminal: every command kind of the table written and read back
// field for field, embedded texts with every escape, the SHA-256 against the standard's test
// vector, a file cut at every byte of its last line, the refusals with file:line, and the
// replay driver's ticks through a reset.
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "../harness.h"
#include "session/session.h"

static char tmp_path[256];

static const char *tmp_file(void) {
    snprintf(tmp_path, sizeof tmp_path, "/tmp/qt-test-session-%ld.yaml", (long)getpid());
    return tmp_path;
}

// a command of kind k with a distinct value in every field
static SimCmd sample(SimCmdKind k) {
    SimCmd c;
    memset(&c, 0, sizeof c);
    c.kind = k;
    const CmdKindInfo *ki = &cmd_kinds[k];
    for (int i = 0; i < ki->nfields; i++) {
        char *at = (char *)&c + ki->fields[i].off;
        if (ki->fields[i].type == CF_NUM) {
            double v = 1.0 / 3.0 + (double)i + 0.1 * (double)k; // not short in decimal
            memcpy(at, &v, sizeof v);
        } else if (ki->fields[i].type == CF_BOOL) {
            bool v = true;
            memcpy(at, &v, sizeof v);
        } else {
            Loop v = LOOP_THETA;
            memcpy(at, &v, sizeof v);
        }
    }
    return c;
}

static int write_session(const char *path, const char *text, size_t len, long n_each) {
    Session s = {.format = SESS_FORMAT, .seed = 42, .dt = 0.001};
    snprintf(s.program, sizeof s.program, "quadtether test");
    snprintf(s.config, sizeof s.config, "/nowhere/config.yaml");
    if (sess_add_file(&s, "/nowhere/config.yaml", text, len) != 0 ||
        sess_add_set(&s, "reference.x=\"1\" # \\ odd") != 0) {
        return -1;
    }
    SessWriter w;
    char err[512];
    if (sess_write_open(&w, path, &s, err, sizeof err) != 0) {
        sess_free(&s);
        return -1;
    }
    long tick = 0;
    for (long r = 0; r < n_each; r++) {
        for (int k = 0; k < CMD_KIND_COUNT; k++) {
            if (cmd_kinds[k].name != NULL) {
                SimCmd c = sample((SimCmdKind)k);
                sess_write_cmd(&w, tick, &c, "a \"what\"");
                tick += 7;
            }
        }
    }
    sess_write_end(&w, tick);
    sess_free(&s);
    return sess_write_close(&w, err, sizeof err);
}

static void test_every_kind_round_trips(void) {
    const char *p = tmp_file();
    ENSURE(write_session(p, "a: 1\n", 5, 1) == 0);
    Session s;
    char err[512];
    ENSURE(sess_read(p, &s, err, sizeof err) == 0);
    size_t i = 0;
    for (int k = 0; k < CMD_KIND_COUNT; k++) {
        if (cmd_kinds[k].name == NULL) {
            continue;
        }
        ENSURE(i < s.ncmds);
        const TickCmd *tc = &s.cmds[i];
        ENSURE(tc->cmd.kind == (SimCmdKind)k);
        ENSURE(tc->tick == (long)i * 7);
        ENSURE(strcmp(tc->what, "a \"what\"") == 0);
        SimCmd want = sample((SimCmdKind)k);
        for (int f = 0; f < cmd_kinds[k].nfields; f++) {
            const CmdField *fd = &cmd_kinds[k].fields[f];
            size_t sz = fd->type == CF_NUM    ? sizeof(double)
                        : fd->type == CF_BOOL ? sizeof(bool)
                                              : sizeof(Loop);
            ENSURE(memcmp((const char *)&tc->cmd + fd->off, (const char *)&want + fd->off, sz) ==
                   0);
        }
        i++;
    }
    ENSURE(i == s.ncmds);
    ENSURE(s.ended && s.end == (long)i * 7 && !s.truncated);
    ENSURE(s.seed == 42 && s.dt == 0.001 && s.nsets == 1);
    ENSURE(strcmp(s.sets[0], "reference.x=\"1\" # \\ odd") == 0);
    sess_free(&s);
    remove(p);
}

static void test_texts_and_sha256(void) {
    // the FIPS 180-2 test vector
    char hex[65];
    if (!sess_sha256("abc", 3, hex)) {
        h_skipped = 1;
        return;
    }
    ENSURE(strcmp(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad") == 0);
    // every byte but NUL, then UTF-8
    char text[300];
    size_t n = 0;
    for (int b = 1; b < 128; b++) {
        text[n++] = (char)b;
    }
    memcpy(text + n, "\xc3\xa9\n", 3);
    n += 3;
    const char *p = tmp_file();
    ENSURE(write_session(p, text, n, 1) == 0);
    Session s;
    char err[512];
    ENSURE(sess_read(p, &s, err, sizeof err) == 0);
    ENSURE(s.nfiles == 1 && s.files[0].len == n && memcmp(s.files[0].text, text, n) == 0);
    sess_free(&s);
    remove(p);
}

static char *slurp(const char *p, size_t *len) {
    FILE *f = fopen(p, "rb");
    if (f == NULL) {
        return NULL;
    }
    static char buf[1 << 16];
    *len = fread(buf, 1, sizeof buf, f);
    fclose(f);
    return buf;
}

static void spit(const char *p, const char *b, size_t n) {
    FILE *f = fopen(p, "wb");
    fwrite(b, 1, n, f);
    fclose(f);
}

static void test_cut_anywhere_in_the_last_line(void) {
    const char *p = tmp_file();
    ENSURE(write_session(p, "a: 1\n", 5, 2) == 0);
    size_t len = 0;
    char *b = slurp(p, &len);
    ENSURE(b != NULL);
    char full[1 << 16];
    memcpy(full, b, len);
    // where the last command line starts and ends (the end line follows it)
    char *endl = strstr(full, "\nend: ");
    ENSURE(endl != NULL);
    size_t stop = (size_t)(endl - full); // the last command line's '\n'
    size_t start = stop;
    while (start > 0 && full[start - 1] != '\n') {
        start--;
    }
    Session whole;
    char err[512];
    ENSURE(sess_read(p, &whole, err, sizeof err) == 0);
    size_t n = whole.ncmds;
    for (size_t cut = start + 1; cut < stop; cut++) {
        spit(p, full, cut);
        Session s;
        ENSURE(sess_read(p, &s, err, sizeof err) == 0);
        ENSURE(s.ncmds == n - 1 && s.truncated && !s.ended);
        ENSURE(s.end == whole.cmds[n - 2].tick);
        sess_free(&s);
    }
    // cut just before its newline: the line is whole
    spit(p, full, stop);
    Session s;
    ENSURE(sess_read(p, &s, err, sizeof err) == 0);
    ENSURE(s.ncmds == n && !s.truncated && !s.ended);
    sess_free(&s);
    sess_free(&whole);
    remove(p);
}

// text with "FROM" replaced by "TO" once must be refused naming line LINE with WHAT in it
static void refused(const char *from, const char *to, const char *what) {
    const char *p = tmp_file();
    ENSURE(write_session(p, "a: 1\n", 5, 1) == 0);
    size_t len = 0;
    char *b = slurp(p, &len);
    ENSURE(b != NULL);
    char out[1 << 16];
    char *at = strstr(b, from);
    ENSURE(at != NULL);
    size_t pre = (size_t)(at - b);
    memcpy(out, b, pre);
    size_t tl = strlen(to), fl = strlen(from);
    memcpy(out + pre, to, tl);
    memcpy(out + pre + tl, at + fl, len - pre - fl);
    size_t n = len - fl + tl;
    long line = 1;
    for (size_t i = 0; i < pre; i++) {
        line += out[i] == '\n';
    }
    spit(p, out, n);
    Session s;
    char err[512], want[600];
    ENSURE(sess_read(p, &s, err, sizeof err) == -1);
    snprintf(want, sizeof want, "%s:%ld: ", p, line);
    if (strncmp(err, want, strlen(want)) != 0 || strstr(err, what) == NULL) {
        h_report(__FILE__, __LINE__, "'%s' does not start with '%s' and hold '%s'", err, want,
                 what);
    }
    remove(p);
}

static void test_refusals(void) {
    refused("cmd: reset", "cmd: warp", "unknown command 'warp'");
    refused("text: \"a: 1", "text: \"a: 2", "does not match its sha256");
    refused("cmd: step", "cmd: step, x: 1", "unknown key 'x'");
    refused("cmd: pause, on: true", "cmd: pause, on: yes", "expected true or false");
    refused("{tick: 14,", "{tick: 3,", "comes before the tick above it (7)");
    refused("end: {tick: ", "end: {tick: 1}\n# ", "a tick past the end");
    refused("format: 1", "format: 2", "format 2");
    refused("cmd: reset", "cmd: reset, {", "malformed");
}

// the replay driver: a reset at tick 100 of a 250-tick session; the ticks count on, the Sim's
// time restarts, a row for every step and one for the reset
typedef struct {
    long rows, cmds;
} Count;

static void count_cmd(void *user, const TickCmd *tc, const Sim *before) {
    (void)tc;
    (void)before;
    ((Count *)user)->cmds++;
}

static void count_row(void *user, const Sim *sim) {
    (void)sim;
    ((Count *)user)->rows++;
}

static void test_replay_ticks_through_a_reset(void) {
    Session s = {.format = SESS_FORMAT, .dt = 0.001, .end = 250, .ended = true};
    TickCmd cmds[2] = {{.tick = 100, .cmd = {.kind = CMD_RESET}},
                       {.tick = 100, .cmd = {.kind = CMD_SPEED, .speed = 2.0}}};
    s.cmds = cmds;
    s.ncmds = 2;
    static Sim sim;
    SimDef def = simdef_defaults();
    ENSURE(sim_init(&sim, &def) == 0);
    Count n = {0};
    SessPlay p;
    sess_play_init(&p, &s, count_cmd, count_row, &n);
    ENSURE(sess_play_until(&p, &sim, 60)); // goes on past 60
    ENSURE(p.tick == 60 && sim.step == 60);
    ENSURE(!sess_play_until(&p, &sim, 1000)); // over at its end
    ENSURE(p.tick == 250);
    ENSURE(sim.step == 150); // the reset at 100 restarted the Sim's time
    ENSURE(n.cmds == 2);
    ENSURE(n.rows == 250 + 1);
}

static const TestCase cases[] = {
    {"every_kind_round_trips", test_every_kind_round_trips},
    {"texts_and_sha256", test_texts_and_sha256},
    {"cut_anywhere_in_the_last_line", test_cut_anywhere_in_the_last_line},
    {"refusals", test_refusals},
    {"replay_ticks_through_a_reset", test_replay_ticks_through_a_reset},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
