"""Fits q(f) = (2^f - 1)/f on |f| <= 1/2 with a degree-5 Chebyshev series (near
minimax), as used by domegen's f32 kernels (src/math.rs), and prints its power-basis
coefficients (constant first) and the worst relative errors of 2^f and 2^f - 1.

    python3 tests/reference/fit_exp2.py
"""
import numpy as np
from numpy.polynomial import chebyshev as C, polynomial as P

DEG = 5
nodes = 0.5 * np.cos(np.pi * (np.arange(2000) + 0.5) / 2000)
q = np.expm1(nodes * np.log(2)) / nodes
coef = C.cheb2poly(C.chebfit(2 * nodes, q, DEG)) * 2.0 ** np.arange(DEG + 1)
xs = np.linspace(-0.5, 0.5, 200001)
xs = xs[xs != 0]
approx = xs * P.polyval(xs, coef)
exact = np.expm1(xs * np.log(2))
print("coefficients:", [float(c) for c in coef])
print("max rel error 2^f - 1:", np.max(np.abs(approx - exact) / np.abs(exact)))
print("max rel error 2^f:", np.max(np.abs(1 + approx - 2 ** xs) / 2 ** xs))
