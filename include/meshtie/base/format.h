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
  /** @p x with @p digits significant digits. */
  inline std::string
  num(const double x, const unsigned int digits = 6)
  {
    std::ostringstream o;
    o << std::setprecision(digits) << x;
    return o.str();
  }

  /** Three numbers; entries below 1e-10 of @p scale print as 0 (round-off). */
  inline std::string
  vec(const dealii::Tensor<1, 3> &v, const double scale = 0, const unsigned int digits = 6)
  {
    std::string s;
    for (unsigned int d = 0; d < 3; ++d)
      s += (d ? " " : "") + num(std::abs(v[d]) <= 1e-10 * scale ? 0. : v[d], digits);
    return s;
  }
} // namespace meshtie

#endif
