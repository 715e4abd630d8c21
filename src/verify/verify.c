#include "verify.h"

#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bounds.h"

const char *const verify_verdict_names[VERIFY_VERDICT_COUNT] = {"verified", "falsified", "unknown"};
const char *const verify_vnncomp_names[VERIFY_VERDICT_COUNT] = {"holds", "violated", "unknown"};

double verify_norm_input(const NnSpec *spec, int i, double signal) {
    return (signal - spec->in_offset[i]) / spec->in_scale[i];
}

double verify_command(const NnSpec *spec, int j, double y) {
    return spec->out_offset[j] + spec->out_scale[j] * y;
}

// a sub-box waiting: its signal ranges and the bounds of its parent (valid for it too)
typedef struct {
    double prio; // how far the parent's bounds were from the requirements (largest first)
    double *v;   // lo[nin], hi[nin], then the parent's lo[nreq], hi[nreq]
} Box;

typedef struct {
    const VerifyJob *job;
    const NnSpec *spec;
    const VerifyProperty *p;
    int nin, nreq, nout;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    Box *heap;
    size_t n, cap;
    int busy;
    bool stop, failed;
    long splits, boxes, evals;
    double lo[VERIFY_REQ_MAX], hi[VERIFY_REQ_MAX]; // union over the finished sub-boxes
    double slo[VERIFY_REQ_MAX], shi[VERIFY_REQ_MAX];
    double best_margin; // the smallest margin seen and its input
    double best[NN_IO_MAX];
    bool found;
    int broken;
    double cex[NN_IO_MAX], cex_cmd[NN_IO_MAX];
    char err[200];
} Search;

// --- evaluating inputs ----------------------------------------------------------------------

typedef struct {
    double slo[VERIFY_REQ_MAX], shi[VERIFY_REQ_MAX];
    double best_margin;
    double best[NN_IO_MAX];
    long evals;
    bool found;
    int broken;
    double cex[NN_IO_MAX], cex_cmd[NN_IO_MAX];
    double scratch[NN_SCRATCH_MAX];
} Probe;

static void probe_init(Probe *q, int nreq) {
    for (int r = 0; r < nreq; r++) {
        q->slo[r] = INFINITY;
        q->shi[r] = -INFINITY;
    }
    q->best_margin = INFINITY;
    q->evals = 0;
    q->found = false;
}

// the requirement's scale for margins: its width, or 1 when it is open or a point
static double req_scale(const VerifyReq *rq) {
    double w = rq->hi - rq->lo;
    return isfinite(w) && w > 0.0 ? w : 1.0;
}

// evaluate the signals sig as the controller would; true when a requirement breaks
static bool probe(const Search *s, Probe *q, const double *sig) {
    const NnSpec *spec = s->spec;
    double x[NN_IO_MAX], y[NN_IO_MAX], cmd[NN_IO_MAX];
    for (int i = 0; i < s->nin; i++) {
        x[i] = verify_norm_input(spec, i, sig[i]);
    }
    nn_eval(spec->net, x, y, q->scratch);
    for (int j = 0; j < s->nout; j++) {
        cmd[j] = verify_command(spec, j, y[j]);
    }
    q->evals++;
    double margin = INFINITY;
    int broken = -1;
    for (int r = 0; r < s->nreq; r++) {
        const VerifyReq *rq = &s->p->req[r];
        double c = cmd[rq->out];
        q->slo[r] = fmin(q->slo[r], c);
        q->shi[r] = fmax(q->shi[r], c);
        double m = isnan(c) ? -INFINITY : fmin(c - rq->lo, rq->hi - c) / req_scale(rq);
        if (m < margin) {
            margin = m;
        }
        if (broken < 0 && !(c >= rq->lo && c <= rq->hi)) {
            broken = r;
        }
    }
    if (margin < q->best_margin) {
        q->best_margin = margin;
        memcpy(q->best, sig, (size_t)s->nin * sizeof *sig);
    }
    if (broken >= 0 && !q->found) {
        q->found = true;
        q->broken = broken;
        memcpy(q->cex, sig, (size_t)s->nin * sizeof *sig);
        memcpy(q->cex_cmd, cmd, (size_t)s->nout * sizeof *cmd);
    }
    return broken >= 0;
}

