// The .nnet text format of sisl/NNet (github.com/sisl/NNet, utils/writeNNet.py): leading "//"
// comment lines; "numLayers,inputSize,outputSize,maxLayerSize,"; the numLayers+1 layer sizes;
// an unused flag line; the input minimums; the input maximums; the means and the ranges
// (inputSize+1 each, the last for every output); then for each layer its weight rows, one row
// a line, and its biases, one a line. Hidden layers are ReLU, the output layer linear. Inputs
// are clipped to [min, max] and normalised to (x - mean) / range; outputs are y * range + mean.
// As the format's own C reader does, numbers after the layer sizes are ignored; and, as the
// ARCH-COMP benchmark files are written, four normalisation lines of a lone 0 mean none.
#include <ctype.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats.h"

// a cursor over the text, line by line
typedef struct {
    const char *name;
    const char *p, *end;
    int line;            // number of the line last returned
    const char *ls, *le; // that line, without its end
    char *err;
    size_t errsz;
} Reader;

// the next line that is not blank into r->ls..r->le; false at the end of the text
static bool next_line(Reader *r) {
    while (r->p < r->end) {
        const char *s = r->p, *e = memchr(s, '\n', (size_t)(r->end - s));
        if (e == NULL) {
            e = r->end;
        }
        r->p = e < r->end ? e + 1 : e;
        r->line++;
        const char *t = s;
        while (t < e && isspace((unsigned char)*t)) {
            t++;
        }
        if (t < e) {
            r->ls = s;
            r->le = e;
            return true;
        }
    }
    r->line++;
    return false;
}

// how many numbers a line may hold
typedef enum {
    ROW_EXACT,    // exactly n
    ROW_AT_LEAST, // n or more, the rest ignored
    ROW_OR_ONE,   // n, or a single number (the caller decides what it means)
} RowMode;

// the next line as n numbers into v (what names the line's content for messages); *gotp (when
// not NULL) receives how many the line held
static bool read_row_mode(Reader *r, int n, double *v, const char *what, RowMode mode, int *gotp) {
    if (!next_line(r)) {
        nn_fail(r->err, r->errsz, "%s:%d: file ends early (expected %s)", r->name, r->line, what);
        return false;
    }
    int got = 0;
    const char *s = r->ls;
    while (s < r->le) {
        const char *c = memchr(s, ',', (size_t)(r->le - s));
        const char *fe = c != NULL ? c : r->le;
        const char *a = s, *b = fe;
        while (a < b && isspace((unsigned char)*a)) {
            a++;
        }
        while (b > a && isspace((unsigned char)b[-1])) {
            b--;
        }
        s = c != NULL ? c + 1 : r->le;
        if (a == b) {
            // nothing after the last comma (the writer's trailing comma) is fine
            if (c == NULL) {
                break;
            }
            nn_fail(r->err, r->errsz, "%s:%d: empty field %d", r->name, r->line, got + 1);
            return false;
        }
        char buf[64];
        size_t len = (size_t)(b - a);
        char *stop = NULL;
        double x = NAN;
        if (len < sizeof buf) {
            memcpy(buf, a, len);
            buf[len] = '\0';
            x = strtod(buf, &stop);
        }
        if (len >= sizeof buf || stop != buf + len) {
            nn_fail(r->err, r->errsz, "%s:%d: '%.*s' is not a number", r->name, r->line,
                    (int)(len < 32 ? len : 32), a);
            return false;
        }
        if (!isfinite(x)) {
            nn_fail(r->err, r->errsz, "%s:%d: number %d is not finite", r->name, r->line, got + 1);
            return false;
        }
        if (got < n) {
            v[got] = x;
        }
        got++;
    }
    if (gotp != NULL) {
        *gotp = got;
    }
    bool ok = got == n || (mode == ROW_AT_LEAST && got > n) || (mode == ROW_OR_ONE && got == 1);
    if (!ok) {
        nn_fail(r->err, r->errsz, "%s:%d: expected %d number%s, got %d", r->name, r->line, n,
                n == 1 ? "" : "s", got);
        return false;
    }
    return true;
}

