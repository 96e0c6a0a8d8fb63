/**
 * An exact displacement field given by the user (subsection Verification),
 * evaluated with its gradient. The expressions may be written in the frame of
 * one body's mesh as generated (`Frame = <body>`): the field is then evaluated
 * at the pre-image of each point and its vectors are turned (and scaled) by the
 * body's Transform, so a moved, rotated or rescaled scene keeps its exact
 * answer. Gradients are fourth-order central differences with a step relative
 * to the size of the scene (1e-3 of it), so they do not depend on the unit of
 * length.
 */
#ifndef meshtie_output_exact_solution_h
#define meshtie_output_exact_solution_h

#include <deal.II/base/function_parser.h>
#include <deal.II/base/tensor.h>

#include <meshtie/scene/transform.h>

#include <memory>
#include <string>
#include <vector>

namespace meshtie
{
  class ExactSolution
  {
  public:
    /**
     * @p expression: three expressions in x, y, z; @p frame: the transform from
     * the frame of the expressions to the scene; @p length: the size of the
     * scene.
     */
    ExactSolution(const std::string         &expression,
                  const TransformParameters &frame,
                  const double               length);

    /** Values and gradients (grad[i][j] = du_i/dx_j) at scene points. */
    void
    evaluate(const std::vector<Point<3>> &points,
             std::vector<Tensor<1, 3>>   &values,
             std::vector<Tensor<2, 3>>   &gradients) const;

  private:
    TransformParameters                frame;
    std::unique_ptr<FunctionParser<3>> function;
  };
} // namespace meshtie

#endif
