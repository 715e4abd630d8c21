#include "simbare.h"

#include "rk4.h"

double sim_bare_run(Sim *sim, long n) {
    DynCtx ctx = {.p = &sim->p, .c = &sim->dc, .u = &sim->u, .mode = TETHER_TAUT};
    dyn_ctx_finish(&ctx);
    int dim = dyn_size(&ctx);
    double dt = sim->def.dt, k1[X_COUNT];
    for (long k = 0; k < n; k++) {
        if (k % sim->ctrl_every == 0) {
            CtrlIn in = {.t = (double)k * dt,
                         .dt = sim->def.control_dt,
                         .p = &sim->p,
                         .meas = &sim->s,
                         .ref = &sim->ref,
                         .q = sim->q};
            sim->ctrl.ops->update(sim->ctrl.self, &in, &sim->u);
        }
        sim->q = dyn_derivs_x(&ctx, sim->x, k1);
        if (dim == ST_COUNT) {
            rk4_step(dyn_derivs_x_rk4, &ctx, sim->x, k1, ST_COUNT, dt); // as sim_step does
        } else {
            rk4_step(dyn_derivs_x_rk4, &ctx, sim->x, k1, dim, dt);
        }
        dyn_payload_to_x(&sim->s, sim->x + X_XP); // the payload is part of the model's state
    }
    double sum = 0.0;
    for (int i = 0; i < dim; i++) {
        sum += sim->x[i];
    }
    return sum;
}
