/**
 * Number formatting for meshtie's progress lines: a fixed number of
 * significant digits, and vectors whose round-off entries print as 0, so
 * that the lines are stable across runs and numbers of ranks.
 */
#ifndef meshtie_base_format_h
#define meshtie_base_format_h

#include <deal.II/base/tensor.h>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace meshtie
{
  /**
   * The significant digits of num() when none are given: 7, fewer after a
   * solve whose residual sits at its round-off floor (the solution is not
   * accurate to 7 digits then, and the digits would change with the machine).
   */
  inline unsigned int &
  default_digits()
  {
    static unsigned int digits = 7;
    return digits;
  }

  /**
   * @p x with @p digits significant digits. Seven by default: the tests
   * compare with a relative tolerance of 2e-6 (tests/README.md), so a
   * round-off change of the last digit never fails and a change of the
   * physics at the 1e-5 level always does.
   */
  inline std::string
  num(const double x, const unsigned int digits = 0)
  {
    std::ostringstream o;
    o << std::setprecision(digits > 0 ? digits : default_digits()) << x;
    return o.str();
  }

  /**
   * @p x, or "< bound" when |x| is below @p bound: for figures that are zero
   * up to round-off (errors of an exact patch test, jumps of a rigid motion),
   * whose digits change from machine to machine.
   */
  inline std::string
  num_or_below(const double       x,
               const double       bound,
               const unsigned int digits = 0)
  {
    if (std::abs(x) < bound)
      {
        std::ostringstream o;
        o << "< " << bound;
        return o.str();
      }
    return num(x, digits);
  }

  /** A fraction as a whole percentage: 0.374 -> "37 %". */
  inline std::string
  percent(const double x)
  {
    return std::to_string(int(std::lround(100 * x))) + " %";
  }

  /** Three numbers; entries below 1e-10 of @p scale print as 0 (round-off). */
  inline std::string
  vec(const dealii::Tensor<1, 3> &v,
      const double                scale  = 0,
      const unsigned int          digits = 0)
  {
    std::string s;
    for (unsigned int d = 0; d < 3; ++d)
      s += (d ? " " : "") +
           num(std::abs(v[d]) <= 1e-10 * scale ? 0. : v[d], digits);
    return s;
  }
} // namespace meshtie

#endif
