#include <deal.II/lac/vector.h>

#include <meshtie/base/expressions.h>
#include <meshtie/output/exact_solution.h>

namespace meshtie
{
  ExactSolution::ExactSolution(const std::string         &expression,
                               const TransformParameters &frame,
                               const double               length)
    : frame(frame)
    // the step in the expressions' own unit of length; fourth-order
    // differences balance truncation (h^4) and round-off (eps / h) near 1e-3
    , function(make_function(expression, 3, 1e-3 * length / frame.scale))
  {}

  void
  ExactSolution::evaluate(const std::vector<Point<3>> &points,
                          std::vector<Tensor<1, 3>>   &values,
                          std::vector<Tensor<2, 3>>   &gradients) const
  {
    const unsigned int    n = points.size();
    std::vector<Point<3>> local(n);
    for (unsigned int q = 0; q < n; ++q)
      local[q] = frame.inverse(points[q]);
    std::vector<Vector<double>>            v(n, Vector<double>(3));
    std::vector<std::vector<Tensor<1, 3>>> g(n, std::vector<Tensor<1, 3>>(3));
    function->vector_value_list(local, v);
    function->vector_gradient_list(local, g);
    values.resize(n);
    gradients.resize(n);
    const Tensor<2, 3> &R = frame.rotation();
    for (unsigned int q = 0; q < n; ++q)
      {
        Tensor<1, 3> u0;
        Tensor<2, 3> g0;
        for (unsigned int c = 0; c < 3; ++c)
          {
            u0[c] = v[q][c];
            g0[c] = g[q][c];
          }
        // u = s R u0(x0), x0 = R^T (x - ...) / s: grad u = R grad0 R^T
        values[q]    = frame.scale * (R * u0);
        gradients[q] = R * g0 * transpose(R);
      }
  }
} // namespace meshtie