static uint64_t splitmix(uint64_t *st) {
    uint64_t z = (*st += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *st) {
    return (double)(splitmix(st) >> 11) * 0x1.0p-53;
}

// n random inputs in the box [lo, hi], then a local search from the least margin seen: steps
// of a shrinking size, kept when the margin falls
static void probe_search(const Search *s, Probe *q, const double *lo, const double *hi, long n,
                         uint64_t seed) {
    uint64_t st = seed;
    double sig[NN_IO_MAX];
    for (long k = 0; k < n && !q->found; k++) {
        for (int i = 0; i < s->nin; i++) {
            sig[i] = lo[i] + (hi[i] - lo[i]) * uniform(&st);
            sig[i] = fmin(fmax(sig[i], lo[i]), hi[i]);
        }
        probe(s, q, sig);
    }
    double step = 0.25;
    for (long k = 0; k < n && !q->found && isfinite(q->best_margin); k++) {
        double m0 = q->best_margin;
        for (int i = 0; i < s->nin; i++) {
            double d = (hi[i] - lo[i]) * step * (2.0 * uniform(&st) - 1.0);
            sig[i] = fmin(fmax(q->best[i] + d, lo[i]), hi[i]);
        }
        probe(s, q, sig);
        if (!(q->best_margin < m0) && k % 32 == 31) {
            step = fmax(step * 0.5, 1e-6);
        }
    }
}

// merge a probe's findings into the search (its lock held)
static void probe_merge(Search *s, const Probe *q) {
    for (int r = 0; r < s->nreq; r++) {
        s->slo[r] = fmin(s->slo[r], q->slo[r]);
        s->shi[r] = fmax(s->shi[r], q->shi[r]);
    }
    s->evals += q->evals;
    if (q->best_margin < s->best_margin) {
        s->best_margin = q->best_margin;
        memcpy(s->best, q->best, (size_t)s->nin * sizeof *q->best);
    }
    if (q->found && !s->found) {
        s->found = true;
        s->broken = q->broken;
        memcpy(s->cex, q->cex, sizeof s->cex);
        memcpy(s->cex_cmd, q->cex_cmd, sizeof s->cex_cmd);
        s->stop = true;
    }
}

// --- bounding a sub-box ---------------------------------------------------------------------

typedef struct {
    VerifyBounder *b;
    double ylo[NN_IO_MAX], yhi[NN_IO_MAX];
    double *cl, *cu; // nout x nin coefficients
    double xlo[NN_IO_MAX], xhi[NN_IO_MAX];
    double clo[VERIFY_REQ_MAX], chi[VERIFY_REQ_MAX]; // command bounds per requirement
} Bounds;

// the certified bounds of every requirement's command over the signal box [lo, hi]
static void bound_box(const Search *s, Bounds *w, const double *lo, const double *hi) {
    const NnSpec *spec = s->spec;
    for (int i = 0; i < s->nin; i++) {
        // nnctrl_inputs' rounding is monotone in the signal: its ends bound the inputs it gives
        double a = verify_norm_input(spec, i, lo[i]), b = verify_norm_input(spec, i, hi[i]);
        w->xlo[i] = fmin(a, b);
        w->xhi[i] = fmax(a, b);
    }
    verify_bounds(w->b, w->xlo, w->xhi, w->ylo, w->yhi, w->cl, w->cu);
    for (int r = 0; r < s->nreq; r++) {
        int o = s->p->req[r].out;
        double sc = spec->out_scale[o], off = spec->out_offset[o];
        double a = verify_command(spec, o, sc >= 0.0 ? w->ylo[o] : w->yhi[o]);
        double b = verify_command(spec, o, sc >= 0.0 ? w->yhi[o] : w->ylo[o]);
        double ea = 2.0 * DBL_EPSILON * (fabs(off) + fabs(a - off));
        double eb = 2.0 * DBL_EPSILON * (fabs(off) + fabs(b - off));
        w->clo[r] = isnan(a) ? -INFINITY : nextafter(a - ea, -INFINITY);
        w->chi[r] = isnan(b) ? INFINITY : nextafter(b + eb, INFINITY);
    }
}

// how far the bounds of requirement r are outside it (<= 0: proved on the box)
static double excess(const Search *s, const Bounds *w, int r) {
    const VerifyReq *rq = &s->p->req[r];
    return fmax(rq->lo - w->clo[r], w->chi[r] - rq->hi) / req_scale(rq);
}

// the corner of the box where the linear bound of requirement r's command is least (low) or
// greatest: where its counterexample is likeliest
static void corner(const Search *s, const Bounds *w, int r, bool low, const double *lo,
                   const double *hi, double *sig) {
    const NnSpec *spec = s->spec;
    int o = s->p->req[r].out;
    // the command falls with y when its scale is negative: then the other bound leads
    bool use_lower = (spec->out_scale[o] >= 0.0) == low;
    const double *c = (use_lower ? w->cl : w->cu) + (size_t)o * s->nin;
    for (int i = 0; i < s->nin; i++) {
        bool x_up = (c[i] >= 0.0) != use_lower; // x at its top end moves the bound the right way
        bool sig_up = x_up == (spec->in_scale[i] > 0.0);
        sig[i] = sig_up ? hi[i] : lo[i];
    }
}

// --- the work queue: a heap of sub-boxes, the most promising first ---------------------------

static bool heap_push(Search *s, double prio, double *v) {
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 64;
        Box *h = realloc(s->heap, cap * sizeof *h);
        if (h == NULL) {
            return false;
        }
        s->heap = h;
        s->cap = cap;
    }
    size_t i = s->n++;
    while (i > 0 && s->heap[(i - 1) / 2].prio < prio) {
        s->heap[i] = s->heap[(i - 1) / 2];
        i = (i - 1) / 2;
    }
    s->heap[i] = (Box){prio, v};
    return true;
}

