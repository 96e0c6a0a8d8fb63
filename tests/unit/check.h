// A check that prints what it checked and fails the test (exit 1) if it does
// not hold.
#ifndef meshtie_tests_unit_check_h
#define meshtie_tests_unit_check_h

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

namespace unit
{
  inline int failures = 0;

  inline void
  check(const bool ok, const std::string &what)
  {
    std::cout << (ok ? "ok: " : "FAILED: ") << what << '\n';
    if (!ok)
      ++failures;
  }

  /** |a - b| <= tol (1 + |b|). */
  inline bool
  near(const double a, const double b, const double tol)
  {
    return std::abs(a - b) <= tol * (1 + std::abs(b));
  }

  inline int
  finish()
  {
    std::cout << (failures == 0 ? "all checks passed" : "checks failed")
              << '\n';
    return failures == 0 ? 0 : 1;
  }
} // namespace unit

#endif
