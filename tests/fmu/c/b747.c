/* The paper's Boeing-747 longitudinal model (0.8 Mach, 6000 m) with the
 * integrator of the angle-of-attack error: x = [e_I, alpha, q], one input,
 *   dx/dt = A x + B (u + f) + B_r s,
 * and example 1's matched uncertainty f = C_f x'x, C_f = C_f0 (0.1) scaled by
 * 50 from t = 5 s and by 2 more from t = 25 s (applied from the first period
 * whose start t_k >= t_change - h/2). Parameter 0 (vr 30) is C_f0. */
#include "example1.h"
#include "model.h"

static const double A[3][3] = {{0.0, 1.0, 0.0}, {0.0, -0.32, 0.86}, {0.0, -0.93, -0.43}};
static const double B[3] = {0.0, -0.02, -1.16};
static const double BR[3] = {-1.0, 0.0, 0.0};
static const double P_DEFAULT[1] = {0.1};

static double uncertainty(const double *p, int ph, const double *x) {
    double xtx = 0.0;
    for (int i = 0; i < 3; i++) xtx += x[i] * x[i];
    return c_f_in(p[0], ph) * xtx;
}

static void deriv(const double *p, int ph, const double *x, const double *u, double s,
                  double *dx) {
    double f = uncertainty(p, ph, x);
    for (int i = 0; i < 3; i++) {
        double acc = BR[i] * s;
        for (int j = 0; j < 3; j++) acc += A[i][j] * x[j];
        acc += B[i] * (u[0] + f);
        dx[i] = acc;
    }
}

const ModelDef MODEL = {3, 1, 1, P_DEFAULT, deriv, uncertainty, phase, 2, CHANGE_T};
