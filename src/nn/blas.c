#include "blas.h"

#include <cblas.h>
#include <pthread.h>
#include <string.h>

#include "kernels.h"

static pthread_once_t one_thread = PTHREAD_ONCE_INIT;

// the batch parallelises over flights itself: OpenBLAS stays on the caller's thread
static void set_one_thread(void) {
    openblas_set_num_threads(1);
}

size_t nn_blas_scratch_doubles(const Net *net, size_t n) {
    return 2 * n * (size_t)net->width;
}

// y = W x + b over rows rows: the biases copied into y, then y += X W^T in one dgemm
static void dense_blas(const NnLayer *l, size_t rows, const double *x, double *y) {
    size_t no = (size_t)l->n_out;
    if (l->b != NULL) {
        for (size_t r = 0; r < rows; r++) {
            memcpy(y + r * no, l->b, no * sizeof *y);
        }
    }
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (blasint)rows, l->n_out, l->n_in, 1.0, x,
                l->n_in, l->w, l->n_in, l->b != NULL ? 1.0 : 0.0, y, l->n_out);
}

void nn_eval_batch_blas(const Net *net, size_t n, const double *x, double *y, double *scratch) {
    pthread_once(&one_thread, set_one_thread);
    if (n == 0) {
        return;
    }
    const double *in = x;
    double *buf[2] = {scratch, scratch + n * (size_t)net->width};
    for (int k = 0; k < net->nlayers; k++) {
        const NnLayer *l = &net->layers[k];
        double *out = k == net->nlayers - 1 ? y : buf[k & 1];
        if (l->kind == NN_DENSE) {
            dense_blas(l, n, in, out);
        } else {
            nn_layer_rows(l, n, in, out);
        }
        in = out;
    }
}

const char *nn_blas_name(void) {
    return openblas_get_config();
}
