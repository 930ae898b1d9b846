#ifndef MODEL_STATE_H
#define MODEL_STATE_H

typedef struct {
    double rig[6];   /* test rig body: displacement (3, m) and velocity (3, m/s), base frame */
} ModelState;

#endif
