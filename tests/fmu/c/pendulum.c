/* A damped pendulum driven by a torque, with the integral of the tracking
 * error appended: x = [e_I, theta, omega],
 *   de_I/dt = theta - s,  dtheta/dt = omega,
 *   domega/dt = -(g/l) sin(theta) - d omega + k u.
 * Nonlinear; no uncertainty (f = 0). Parameters: g_over_l (vr 30), d (31), k (32). */
#include <math.h>

#include "model.h"

static const double P_DEFAULT[3] = {9.81, 0.5, 1.0};

static int phase(double t_k, double h) {
    (void)t_k;
    (void)h;
    return 0;
}

static double uncertainty(const double *p, int ph, const double *x) {
    (void)p;
    (void)ph;
    (void)x;
    return 0.0;
}

static void deriv(const double *p, int ph, const double *x, const double *u, double s,
                  double *dx) {
    (void)ph;
    dx[0] = x[1] - s;
    dx[1] = x[2];
    dx[2] = -p[0] * sin(x[1]) - p[1] * x[2] + p[2] * u[0];
}

const ModelDef MODEL = {3, 1, 3, P_DEFAULT, deriv, uncertainty, phase, 0, NULL};
