"""A nonlinear mass-spring-damper as a mannhil plant, written only against the plant SDK.

    m ẍ + c ẋ + k x + k3 x³ = u,    outputs [x (m), ẋ (m/s)], input u (force, N)

integrated by RK4 in 4 sub-steps per control period. The tracking-error
integral is not an output: the controller keeps it (controller.integrate_error = true).
"""

from mannhil_plant import Outputs, Simulator, serve

M, C, K, K3, SUBSTEPS = 1.0, 0.4, 4.0, 2.0, 4


class MassSpringDamper(Simulator):
    """m ẍ + c ẋ + k x + k3 x³ = u with m = 1 kg, c = 0.4 N·s/m, k = 4 N/m, k3 = 2 N/m³."""

    n_outputs, n_inputs = 2, 1
    u_min, u_max = (-20.0,), (20.0,)
    extra_names = ("spring_force_n",)
    plant_id = "msd m=1 c=0.4 k=4 k3=2"

    def reset(self, run):
        """At rest at x = 0."""
        self.x, self.v = 0.0, 0.0
        return self.outputs()

    def advance(self, u, h):
        """One period with the force u[0] held."""
        def f(x, v):
            return v, (u[0] - C * v - K * x - K3 * x**3) / M
        dt, x, v = h / SUBSTEPS, self.x, self.v
        for _ in range(SUBSTEPS):
            a = f(x, v)
            b = f(x + dt / 2 * a[0], v + dt / 2 * a[1])
            c = f(x + dt / 2 * b[0], v + dt / 2 * b[1])
            d = f(x + dt * c[0], v + dt * c[1])
            x += dt / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
            v += dt / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
        self.x, self.v = x, v
        return self.outputs()

    def outputs(self):
        """Position and velocity, and the spring's force as an extra signal."""
        return Outputs([self.x, self.v], extra=[K * self.x + K3 * self.x**3])


if __name__ == "__main__":
    serve(MassSpringDamper())