static bool read_row(Reader *r, int n, double *v, const char *what) {
    return read_row_mode(r, n, v, what, ROW_EXACT, NULL);
}

// the pieces read so far (freed together)
typedef struct {
    int *sizes;
    double *mins, *maxes, *means, *ranges, *w, *b, *tmp, *a, *c;
} Parts;

static void parts_free(Parts *p) {
    free(p->sizes);
    free(p->mins);
    free(p->maxes);
    free(p->means);
    free(p->ranges);
    free(p->w);
    free(p->b);
    free(p->tmp);
    free(p->a);
    free(p->c);
}

// push l onto net, the error prefixed with the file's name
static bool push(Net *net, const NnLayer *l, const char *name, char *err, size_t errsz) {
    char e[256];
    if (nn_push(net, l, e, sizeof e) != 0) {
        nn_fail(err, errsz, "%s: %s", name, e);
        return false;
    }
    return true;
}

static Net *read_nnet(Reader *r, Parts *p, Net **netp) {
    const char *name = r->name;
    char *err = r->err;
    size_t errsz = r->errsz;
    // leading comment lines
    const char *save_p;
    int save_line;
    do {
        save_p = r->p;
        save_line = r->line;
        if (!next_line(r)) {
            return nn_fail(err, errsz, "%s:%d: file ends early (expected the sizes line)", name,
                           r->line);
        }
        const char *t = r->ls;
        while (isspace((unsigned char)*t)) {
            t++;
        }
        if (r->le - t < 2 || t[0] != '/' || t[1] != '/') {
            break;
        }
    } while (true);
    r->p = save_p;
    r->line = save_line;

    double hdr[4];
    if (!read_row(r, 4, hdr, "numLayers,inputSize,outputSize,maxLayerSize")) {
        return NULL;
    }
    for (int i = 0; i < 4; i++) {
        if (hdr[i] != floor(hdr[i]) || hdr[i] < 1 || hdr[i] > (i == 0 ? 1000 : NN_WIDTH_MAX)) {
            static const char *const what[] = {"numLayers", "inputSize", "outputSize",
                                               "maxLayerSize"};
            return nn_fail(err, errsz, "%s:%d: %s %g is not a whole number from 1 to %d", name,
                           r->line, what[i], hdr[i], i == 0 ? 1000 : NN_WIDTH_MAX);
        }
    }
    int nl = (int)hdr[0], nin = (int)hdr[1], nout = (int)hdr[2];
    double sz[1001];
    if (!read_row_mode(r, nl + 1, sz, "the layer sizes", ROW_AT_LEAST, NULL)) {
        return NULL;
    }
    p->sizes = malloc(sizeof *p->sizes * (size_t)(nl + 1));
    if (p->sizes == NULL) {
        return nn_fail(err, errsz, "%s: out of memory", name);
    }
    for (int i = 0; i <= nl; i++) {
        if (sz[i] != floor(sz[i]) || sz[i] < 1 || sz[i] > NN_WIDTH_MAX) {
            return nn_fail(err, errsz, "%s:%d: layer size %g is not a whole number from 1 to %d",
                           name, r->line, sz[i], NN_WIDTH_MAX);
        }
        p->sizes[i] = (int)sz[i];
    }
    if (p->sizes[0] != nin || p->sizes[nl] != nout) {
        return nn_fail(err, errsz,
                       "%s:%d: layer sizes run from %d to %d, the first line says %d inputs and "
                       "%d outputs",
                       name, r->line, p->sizes[0], p->sizes[nl], nin, nout);
    }
    // the unused flag line
    if (!next_line(r)) {
        return nn_fail(err, errsz, "%s:%d: file ends early (expected the flag line)", name,
                       r->line);
    }
    p->mins = malloc(sizeof(double) * (size_t)nin);
    p->maxes = malloc(sizeof(double) * (size_t)nin);
    p->means = malloc(sizeof(double) * (size_t)(nin + 1));
    p->ranges = malloc(sizeof(double) * (size_t)(nin + 1));
    p->a = malloc(sizeof(double) * NN_WIDTH_MAX);
    p->c = malloc(sizeof(double) * NN_WIDTH_MAX);
    if (p->mins == NULL || p->maxes == NULL || p->means == NULL || p->ranges == NULL ||
        p->a == NULL || p->c == NULL) {
        return nn_fail(err, errsz, "%s: out of memory", name);
    }
    // the four normalisation lines; each a lone 0 (as some converters write) means none
    double *rows[4] = {p->mins, p->maxes, p->means, p->ranges};
    static const char *const row_what[4] = {"the input minimums", "the input maximums", "the means",
                                            "the ranges"};
    int lines[4], got[4], lone = 0;
    for (int k = 0; k < 4; k++) {
        int n = k < 2 ? nin : nin + 1;
        if (!read_row_mode(r, n, rows[k], row_what[k], ROW_OR_ONE, &got[k])) {
            return NULL;
        }
        lines[k] = r->line;
        lone += got[k] == 1 && rows[k][0] == 0;
    }
    bool norm = lone < 4;
    for (int k = 0; k < 4 && norm; k++) {
        int n = k < 2 ? nin : nin + 1;
        if (got[k] != n) {
            return nn_fail(err, errsz, "%s:%d: expected %d number%s, got %d", name, lines[k], n,
                           n == 1 ? "" : "s", got[k]);
        }
    }
    for (int i = 0; i < nin && norm; i++) {
        if (p->mins[i] > p->maxes[i]) {
            return nn_fail(err, errsz, "%s:%d: input %d: maximum %g is below minimum %g", name,
                           lines[1], i + 1, p->maxes[i], p->mins[i]);
        }
    }
    for (int i = 0; i <= nin && norm; i++) {
        if (p->ranges[i] == 0) {
            return nn_fail(err, errsz, "%s:%d: range %d is zero", name, lines[3], i + 1);
        }
    }

    Net *net = *netp = nn_create(nin);
    if (net == NULL) {
        return nn_fail(err, errsz, "%s: out of memory", name);
    }
    // inputs clipped, then normalised
    NnLayer clip = {.kind = NN_CLIP, .n_in = nin, .n_out = nin, .lo = p->mins, .hi = p->maxes};
    snprintf(clip.name, sizeof clip.name, "input range");
    for (int i = 0; i < nin; i++) {
        p->a[i] = 1.0 / p->ranges[i];
        p->c[i] = -p->means[i] / p->ranges[i];
    }
    NnLayer scale = {.kind = NN_AFFINE, .n_in = nin, .n_out = nin, .a = p->a, .b = p->c};
    snprintf(scale.name, sizeof scale.name, "input normalisation");
    if (norm && (!push(net, &clip, name, err, errsz) || !push(net, &scale, name, err, errsz))) {
        return NULL;
    }
    for (int k = 0; k < nl; k++) {
        int ni = p->sizes[k], no = p->sizes[k + 1];
        free(p->w);
        free(p->b);
        p->w = malloc(sizeof(double) * (size_t)ni * (size_t)no);
        p->b = malloc(sizeof(double) * (size_t)no);
        if (p->w == NULL || p->b == NULL) {
            return nn_fail(err, errsz, "%s: out of memory", name);
        }
        char what[64];
        snprintf(what, sizeof what, "layer %d's weights", k + 1);
        for (int j = 0; j < no; j++) {
            if (!read_row(r, ni, p->w + (size_t)j * (size_t)ni, what)) {
                return NULL;
            }
        }
        snprintf(what, sizeof what, "layer %d's biases", k + 1);
        for (int j = 0; j < no; j++) {
            if (!read_row(r, 1, p->b + j, what)) {
                return NULL;
            }
        }
        NnLayer d = {.kind = NN_DENSE, .n_in = ni, .n_out = no, .w = p->w, .b = p->b};
        snprintf(d.name, sizeof d.name, "layer %d", k + 1);
        if (!push(net, &d, name, err, errsz)) {
            return NULL;
        }
        if (k + 1 < nl) {
            NnLayer relu = {.kind = NN_RELU, .n_in = no, .n_out = no};
            snprintf(relu.name, sizeof relu.name, "layer %d relu", k + 1);
            if (!push(net, &relu, name, err, errsz)) {
                return NULL;
            }
        }
    }
    if (next_line(r)) {
        return nn_fail(err, errsz, "%s:%d: unexpected text after the last layer's biases", name,
                       r->line);
    }
    // outputs scaled back
    for (int j = 0; j < nout; j++) {
        p->a[j] = p->ranges[nin];
        p->c[j] = p->means[nin];
    }
    NnLayer out = {.kind = NN_AFFINE, .n_in = nout, .n_out = nout, .a = p->a, .b = p->c};
    snprintf(out.name, sizeof out.name, "output scaling");
    if (norm && !push(net, &out, name, err, errsz)) {
        return NULL;
    }
    char e[256];
    if (nn_finalize(net, e, sizeof e) != 0) {
        return nn_fail(err, errsz, "%s: %s", name, e);
    }
    return net;
}

