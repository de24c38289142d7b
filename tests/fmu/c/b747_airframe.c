/* The Boeing-747's short-period airframe alone, as a physical plant's FMU
 * would model it: x = [alpha, q], one input, no command and no integrator,
 *   dx/dt = A x + B (u + f),
 * with example 1's matched uncertainty f = C_f x'x over these two states
 * (C_f0 = 0.1, scaled by 50 from t = 5 s and by 2 more from t = 25 s). A
 * controller with controller.integrate_error integrates alpha - s itself.
 * The command input (vr 19) exists and is ignored. Parameter 0 (vr 30) is C_f0. */
#include "example1.h"
#include "model.h"

static const double A[2][2] = {{-0.32, 0.86}, {-0.93, -0.43}};
static const double B[2] = {-0.02, -1.16};
static const double P_DEFAULT[1] = {0.1};

static double uncertainty(const double *p, int ph, const double *x) {
    double xtx = x[0] * x[0] + x[1] * x[1];
    return c_f_in(p[0], ph) * xtx;
}

static void deriv(const double *p, int ph, const double *x, const double *u, double s,
                  double *dx) {
    (void)s;
    double f = uncertainty(p, ph, x);
    for (int i = 0; i < 2; i++) dx[i] = A[i][0] * x[0] + A[i][1] * x[1] + B[i] * (u[0] + f);
}

const ModelDef MODEL = {2, 1, 1, P_DEFAULT, deriv, uncertainty, phase, 2, CHANGE_T};
