// A live session's header holds the config and its overlays exactly as the loader parsed them:
// the files are overwritten on disk between the load and the header, and the session file
// still embeds (and hashes) what was loaded. The loader's kept texts on their own: in load
// order, a failed overlay keeps those before it, a config load starts them afresh.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../harness.h"
#include "app/cli.h"
#include "app/session_cli.h"
#include "config/util.h"

static char dir[128];
static char cfg_path[256], scn_path[256], sess_path[256];

static int overwrite(const char *path, const char *text) {
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        return -1;
    }
    fputs(text, f);
    return fclose(f);
}

// a folder with the shipped config and an overlay in it
static int make_files(const char *overlay) {
    snprintf(dir, sizeof dir, "/tmp/qt-test-sesscli-%ld", (long)getpid());
    snprintf(cfg_path, sizeof cfg_path, "%s/config.yaml", dir);
    snprintf(scn_path, sizeof scn_path, "%s/over.yaml", dir);
    snprintf(sess_path, sizeof sess_path, "%s/session.yaml", dir);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "mkdir -p %s && cp %s/config.yaml %s", dir, QT_SOURCE_DIR, cfg_path);
    if (system(cmd) != 0) {
        return -1;
    }
    return overwrite(scn_path, overlay);
}

static void remove_files(void) {
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    (void)!system(cmd);
}

static void test_header_embeds_what_was_loaded(void) {
    const char *overlay = "reference: {x: 1.25}\n";
    ENSURE(make_files(overlay) == 0);
    size_t cfg_len;
    char err[1600];
    char *cfg_text = cfg_read_all(cfg_path, &cfg_len, err, sizeof err);
    ENSURE(cfg_text != NULL);

    CliCommon c = {.config = cfg_path, .scenario = scn_path, .nscenarios = 1};
    c.scenarios[0] = scn_path;
    Config cfg;
    CfgSources src = {0};
    ENSURE(cli_load_config(&c, NULL, NULL, &cfg, &src) == 0);
    ENSURE(cfg.sim.ref.x == 1.25);

    // both files change on disk before the header is made
    ENSURE(overwrite(cfg_path, "sim: {duration: 1}\n") == 0);
    ENSURE(overwrite(scn_path, "reference: {x: -3}\n") == 0);

    Session s;
    int rc = sess_cli_head(&s, &c, &cfg, &src, err, sizeof err);
    cfg_sources_free(&src);
    cfg_fini(&cfg);
    ENSURE(rc == 0);
    SessWriter w;
    ENSURE(sess_write_open(&w, sess_path, &s, err, sizeof err) == 0);
    sess_write_end(&w, 0);
    sess_free(&s);
    ENSURE(sess_write_close(&w, err, sizeof err) == 0);

    // read back: the texts (and so their checked SHA-256) are the loaded ones
    Session back;
    ENSURE(sess_read(sess_path, &back, err, sizeof err) == 0);
    int nfiles = back.nfiles;
    bool same_cfg = nfiles == 2 && back.files[0].len == cfg_len &&
                    memcmp(back.files[0].text, cfg_text, cfg_len) == 0;
    bool same_over = nfiles == 2 && back.files[1].len == strlen(overlay) &&
                     memcmp(back.files[1].text, overlay, strlen(overlay)) == 0;
    char want[65], got[65];
    bool hashed = sess_sha256(cfg_text, cfg_len, want);
    snprintf(got, sizeof got, "%s", nfiles > 0 ? back.files[0].sha256 : "");
    sess_free(&back);
    free(cfg_text);
    remove_files();
    ENSURE(same_cfg);
    ENSURE(same_over);
    ENSURE(!hashed || strcmp(want, got) == 0);
}

static void test_kept_in_load_order(void) {
    ENSURE(make_files("reference: {x: 2}\n") == 0);
    char err[1600];
    Config cfg;
    cfg_defaults(&cfg);
    CfgSources src = {0};
    ENSURE(cfg_load_keep(&cfg, cfg_path, false, &src, err, sizeof err) == 0);
    ENSURE(cfg_load_keep(&cfg, scn_path, true, &src, err, sizeof err) == 0);
    // a bad overlay is not kept; those before it stay
    ENSURE(overwrite(scn_path, "reference: {nokey: 2}\n") == 0);
    ENSURE(cfg_load_keep(&cfg, scn_path, true, &src, err, sizeof err) != 0);
    int n = src.n;
    bool order = n == 2 && strcmp(src.file[0].path, cfg_path) == 0 &&
                 strcmp(src.file[1].path, scn_path) == 0 &&
                 strcmp(src.file[1].text, "reference: {x: 2}\n") == 0;
    // a config file starts over
    cfg_defaults(&cfg);
    int rc = cfg_load_keep(&cfg, cfg_path, false, &src, err, sizeof err);
    int n_again = src.n;
    cfg_sources_free(&src);
    cfg_fini(&cfg);
    remove_files();
    ENSURE(order);
    ENSURE(rc == 0 && n_again == 1);
    ENSURE(src.n == 0);
}

static const TestCase cases[] = {
    {"header_embeds_what_was_loaded", test_header_embeds_what_was_loaded},
    {"kept_in_load_order", test_kept_in_load_order},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