Net *nn_nnet_read(const char *name, const unsigned char *data, size_t len, char *err,
                  size_t errsz) {
    Reader r = {.name = name,
                .p = (const char *)data,
                .end = (const char *)data + len,
                .err = err,
                .errsz = errsz};
    Parts p = {0};
    Net *net = NULL;
    Net *done = read_nnet(&r, &p, &net);
    parts_free(&p);
    if (done == NULL) {
        nn_free(net);
    }
    return done;
}

// --- writing ---------------------------------------------------------------------------------

// v as the text that reads back to it: %.9g for a float32 value, %.17g for any other double
static void put_num(FILE *f, double v) {
    float fv = (float)v;
    fprintf(f, (double)fv == v ? "%.9g," : "%.17g,", v);
}

int nn_nnet_write(const Net *net, FILE *f, char *err, size_t errsz) {
    if (net == NULL || net->nlayers < 1) {
        nn_fail(err, errsz, "no network to write");
        return -1;
    }
    // dense, relu, dense, relu, ..., dense
    int ndense = 0, maxw = net->n_in;
    for (int k = 0; k < net->nlayers; k++) {
        const NnLayer *l = &net->layers[k];
        bool want_dense = k % 2 == 0;
        bool last = k == net->nlayers - 1;
        if (want_dense ? l->kind != NN_DENSE : (l->kind != NN_RELU || last)) {
            nn_fail(err, errsz,
                    ".nnet holds dense layers with a ReLU after each but the last: layer %d%s%s%s "
                    "(%s) does not fit",
                    k + 1, l->name[0] ? " '" : "", l->name, l->name[0] ? "'" : "",
                    nn_layer_kind_names[l->kind]);
            return -1;
        }
        ndense += want_dense;
        maxw = l->n_out > maxw ? l->n_out : maxw;
    }
    if (f == NULL) {
        return 0;
    }
    fprintf(f,
            "// Neural Network File Format (sisl/NNet): %d dense layers, ReLU between them, "
            "no normalisation\n",
            ndense);
    fprintf(f, "%d,%d,%d,%d,\n", ndense, net->n_in, net->n_out, maxw);
    fprintf(f, "%d,", net->n_in);
    for (int k = 0; k < net->nlayers; k += 2) {
        fprintf(f, "%d,", net->layers[k].n_out);
    }
    fputs("\n0,\n", f);
    // input bounds that clip nothing, means 0 and ranges 1 (the outputs' too)
    for (int pass = 0; pass < 4; pass++) {
        int n = pass < 2 ? net->n_in : net->n_in + 1;
        for (int i = 0; i < n; i++) {
            fputs(pass == 0   ? "-3.40282347e+38,"
                  : pass == 1 ? "3.40282347e+38,"
                  : pass == 2 ? "0,"
                              : "1,",
                  f);
        }
        fputc('\n', f);
    }
    for (int k = 0; k < net->nlayers; k += 2) {
        const NnLayer *l = &net->layers[k];
        for (int j = 0; j < l->n_out; j++) {
            for (int i = 0; i < l->n_in; i++) {
                put_num(f, l->w[(size_t)j * (size_t)l->n_in + (size_t)i]);
            }
            fputc('\n', f);
        }
        for (int j = 0; j < l->n_out; j++) {
            put_num(f, l->b != NULL ? l->b[j] : 0.0);
            fputc('\n', f);
        }
    }
    return 0;
}
