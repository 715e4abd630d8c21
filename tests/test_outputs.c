// The io module and the gain saver's file side: what a path is left as after an output is
// written, refused, aborted or swept by the signal handler's function.
// mknod for a private device node
#define _XOPEN_SOURCE 700

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include "config/config.h"
#include "harness.h"
#include "io/outfile.h"

static char dir[512];

// dir/name
static const char *at(const char *name) {
    static char buf[4][1024];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

static int put(const char *path, const char *text) {
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        return -1;
    }
    fputs(text, f);
    return fclose(f);
}

static char *get(const char *path) {
    size_t len;
    return harness_slurp(path, &len);
}

// names in folder d other than . and .., joined with spaces
static int names_in(const char *d, char *buf, size_t n) {
    DIR *dh = opendir(d);
    int count = 0;
    buf[0] = '\0';
    if (dh == NULL) {
        return -1;
    }
    struct dirent *e;
    while ((e = readdir(dh)) != NULL) {
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
            size_t l = strlen(buf);
            snprintf(buf + l, n - l, "%s%s", count ? " " : "", e->d_name);
            count++;
        }
    }
    closedir(dh);
    return count;
}

static void fresh_dir(const char *tag) {
    if (dir[0]) {
        harness_remove_tree(dir);
    }
    harness_temp_dir(dir, sizeof dir, tag);
}

// --- the io module --------------------------------------------------------------------------

static void test_new_file_umask(void) {
    fresh_dir("io-umask");
    char err[512];
    mode_t was = umask(027);
    IoOut o;
    int rc = io_out_open(&o, at("a.txt"), 0, err, sizeof err);
    umask(was);
    ENSURE(rc == 0);
    ENSURE(io_out_renames(&o));
    // written under a hidden name beside it until the commit
    ENSURE(access(at("a.txt"), F_OK) != 0);
    ENSURE(access(io_out_path(&o), F_OK) == 0);
    ENSURE_CONTAINS(io_out_path(&o), "/.a.txt.");
    fputs("hello\n", o.f);
    ENSURE(io_out_commit(&o, err, sizeof err) == 0);
    struct stat st;
    ENSURE(stat(at("a.txt"), &st) == 0 && (st.st_mode & 0777) == 0640);
    char names[256];
    ENSURE(names_in(dir, names, sizeof names) == 1);
    char *text = get(at("a.txt"));
    ENSURE_STR(text, "hello\n");
    free(text);
}

static void test_replace_keeps_mode(void) {
    fresh_dir("io-mode");
    char err[512];
    ENSURE(put(at("b.txt"), "old\n") == 0 && chmod(at("b.txt"), 0604) == 0);
    IoOut o;
    ENSURE(io_out_open(&o, at("b.txt"), 0, err, sizeof err) == 0);
    fputs("new\n", o.f);
    ENSURE(io_out_commit(&o, err, sizeof err) == 0);
    struct stat st;
    ENSURE(stat(at("b.txt"), &st) == 0 && (st.st_mode & 07777) == 0604);
    char *text = get(at("b.txt"));
    ENSURE_STR(text, "new\n");
    free(text);
}

static void test_abort_and_sweep(void) {
    fresh_dir("io-sweep");
    char err[512], names[512];
    ENSURE(put(at("keep.txt"), "old\n") == 0);
    IoOut a, b;
    ENSURE(io_out_open(&a, at("keep.txt"), 0, err, sizeof err) == 0);
    fputs("never\n", a.f);
    io_out_abort(&a);
    ENSURE(names_in(dir, names, sizeof names) == 1);
    char *text = get(at("keep.txt"));
    ENSURE_STR(text, "old\n");
    free(text);

    // what a SIGTERM handler calls: every pending temporary file goes, the targets stay
    ENSURE(io_out_open(&a, at("x.txt"), 0, err, sizeof err) == 0);
    ENSURE(io_out_open(&b, at("keep.txt"), 0, err, sizeof err) == 0);
    ENSURE(names_in(dir, names, sizeof names) == 3);
    io_remove_pending();
    ENSURE(names_in(dir, names, sizeof names) == 1);
    ENSURE_STR(names, "keep.txt");
    // the outputs fail to commit (their files are gone) and leave nothing
    ENSURE(io_out_commit(&a, err, sizeof err) != 0);
    ENSURE(io_out_commit(&b, err, sizeof err) != 0);
    ENSURE(names_in(dir, names, sizeof names) == 1);
}

static void test_read_only_and_folder(void) {
    fresh_dir("io-ro");
    char err[512];
    ENSURE(put(at("ro.txt"), "old\n") == 0 && chmod(at("ro.txt"), 0444) == 0);
    IoOut o;
    ENSURE(io_out_open(&o, at("ro.txt"), 0, err, sizeof err) == IO_READONLY);
    ENSURE_CONTAINS(err, "ro.txt: read-only");
    ENSURE(io_out_probe(at("ro.txt"), err, sizeof err) == IO_READONLY);
    ENSURE(mkdir(at("sub"), 0755) == 0);
    ENSURE(io_out_open(&o, at("sub"), 0, err, sizeof err) == IO_FAIL);
    ENSURE_CONTAINS(err, "is a folder");
    ENSURE(io_out_open(&o, at("none/x.txt"), 0, err, sizeof err) == IO_FAIL);
    ENSURE_CONTAINS(err, "none/x.txt: cannot write: No such file");
    ENSURE(io_out_probe(at("new.txt"), err, sizeof err) == 0);
    char names[512];
    ENSURE(names_in(dir, names, sizeof names) == 2);
}

