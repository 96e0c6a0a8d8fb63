/**
 * Expressions and vectors in parameter files: the function parser of x, y, z
 * that every subsection with a formula uses, its check at read time, and the
 * three-number vectors of points and directions.
 */
#ifndef meshtie_base_expressions_h
#define meshtie_base_expressions_h

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <memory>
#include <string>

namespace dealii
{
  template <int dim>
  class FunctionParser;
}

namespace meshtie
{
  using namespace dealii;

  /** The documentation tail of an entry that takes three numbers. */
  inline constexpr const char *vector_pattern_doc =
    " Three comma-separated numbers.";

  /**
   * A FunctionParser of x, y, z (and the constant pi) for @p expression
   * (components separated by semicolons), with fourth-order differences of
   * step @p h for gradients (give a step relative to the scene's size when the
   * gradient is used: see ExactSolution).
   */
  std::unique_ptr<FunctionParser<3>>
  make_function(const std::string &expression,
                const unsigned int n_components,
                const double       h = 1e-3);

  /**
   * Check that @p expr is a valid list of @p n_components expressions in x, y,
   * z; an InputError naming @p where and quoting the parser otherwise.
   */
  void
  check_expressions(const std::string &expr,
                    const unsigned int n_components,
                    const std::string &where);

  /** Three comma-separated numbers (the entry's pattern has checked them). */
  Point<3>
  parse_point(const std::string &s);

  /** Three comma-separated numbers as a vector. */
  Tensor<1, 3>
  parse_tensor(const std::string &s);
} // namespace meshtie

#endif
