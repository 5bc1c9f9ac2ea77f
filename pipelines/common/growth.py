"""The linear growing mode D(a) of a Friedmann background (matter, curvature and Lambda),
normalised to D(1) = 1: D ~ E(a) int_0^a dx / (x E(x))^3. Shared by the box pipeline and its
tests; the simulator's own (core/cosmology) agrees with it to 1e-8."""
import numpy as np


def growth(a, omega0, omega_lambda):
    E = lambda x: np.sqrt(omega0 / x**3 + (1 - omega0 - omega_lambda) / x**2 + omega_lambda)

    def unnormalised(b):
        x = np.linspace(0, b, 200001)[1:]
        y = np.concatenate([[0.0], 1 / (x * E(x)) ** 3])  # ~ x^1.5 near 0
        return E(b) * np.trapz(y, dx=b / 200000)

    return unnormalised(a) / unnormalised(1.0)