static void test_full_device(void) {
    // a private full device (only root may make one): written in place, the error named
    if (geteuid() != 0) {
        SKIP("not root: cannot make a device node");
    }
    fresh_dir("io-full");
    if (mknod(at("full"), S_IFCHR | 0666, makedev(1, 7)) != 0) {
        SKIP("mknod: %s", strerror(errno));
    }
    char err[512];
    IoOut o;
    ENSURE(io_out_open(&o, at("full"), 0, err, sizeof err) == 0);
    ENSURE(!io_out_renames(&o));
    fputs("x\n", o.f);
    ENSURE(io_out_commit(&o, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "full: cannot write: No space left on device");
    struct stat st;
    ENSURE(stat(at("full"), &st) == 0 && S_ISCHR(st.st_mode));
}

// --- saving gains ---------------------------------------------------------------------------

// a copy of the shipped config at path, and gains that differ from it
static int config_copy(const char *path, PidGains g[LOOP_COUNT]) {
    char *orig = get(QT_SOURCE_DIR "/config.yaml");
    if (orig == NULL || put(path, orig) != 0) {
        free(orig);
        return -1;
    }
    free(orig);
    Config cfg;
    char err[512];
    cfg_defaults(&cfg);
    if (cfg_load(&cfg, path, err, sizeof err) != 0) {
        return -1;
    }
    memcpy(g, cfg.sim.gains, sizeof(PidGains) * LOOP_COUNT);
    cfg_fini(&cfg);
    g[LOOP_Z].kp += 1.5;
    return 0;
}

static double saved_z_kp(const char *path) {
    Config cfg;
    char err[512];
    cfg_defaults(&cfg);
    double v = cfg_load(&cfg, path, err, sizeof err) == 0 ? cfg.sim.gains[LOOP_Z].kp : NAN;
    cfg_fini(&cfg);
    return v;
}

static void test_gains_read_only(void) {
    fresh_dir("gains-ro");
    PidGains g[LOOP_COUNT];
    ENSURE(config_copy(at("c.yaml"), g) == 0);
    ENSURE(chmod(at("c.yaml"), 0444) == 0);
    char *before = get(at("c.yaml"));
    char err[600];
    ENSURE(cfg_save_gains(at("c.yaml"), g, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "c.yaml: read-only, gains not saved");
    char *now = get(at("c.yaml"));
    ENSURE_STR(now, before);
    free(before);
    free(now);
    struct stat st;
    ENSURE(stat(at("c.yaml"), &st) == 0 && (st.st_mode & 07777) == 0444);
    char names[512];
    ENSURE(names_in(dir, names, sizeof names) == 1);
}

static void test_gains_symlink(void) {
    fresh_dir("gains-link");
    ENSURE(mkdir(at("real"), 0755) == 0);
    PidGains g[LOOP_COUNT];
    ENSURE(config_copy(at("real/c.yaml"), g) == 0);
    ENSURE(chmod(at("real/c.yaml"), 0640) == 0);
    ENSURE(symlink("real/c.yaml", at("link.yaml")) == 0);
    double want = g[LOOP_Z].kp;
    char err[600];
    int rc = cfg_save_gains(at("link.yaml"), g, err, sizeof err);
    if (rc != 0) {
        fprintf(stderr, "  %s\n", err);
    }
    ENSURE(rc == 0);
    // the link stays a link to the same name, the target holds the gains with its mode
    struct stat st;
    ENSURE(lstat(at("link.yaml"), &st) == 0 && S_ISLNK(st.st_mode));
    char target[256] = "";
    ENSURE(readlink(at("link.yaml"), target, sizeof target - 1) > 0);
    ENSURE_STR(target, "real/c.yaml");
    ENSURE_NEAR(saved_z_kp(at("real/c.yaml")), want, 0);
    ENSURE(stat(at("real/c.yaml"), &st) == 0 && (st.st_mode & 07777) == 0640);
    char names[512];
    ENSURE(names_in(dir, names, sizeof names) == 2);
    ENSURE(names_in(at("real"), names, sizeof names) == 1);
}

static void test_gains_owner(void) {
    if (geteuid() != 0) {
        SKIP("not root: cannot give a file away");
    }
    fresh_dir("gains-owner");
    PidGains g[LOOP_COUNT];
    ENSURE(config_copy(at("c.yaml"), g) == 0);
    ENSURE(chown(at("c.yaml"), 1234, 2345) == 0 && chmod(at("c.yaml"), 0664) == 0);
    char err[600];
    ENSURE(cfg_save_gains(at("c.yaml"), g, err, sizeof err) == 0);
    struct stat st;
    ENSURE(stat(at("c.yaml"), &st) == 0);
    ENSURE(st.st_uid == 1234 && st.st_gid == 2345 && (st.st_mode & 07777) == 0664);
    ENSURE_NEAR(saved_z_kp(at("c.yaml")), g[LOOP_Z].kp, 0);
}

static const TestCase cases[] = {
    {"new_file_umask", test_new_file_umask},
    {"replace_keeps_mode", test_replace_keeps_mode},
    {"read_only_and_folder", test_read_only_and_folder},
    {"full_device", test_full_device},
    {"gains_read_only", test_gains_read_only},
    {"gains_symlink", test_gains_symlink},
    {"gains_owner", test_gains_owner},
    // last: after the sweep every new temporary file removes itself, as the process is ending
    {"abort_and_sweep", test_abort_and_sweep},
    {0},
};

int main(int argc, char **argv) {
    int rc = harness_main(argc, argv, cases);
    if (dir[0]) {
        harness_remove_tree(dir);
    }
    return rc;
}
