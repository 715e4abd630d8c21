// The assurance module: the incomplete beta and the Clopper-Pearson interval against values
// worked out in closed form and published tables, quantiles, the distributions and their
// refusals, seeded sampling, and a campaign that comes out the same on 1 or 2 threads and
// stepped through the batch as flown one run at a time.
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "assure/assure.h"
#include "assure/campaign.h"
#include "assure/stats.h"
#include "../harness.h"

static void test_beta_inc(void) {
    ENSURE_NEAR(assure_beta_inc(2.0, 3.0, 0.4), 0.5248, 1e-13); // sum of binomial terms
    ENSURE_NEAR(assure_beta_inc(7.5, 7.5, 0.5), 0.5, 1e-13);    // symmetry
    ENSURE_NEAR(assure_beta_inc(1.0, 1.0, 0.3), 0.3, 1e-14);
    ENSURE_NEAR(assure_beta_inc(4.0, 1.0, 0.7), pow(0.7, 4.0), 1e-14);
    ENSURE_NEAR(assure_beta_inc(1.0, 6.0, 0.2), 1.0 - pow(0.8, 6.0), 1e-14);
    // I_x(a, b) = 1 - I_(1-x)(b, a), on both branches of the continued fraction
    ENSURE_NEAR(assure_beta_inc(30.0, 2.5, 0.9), 1.0 - assure_beta_inc(2.5, 30.0, 0.1), 1e-13);
    ENSURE(isnan(assure_beta_inc(0.0, 1.0, 0.5)));
    ENSURE(isnan(assure_beta_inc(1.0, 1.0, 1.5)));
    ENSURE_NEAR(assure_beta_inv(2.0, 3.0, 0.5248), 0.4, 1e-12);
}

static void test_clopper_pearson(void) {
    double lo, hi;
    // k = 0 and k = n in closed form: (alpha/2)^(1/n)
    assure_clopper_pearson(0, 10, 0.05, &lo, &hi);
    ENSURE_NEAR(lo, 0.0, 0.0);
    ENSURE_NEAR(hi, 1.0 - pow(0.025, 0.1), 1e-12);
    assure_clopper_pearson(10, 10, 0.05, &lo, &hi);
    ENSURE_NEAR(lo, pow(0.025, 0.1), 1e-12);
    ENSURE_NEAR(hi, 1.0, 0.0);
    // k = 1: the lower end is 1 - (1 - alpha/2)^(1/n)
    assure_clopper_pearson(1, 10, 0.05, &lo, &hi);
    ENSURE_NEAR(lo, 1.0 - pow(0.975, 0.1), 1e-12);
    ENSURE_NEAR(hi, 0.4450161, 1e-7); // R: binom.test(1, 10)$conf.int
    // R: binom.test(5, 10) gives 0.1870860 0.8129140; binom.test(3, 100) 0.006229972 0.085176053
    assure_clopper_pearson(5, 10, 0.05, &lo, &hi);
    ENSURE_NEAR(lo, 0.1870860, 1e-7);
    ENSURE_NEAR(hi, 0.8129140, 1e-7);
    assure_clopper_pearson(3, 100, 0.05, &lo, &hi);
    ENSURE_NEAR(lo, 0.006229972, 1e-8);
    ENSURE_NEAR(hi, 0.085176053, 1e-8);
    assure_clopper_pearson(0, 0, 0.05, &lo, &hi);
    ENSURE(lo == 0.0 && hi == 1.0);
}

static void test_quantile(void) {
    double x[] = {5, 1, 4, 2, 3};
    assure_sort(x, 5);
    ENSURE_NEAR(assure_quantile(x, 5, 0.0), 1.0, 0.0);
    ENSURE_NEAR(assure_quantile(x, 5, 0.5), 3.0, 0.0);
    ENSURE_NEAR(assure_quantile(x, 5, 0.01), 1.04, 1e-12); // R: quantile(1:5, 0.01)
    ENSURE_NEAR(assure_quantile(x, 5, 1.0), 5.0, 0.0);
    ENSURE(isnan(assure_quantile(x, 0, 0.5)));
}

