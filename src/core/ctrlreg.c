#include "ctrlreg.h"

#include <math.h>

#include "sim.h"

static void cascade_init_def(void *self, const SimDef *def) {
    cascade_init(self, def->gains);
}

static void openloop_init_def(void *self, const SimDef *def) {
    openloop_init(self, def->rows, def->nrows);
}

// the network flies from the start when controller.type names it; with a network configured
// under type pid, the cascade flies until something hands over (a key, a scenario step)
static void nnctrl_init_def(void *self, const SimDef *def) {
    long every = def->nn.period > 0.0 ? lround(def->nn.period / def->control_dt) : 1;
    nnctrl_init(self, &def->nn, def->gains, def->controller == CTRL_NN, every);
}

const CtrlKind ctrl_kinds[CTRL_TYPE_COUNT] = {
    [CTRL_PID] = {&cascade_ops, cascade_init_def},
    [CTRL_OPEN_LOOP] = {&openloop_ops, openloop_init_def},
    [CTRL_NN] = {&nnctrl_ops, nnctrl_init_def},
};

const char *const ctrl_type_names[CTRL_TYPE_COUNT + 1] = {
    [CTRL_PID] = "pid",
    [CTRL_OPEN_LOOP] = "open_loop",
    [CTRL_NN] = "nn",
    [CTRL_TYPE_COUNT] = NULL,
};

int ctrl_make(ControllerType t, CtrlStore *store, const SimDef *def, Controller *out) {
    if ((int)t < 0 || t >= CTRL_TYPE_COUNT) {
        return -1;
    }
    ctrl_kinds[t].init(store, def);
    *out = (Controller){.ops = ctrl_kinds[t].ops, .self = store};
    return 0;
}
