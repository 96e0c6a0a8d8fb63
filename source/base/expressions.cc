#include <deal.II/base/function_parser.h>
#include <deal.II/base/utilities.h>

#include <deal.II/lac/vector.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/expressions.h>

#include <iostream>
#include <sstream>

namespace meshtie
{
  Point<3>
  parse_point(const std::string &s)
  {
    const auto v = Utilities::string_to_double(Utilities::split_string_list(s));
    return Point<3>(v[0], v[1], v[2]);
  }

  Tensor<1, 3>
  parse_tensor(const std::string &s)
  {
    return parse_point(s);
  }

  void
  check_expressions(const std::string &expr,
                    const unsigned int n_components,
                    const std::string &where)
  {
    const auto parts = Utilities::split_string_list(expr, ';');
    MESHTIE_REQUIRE(parts.size() == n_components,
                    where + ": found " + std::to_string(parts.size()) +
                      " expression(s) in '" + expr + "', expected " +
                      std::to_string(n_components) +
                      (n_components > 1 ?
                         " separated by semicolons, for example '0; 0; -1'." :
                         "."));
    // the parser prints its own diagnostics; keep them out of the output
    std::ostringstream parser_output;
    std::streambuf    *cerr_buffer = std::cerr.rdbuf(parser_output.rdbuf());
    std::streambuf    *cout_buffer = std::cout.rdbuf(parser_output.rdbuf());
    try
      {
        FunctionParser<3> f(n_components);
        f.initialize("x,y,z", expr, {{"pi", numbers::PI}});
        Vector<double> v(n_components);
        f.vector_value(Point<3>(0.1, 0.2, 0.3), v);
        std::cerr.rdbuf(cerr_buffer);
        std::cout.rdbuf(cout_buffer);
      }
    catch (const ExceptionBase &e)
      {
        std::cerr.rdbuf(cerr_buffer);
        std::cout.rdbuf(cout_buffer);
        std::ostringstream o;
        e.print_info(o);
        throw InputError(where + ": cannot parse the expression '" + expr +
                         "' (variables are x, y, z; the constant pi is "
                         "known). The parser said: " +
                         Utilities::trim(o.str()));
      }
  }

  std::unique_ptr<FunctionParser<3>>
  make_function(const std::string &expression,
                const unsigned int n_components,
                const double       h)
  {
    auto f = std::make_unique<FunctionParser<3>>(n_components, 0., h);
    f->initialize("x,y,z", expression, {{"pi", numbers::PI}});
    f->set_formula(AutoDerivativeFunction<3>::FourthOrder);
    return f;
  }
} // namespace meshtie