static void test_vary_parse(void) {
    Vary v;
    char err[512];
    ENSURE(vary_parse("disturbances.gusts[0].x=uniform(0, 10)", &v, false, err, sizeof err) == 0);
    ENSURE(v.dist.kind == VARY_UNIFORM && v.dist.np == 2 && v.dist.p[1] == 10.0);
    ENSURE(strcmp(v.key, "disturbances.gusts[0].x") == 0);
    ENSURE(vary_parse("model.m_p=choice(0.3,0.5,0.9)", &v, false, err, sizeof err) == 0);
    ENSURE(v.dist.np == 3);
    ENSURE(vary_parse("safety.swing_max=lognormal(-1.6,0.1)", &v, false, err, sizeof err) == 0);
    ENSURE(vary_parse("render.width=int(100,200)", &v, false, err, sizeof err) == 0);
    ENSURE(vary_parse("scenario.steps[1].l=uniform(2,4)", &v, false, err, sizeof err) == 0);
    ENSURE(vary_parse("scenario.steps[0].set.phi.kd=uniform(0,1)", &v, false, err, sizeof err) ==
           0);
    static const struct {
        const char *text, *msg;
    } bad[] = {
        {"model.m_p", "expected KEY=DIST"},
        {"model.nope=uniform(0,1)", "model.nope: not a numeric key of the config"},
        {"controller.type=uniform(0,1)", "not a numeric key"},
        {"disturbances.gusts[0].q=uniform(0,1)", "not a numeric key"},
        {"scenario.steps[0].until=uniform(0,1)", "not a numeric key"},
        {"disturbances.gusts[x].x=uniform(0,1)", "not a numeric key"},
        {"model.m_p=uniform(0.5,0.3)", "a range with a > b"},
        {"model.m_p=uniform(0.5)", "expected two numbers"},
        {"model.m_p=gamma(1,2)", "unknown distribution"},
        {"model.m_p=uniform(0.1,x)", "expected a number"},
        {"model.m_p=uniform 0.1", "expected a distribution"},
        {"model.m_p=normal(0.5,-1)", "sigma must be >= 0"},
        {"render.width=int(1.5,3)", "two whole numbers"},
        {"model.m_p=loguniform(0,1)", "loguniform needs 0 < a"},
        {"model.m_p=loguniform(2,1)", "a range with a > b"},
        {"model.m_p=uniform(0.3", "no ')': in a [flow, list] quote each item"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = '\0';
        int rc = vary_parse(bad[i].text, &v, false, err, sizeof err);
        if (rc == 0 || strstr(err, bad[i].msg) == NULL) {
            fprintf(stderr, "  %s: got '%s'\n", bad[i].text, err);
        }
        ENSURE(rc != 0 && strstr(err, bad[i].msg) != NULL);
    }
}

// loguniform(a, b): in [a, b], as likely below the geometric mean as above; range() only
// where it is not sampled
static void test_loguniform(void) {
    Vary v;
    char err[256];
    ENSURE(vary_parse("model.m_p=loguniform(0.1,10)", &v, true, err, sizeof err) == 0);
    ENSURE(v.dist.kind == VARY_LOGUNIFORM);
    int below = 0;
    for (uint64_t s = 0; s < 4000; s++) {
        double x = vary_draw(&v.dist, s, 0);
        ENSURE(x >= 0.1 && x <= 10.0);
        below += x < 1.0;
    }
    ENSURE(below > 1850 && below < 2150);
    ENSURE(vary_parse("model.m_p=range(0.1,10)", &v, false, err, sizeof err) == 0);
    ENSURE(vary_parse("model.m_p=range(0.1,10)", &v, true, err, sizeof err) != 0);
    ENSURE_CONTAINS(err, "range(a,b) is the box falsify searches");
}

static void test_sampling(void) {
    Vary v[4];
    char err[256];
    ENSURE(vary_parse("model.m_p=uniform(2,3)", &v[0], false, err, sizeof err) == 0);
    ENSURE(vary_parse("model.m_q=normal(1,0.1)", &v[1], false, err, sizeof err) == 0);
    ENSURE(vary_parse("model.d=choice(1,2,3)", &v[2], false, err, sizeof err) == 0);
    ENSURE(vary_parse("render.width=int(10,12)", &v[3], false, err, sizeof err) == 0);
    double a[4], b[4], c[4];
    assure_sample(v, 4, 100, 7, a);
    assure_sample(v, 4, 100, 7, b);
    assure_sample(v, 4, 107, 0, c); // run i of seed S is run 0 of seed S + i
    ENSURE(memcmp(a, b, sizeof a) == 0 && memcmp(a, c, sizeof a) == 0);
    // the values in range, the choices and whole numbers all reached, a mean near its own
    int seen_c[3] = {0}, seen_i[3] = {0};
    double sum = 0.0, sum_n = 0.0;
    for (long i = 0; i < 3000; i++) {
        assure_sample(v, 4, 1, i, a);
        ENSURE(a[0] >= 2.0 && a[0] < 3.0);
        ENSURE(a[2] == 1.0 || a[2] == 2.0 || a[2] == 3.0);
        ENSURE(a[3] == 10.0 || a[3] == 11.0 || a[3] == 12.0);
        seen_c[(int)a[2] - 1]++;
        seen_i[(int)a[3] - 10]++;
        sum += a[0];
        sum_n += a[1];
    }
    ENSURE_NEAR(sum / 3000, 2.5, 0.02);
    ENSURE_NEAR(sum_n / 3000, 1.0, 0.01);
    for (int k = 0; k < 3; k++) {
        ENSURE(seen_c[k] > 900 && seen_i[k] > 900);
    }
    // a key's stream is its own: the first key's values do not change when others are added
    assure_sample(v, 1, 5, 3, a);
    assure_sample(v, 4, 5, 3, b);
    ENSURE(a[0] == b[0]);
}

// the shipped config with the gust scenario, shortened, not finished
static int gust_base(Config *cfg) {
    char err[1600];
    cfg_defaults(cfg);
    if (cfg_load(cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err) != 0 ||
        cfg_load_scenario(cfg, QT_SOURCE_DIR "/scenarios/gust.yaml", err, sizeof err) != 0 ||
        cfg_set(cfg, "sim.duration=14", err, sizeof err) != 0) {
        fprintf(stderr, "  %s\n", err);
        return -1;
    }
    return 0;
}

static void test_jobs_invariance(void) {
    Config *base = malloc(sizeof *base);
    AssureCampaign *c = calloc(1, sizeof *c);
    AssureRow *r1 = calloc(12, sizeof *r1), *r2 = calloc(12, sizeof *r2);
    ENSURE(base && c && r1 && r2 && gust_base(base) == 0);
    char err[512], note[512];
    ENSURE(vary_parse("disturbances.gusts[0].x=uniform(6,10)", &c->vary[0], false, err,
                      sizeof err) == 0);
    // a sampled value the key refuses: that run is invalid, the rest fly
    ENSURE(vary_parse("model.m_p=normal(0.2,0.4)", &c->vary[1], false, err, sizeof err) == 0);
    c->nvary = 2;
    c->seed = 40;
    c->runs = 12;
    ENSURE(assure_campaign_run(c, base, 0, 12, 1, r1, NULL, NULL, note, sizeof note, err,
                               sizeof err) == 0);
    ENSURE(assure_campaign_run(c, base, 0, 12, 2, r2, NULL, NULL, note, sizeof note, err,
                               sizeof err) == 0);
    int valid = 0;
    for (int i = 0; i < 12; i++) {
        ENSURE(r1[i].index == i && r1[i].seed == 40u + (uint64_t)i);
        ENSURE(memcmp(&r1[i], &r2[i], sizeof r1[i]) == 0);
        valid += r1[i].valid;
    }
    ENSURE(valid > 0 && valid < 12);
    // a slice flies the same runs as the whole
    AssureRow r3[4];
    ENSURE(assure_campaign_run(c, base, 5, 9, 2, r3, NULL, NULL, note, sizeof note, err,
                               sizeof err) == 0);
    ENSURE(memcmp(r3, r1 + 5, sizeof r3) == 0);
    free(r2);
    free(r1);
    free(c);
    free(base);
}

// the base of the shipped config with a scenario (not finished)
static int scenario_base(Config *cfg, const char *scenario, const char *set) {
    char err[1600];
    cfg_defaults(cfg);
    if (cfg_load(cfg, QT_SOURCE_DIR "/config.yaml", err, sizeof err) != 0 ||
        cfg_load_scenario(cfg, scenario, err, sizeof err) != 0 ||
        cfg_set(cfg, set, err, sizeof err) != 0) {
        fprintf(stderr, "  %s\n", err);
        return -1;
    }
    return 0;
}

// runs.csv of runs [first, last) of c over base on jobs threads into *text (malloc'd)
static void runs_csv(const AssureCampaign *c, const Config *base, long first, long last, int jobs,
                     char **text) {
    AssureRow *rows = calloc((size_t)(last - first), sizeof *rows);
    char err[512], note[512];
    size_t len = 0;
    *text = NULL;
    FILE *f = open_memstream(text, &len);
    if (rows != NULL && f != NULL &&
        assure_campaign_run(c, base, first, last, jobs, rows, NULL, NULL, note, sizeof note, err,
                            sizeof err) == 0) {
        assure_runs_write(f, c, rows, last - first);
    }
    if (f != NULL) {
        fclose(f);
    }
    free(rows);
}

// the runs stepped together through the batch come out as each flown alone: the same
// runs.csv (and so the same worst margin of every rule, bit for bit), on the vector path's
// packs (delivery: take-off, lowering, landing, their flights of different lengths) and off
// it (gust: drag and turbulence), with refused runs among them, on 1 and 2 threads, whole
// and in a slice
static void test_batch_equals_alone(void) {
    static const struct {
        const char *scenario, *set, *vary[2];
        long runs;
    } cases[] = {
        {QT_SOURCE_DIR "/scenarios/delivery.yaml",
         "sim.duration=40",
         {"model.m_p=normal(0.4,0.4)", "sim.duration=uniform(30,40)"},
         70}, // several blocks on each thread
        {QT_SOURCE_DIR "/scenarios/gust.yaml",
         "sim.duration=12",
         {"disturbances.gusts[0].x=uniform(6,10)", "model.m_p=normal(0.3,0.3)"},
         9},
    };
    Config *base = malloc(sizeof *base);
    AssureCampaign *c = calloc(1, sizeof *c);
    ENSURE(base && c);
    for (size_t t = 0; t < sizeof cases / sizeof cases[0]; t++) {
        ENSURE(scenario_base(base, cases[t].scenario, cases[t].set) == 0);
        char err[512];
        memset(c, 0, sizeof *c);
        for (int j = 0; j < 2; j++) {
            ENSURE(vary_parse(cases[t].vary[j], &c->vary[j], false, err, sizeof err) == 0);
        }
        c->nvary = 2;
        c->seed = 3;
        c->runs = cases[t].runs;
        char *alone, *batch1, *batch2, *slice_alone, *slice;
        c->one_by_one = true;
        runs_csv(c, base, 0, c->runs, 1, &alone);
        c->one_by_one = false;
        runs_csv(c, base, 0, c->runs, 1, &batch1);
        runs_csv(c, base, 0, c->runs, 2, &batch2);
        ENSURE(alone && batch1 && batch2 && strlen(alone) > 0);
        ENSURE(strcmp(alone, batch1) == 0);
        ENSURE(strcmp(alone, batch2) == 0);
        ENSURE(strstr(alone, ",invalid,") != NULL); // some runs refused, some flown
        ENSURE(strstr(alone, ",ok,") != NULL);
        c->one_by_one = true;
        runs_csv(c, base, 2, 7, 2, &slice_alone);
        c->one_by_one = false;
        runs_csv(c, base, 2, 7, 2, &slice);
        ENSURE(slice_alone && slice && strcmp(slice_alone, slice) == 0);
        free(slice);
        free(slice_alone);
        free(batch2);
        free(batch1);
        free(alone);
    }
    free(c);
    free(base);
}

static void test_slices(void) {
    long first, last, next = 0;
    for (int k = 1; k <= 7; k++) {
        assure_slice(100, k, 7, &first, &last);
        ENSURE(first == next && last >= first);
        next = last;
    }
    ENSURE(next == 100);
    assure_slice(3, 5, 5, &first, &last);
    ENSURE(first == 2 && last == 3);
}

static const TestCase cases[] = {
    {"beta_inc", test_beta_inc},
    {"clopper_pearson", test_clopper_pearson},
    {"quantile", test_quantile},
    {"vary_parse", test_vary_parse},
    {"loguniform", test_loguniform},
    {"sampling", test_sampling},
    {"jobs_invariance", test_jobs_invariance},
    {"batch_equals_alone", test_batch_equals_alone},
    {"slices", test_slices},
    {0},
};

int main(int argc, char **argv) {
    return harness_main(argc, argv, cases);
}
