#!/usr/bin/env python3
"""Body force and boundary tractions for a manufactured displacement field.

Prints, in meshtie's expression syntax, the body force f = -div sigma(u) and
the tractions sigma(u) n on the six faces of an axis-parallel box, for an
isotropic material (E, nu). Used to write tests/static/manufactured_*.prm.

    python3 scripts/manufactured.py [E nu]
"""
import sys
import sympy as sp

x, y, z = sp.symbols("x y z")
E = sp.Rational(sys.argv[1]) if len(sys.argv) > 1 else sp.Integer(1)
nu = sp.Rational(sys.argv[2]) if len(sys.argv) > 2 else sp.Rational(3, 10)
lam = E * nu / ((1 + nu) * (1 - 2 * nu))
mu = E / (2 * (1 + nu))

u = sp.Matrix([sp.sin(x + 2 * y) * sp.cos(z) / 10,
               sp.cos(x) * sp.sin(y + z) / 10,
               sp.sin(x * y + z) / 10])
X = [x, y, z]
grad = sp.Matrix(3, 3, lambda i, j: sp.diff(u[i], X[j]))
eps = (grad + grad.T) / 2
sigma = lam * eps.trace() * sp.eye(3) + 2 * mu * eps
f = -sp.Matrix([sum(sp.diff(sigma[i, j], X[j]) for j in range(3)) for i in range(3)])


def expr(e):
    return sp.sstr(sp.simplify(e)).replace("**", "^")


print("Exact displacement =", "; ".join(expr(c) for c in u))
print("Body force =", "; ".join(expr(c) for c in f))
for name, n in [("x=max", (1, 0, 0)), ("y=max", (0, 1, 0)), ("z=max", (0, 0, 1))]:
    t = sigma * sp.Matrix(n)
    print(f"Traction {name} =", "; ".join(expr(c) for c in t))
