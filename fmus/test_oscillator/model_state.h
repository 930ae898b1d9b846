#ifndef MODEL_STATE_H
#define MODEL_STATE_H

typedef struct {
    double x;   /* position, m */
    double v;   /* velocity, m/s */
} ModelState;

#endif
