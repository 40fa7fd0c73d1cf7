// The composite Simpson rule, the tests' own quadrature (independent of the Gauss-Legendre
// pieces host/physics/dipole.cpp integrates with).
#pragma once

namespace sss::test {

// Integral of f over [a, b] with n (even) intervals.
template <class F>
double simpson(const F& f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
  return sum * h / 3.0;
}

}  // namespace sss::test