static Box heap_pop(Search *s) {
    Box top = s->heap[0], last = s->heap[--s->n];
    size_t i = 0;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= s->n) {
            break;
        }
        if (c + 1 < s->n && s->heap[c + 1].prio > s->heap[c].prio) {
            c++;
        }
        if (s->heap[c].prio <= last.prio) {
            break;
        }
        s->heap[i] = s->heap[c];
        i = c;
    }
    if (s->n > 0) {
        s->heap[i] = last;
    }
    return top;
}

static size_t box_doubles(const Search *s) {
    return 2 * (size_t)s->nin + 2 * (size_t)s->nreq;
}

// the bounds of a finished sub-box into the union (lock held)
static void unite(Search *s, const double *clo, const double *chi) {
    for (int r = 0; r < s->nreq; r++) {
        s->lo[r] = fmin(s->lo[r], clo[r]);
        s->hi[r] = fmax(s->hi[r], chi[r]);
    }
}

typedef struct {
    Search *s;
    Bounds w;
    Probe q;
} Worker;

static void *worker(void *arg) {
    Worker *wk = arg;
    Search *s = wk->s;
    const VerifyProperty *p = s->p;
    int nin = s->nin, nreq = s->nreq;
    double sig[NN_IO_MAX];
    pthread_mutex_lock(&s->mu);
    for (;;) {
        while (s->n == 0 && s->busy > 0 && !s->stop) {
            pthread_cond_wait(&s->cv, &s->mu);
        }
        if (s->stop || s->n == 0) {
            break;
        }
        Box box = heap_pop(s);
        s->busy++;
        pthread_mutex_unlock(&s->mu);

        double *lo = box.v, *hi = box.v + nin;
        bound_box(s, &wk->w, lo, hi);
        double worst = 0.0;
        for (int r = 0; r < nreq; r++) {
            worst = fmax(worst, excess(s, &wk->w, r));
        }
        probe_init(&wk->q, nreq);
        if (worst > 0.0) {
            // the counterexample search's cheap part: the middle and the corners the bounds
            // point at
            for (int i = 0; i < nin; i++) {
                sig[i] = lo[i] + 0.5 * (hi[i] - lo[i]);
            }
            probe(s, &wk->q, sig);
            for (int r = 0; r < nreq && !wk->q.found; r++) {
                const VerifyReq *rq = &p->req[r];
                if (wk->w.clo[r] < rq->lo) {
                    corner(s, &wk->w, r, true, lo, hi, sig);
                    probe(s, &wk->q, sig);
                }
                if (wk->w.chi[r] > rq->hi && !wk->q.found) {
                    corner(s, &wk->w, r, false, lo, hi, sig);
                    probe(s, &wk->q, sig);
                }
            }
        }
        // split along the input of the largest influence on the requirements not proved
        int dim = -1;
        if (worst > 0.0 && !wk->q.found) {
            double best = -1.0;
            for (int i = 0; i < nin; i++) {
                if (!(hi[i] > lo[i])) {
                    continue;
                }
                double infl = 0.0, wx = wk->w.xhi[i] - wk->w.xlo[i];
                for (int r = 0; r < nreq; r++) {
                    if (excess(s, &wk->w, r) > 0.0) {
                        int o = p->req[r].out;
                        infl += (fabs(wk->w.cl[(size_t)o * nin + i]) +
                                 fabs(wk->w.cu[(size_t)o * nin + i])) *
                                wx;
                    }
                }
                infl += 1e-300 * wx; // a tie of no influence: the widest
                if (infl > best) {
                    best = infl;
                    dim = i;
                }
            }
        }

        pthread_mutex_lock(&s->mu);
        s->boxes++;
        probe_merge(s, &wk->q);
        bool split = dim >= 0 && !s->stop && s->splits < s->job->splits;
        double *kid = NULL;
        if (split) {
            kid = malloc(box_doubles(s) * sizeof *kid);
            if (kid == NULL) {
                s->failed = s->stop = true;
                snprintf(s->err, sizeof s->err, "out of memory");
            }
        }
        if (split && kid != NULL) {
            s->splits++;
            size_t nd = box_doubles(s);
            memcpy(kid, box.v, nd * sizeof *kid);
            double mid = lo[dim] + 0.5 * (hi[dim] - lo[dim]);
            box.v[nin + dim] = mid; // the lower half in place, the upper half new
            kid[dim] = mid;
            memcpy(box.v + 2 * nin, wk->w.clo, (size_t)nreq * sizeof *kid);
            memcpy(box.v + 2 * nin + nreq, wk->w.chi, (size_t)nreq * sizeof *kid);
            memcpy(kid + 2 * nin, wk->w.clo, (size_t)nreq * sizeof *kid);
            memcpy(kid + 2 * nin + nreq, wk->w.chi, (size_t)nreq * sizeof *kid);
            if (!heap_push(s, worst, box.v) || !heap_push(s, worst, kid)) {
                s->failed = s->stop = true;
                snprintf(s->err, sizeof s->err, "out of memory");
            }
            box.v = NULL;
        } else {
            unite(s, wk->w.clo, wk->w.chi);
            free(box.v);
        }
        s->busy--;
        pthread_cond_broadcast(&s->cv);
    }
    pthread_cond_broadcast(&s->cv);
    pthread_mutex_unlock(&s->mu);
    return NULL;
}

