/* y = k u: no state, direct feedthrough. */
#include "model_api.h"

int model_check(Model *m) { (void)m; return 0; }

int model_start(Model *m) { (void)m; return 0; }

void model_outputs(Model *m) { m->r[VR_y] = m->r[VR_k] * m->r[VR_u]; }

int model_step(Model *m, double h) { (void)m; (void)h; return 0; }
