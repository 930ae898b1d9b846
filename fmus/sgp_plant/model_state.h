#ifndef MODEL_STATE_H
#define MODEL_STATE_H

typedef struct {
    double y[12];   /* [pose X (6): x, y, z, alpha, beta, gamma; twist (6): v, w in the base frame] */
} ModelState;

#endif