int verify_run(const VerifyJob *job, VerifyResult *res, char *err, size_t errsz) {
    const NnSpec *spec = job->spec;
    const VerifyProperty *p = job->prop;
    memset(res, 0, sizeof *res);
    res->broken = -1;
    Search *s = calloc(1, sizeof *s);
    int jobs = job->jobs < 1 ? 1 : job->jobs;
    Worker *wk = calloc((size_t)jobs, sizeof *wk);
    pthread_t *th = calloc((size_t)jobs, sizeof *th);
    int rc = -1, started = 0;
    if (s == NULL || wk == NULL || th == NULL) {
        snprintf(err, errsz, "out of memory");
        goto out;
    }
    *s = (Search){.job = job,
                  .spec = spec,
                  .p = p,
                  .nin = spec->nin,
                  .nreq = p->nreq,
                  .nout = spec->nout,
                  .best_margin = INFINITY};
    pthread_mutex_init(&s->mu, NULL);
    pthread_cond_init(&s->cv, NULL);
    for (int r = 0; r < p->nreq; r++) {
        s->lo[r] = s->slo[r] = INFINITY;
        s->hi[r] = s->shi[r] = -INFINITY;
    }
    for (int t = 0; t < jobs; t++) {
        wk[t].s = s;
        wk[t].w.b = verify_bounder_new(spec->net, err, errsz);
        wk[t].w.cl = malloc((size_t)spec->nout * (size_t)spec->nin * sizeof(double));
        wk[t].w.cu = malloc((size_t)spec->nout * (size_t)spec->nin * sizeof(double));
        if (wk[t].w.b == NULL || wk[t].w.cl == NULL || wk[t].w.cu == NULL) {
            if (wk[t].w.b != NULL) {
                snprintf(err, errsz, "out of memory");
            }
            goto out;
        }
    }

    // the whole box: its bounds, then the sampled search before any split
    const double *lo = p->lo, *hi = p->hi;
    bound_box(s, &wk[0].w, lo, hi);
    double root_lo[VERIFY_REQ_MAX], root_hi[VERIFY_REQ_MAX];
    memcpy(root_lo, wk[0].w.clo, sizeof root_lo);
    memcpy(root_hi, wk[0].w.chi, sizeof root_hi);
    Probe *q = &wk[0].q;
    probe_init(q, p->nreq);
    double mid[NN_IO_MAX];
    for (int i = 0; i < s->nin; i++) {
        mid[i] = lo[i] + 0.5 * (hi[i] - lo[i]);
    }
    probe(s, q, mid);
    probe_search(s, q, lo, hi, job->samples, job->seed);
    probe_merge(s, q);

    if (!s->found) {
        double *v = malloc(box_doubles(s) * sizeof *v);
        if (v == NULL || !heap_push(s, 0.0, v)) {
            free(v);
            snprintf(err, errsz, "out of memory");
            goto out;
        }
        memcpy(v, lo, (size_t)s->nin * sizeof *v);
        memcpy(v + s->nin, hi, (size_t)s->nin * sizeof *v);
        for (int t = 0; t < jobs; t++) {
            if (pthread_create(&th[t], NULL, worker, &wk[t]) != 0) {
                pthread_mutex_lock(&s->mu);
                s->stop = s->failed = true;
                snprintf(s->err, sizeof s->err, "cannot start a thread");
                pthread_cond_broadcast(&s->cv);
                pthread_mutex_unlock(&s->mu);
                break;
            }
            started++;
        }
        for (int t = 0; t < started; t++) {
            pthread_join(th[t], NULL);
        }
        if (s->failed) {
            snprintf(err, errsz, "%s", s->err);
            goto out;
        }
    }
    // sub-boxes left when the search stopped: their parents' bounds hold for them
    while (s->n > 0) {
        Box b = heap_pop(s);
        unite(s, b.v + 2 * s->nin, b.v + 2 * s->nin + s->nreq);
        free(b.v);
    }
    bool proved = !s->found;
    for (int r = 0; r < p->nreq && proved; r++) {
        proved = s->lo[r] >= p->req[r].lo && s->hi[r] <= p->req[r].hi;
    }
    if (!s->found && !proved) {
        // before saying unknown: sample again, and search from the least margin seen
        probe_init(q, p->nreq);
        q->best_margin = s->best_margin;
        memcpy(q->best, s->best, sizeof q->best);
        probe_search(s, q, lo, hi, job->samples > 0 ? 4 * job->samples : 4000,
                     job->seed ^ 0x5bd1e995u);
        probe_merge(s, q);
    }
    res->verdict = s->found ? VERIFY_FALSIFIED : proved ? VERIFY_VERIFIED : VERIFY_UNKNOWN;
    for (int r = 0; r < p->nreq; r++) {
        res->lo[r] = s->found ? root_lo[r] : s->lo[r];
        res->hi[r] = s->found ? root_hi[r] : s->hi[r];
        res->sample_lo[r] = s->slo[r];
        res->sample_hi[r] = s->shi[r];
    }
    res->splits = s->splits;
    res->boxes = s->boxes;
    res->evals = s->evals;
    if (s->found) {
        res->broken = s->broken;
        memcpy(res->cex, s->cex, sizeof res->cex);
        memcpy(res->cex_cmd, s->cex_cmd, sizeof res->cex_cmd);
    }
    rc = 0;

out:
    if (s != NULL) {
        while (s->n > 0) {
            free(heap_pop(s).v);
        }
        free(s->heap);
        if (s->job != NULL) {
            pthread_mutex_destroy(&s->mu);
            pthread_cond_destroy(&s->cv);
        }
    }
    for (int t = 0; wk != NULL && t < jobs; t++) {
        verify_bounder_free(wk[t].w.b);
        free(wk[t].w.cl);
        free(wk[t].w.cu);
    }
    free(th);
    free(wk);
    free(s);
    return rc;
}
