/* Example 1's abrupt changes, shared by the B747 test models: C_f = C_f0
 * scaled by 50 from t = 5 s and by 2 more from t = 25 s, each applied from
 * the first period whose start t_k >= t_change - h/2. */
#ifndef MANNHIL_TEST_EXAMPLE1_H
#define MANNHIL_TEST_EXAMPLE1_H

static const double CHANGE_T[2] = {5.0, 25.0};
static const double CHANGE_FACTOR[2] = {50.0, 2.0};

/* The phase in force during the period that starts at t_k. */
static int phase(double t_k, double h) {
    int p = 0;
    while (p < 2 && t_k >= CHANGE_T[p] - 0.5 * h) p++;
    return p;
}

/* C_f in phase `ph`, from its start value c_f0. */
static double c_f_in(double c_f0, int ph) {
    double c_f = c_f0;
    for (int i = 0; i < ph; i++) c_f = c_f * CHANGE_FACTOR[i];
    return c_f;
}

#endif
