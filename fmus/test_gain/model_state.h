/* test_gain has no state. */
#ifndef MODEL_STATE_H
#define MODEL_STATE_H

typedef struct {
    int unused;   /* C has no empty structs */
} ModelState;

#endif
