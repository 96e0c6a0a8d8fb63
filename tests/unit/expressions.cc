// Expressions in parameter files (base/expressions.h): the parser of x, y, z
// and pi, its check at read time (the error names the entry and quotes the
// parser), and three-number vectors.

#include <deal.II/base/function_parser.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/expressions.h>

#include "check.h"

using namespace meshtie;

int
main()
{
  const auto     f = make_function("x + 2*y; sin(pi*z); 3", 3);
  const Point<3> p(1., 2., 0.5);
  unit::check(f->n_components == 3, "three components");
  unit::check(f->value(p, 0) == 5. && unit::near(f->value(p, 1), 1., 1e-15) &&
                f->value(p, 2) == 3.,
              "x + 2*y = 5, sin(pi z) = 1, 3 at (1, 2, 0.5)");
  // fourth-order differences: exact for a cubic up to round-off of the step
  const auto g = make_function("x*x*x; 0; 0", 3, 1e-2);
  unit::check(unit::near(g->gradient(p, 0)[0], 3., 1e-8),
              "the gradient of x^3 at x = 1 is 3");

  check_expressions("x*y; z; 1", 3, "subsection Test, entry 'Value'");
  unit::check(true, "a valid expression passes the check");
  auto refused =
    [](const std::string &expr, const unsigned int n, const std::string &what) {
      try
        {
          check_expressions(expr, n, "subsection Test, entry 'Value'");
        }
      catch (const InputError &e)
        {
          const std::string m = e.what();
          std::cout << "  message: " << m << '\n';
          unit::check(m.find("subsection Test, entry 'Value'") !=
                        std::string::npos,
                      what + " is refused, naming the entry");
          return;
        }
      unit::check(false, what + " is refused");
    };
  refused("x +* y; 0; 0", 3, "a syntax error");
  refused("x; y", 3, "two components where three are needed");
  refused("t; 0; 0", 3, "an unknown variable");

  const Point<3> q = parse_point("1.5, -2, 3e-3");
  unit::check(q[0] == 1.5 && q[1] == -2. && q[2] == 3e-3,
              "parse_point('1.5, -2, 3e-3')");
  const Tensor<1, 3> t = parse_tensor("0, 0, -9.81");
  unit::check(t[2] == -9.81 && t[0] == 0, "parse_tensor('0, 0, -9.81')");
  return unit::finish();
}
