/**
 * What a structural engineer reads first: per body the largest von Mises
 * stress and the extreme principal stresses with where they are, and the
 * displacement and stress at given points, located on the bodies' curved
 * cells (the mapping's geometry) with a tolerance relative to the cell size.
 */
#ifndef meshtie_output_stress_report_h
#define meshtie_output_stress_report_h

#include <deal.II/base/point.h>
#include <deal.II/base/symmetric_tensor.h>

#include <deal.II/lac/la_parallel_vector.h>

#include <meshtie/scene/point_location.h>

#include <limits>
#include <vector>

namespace meshtie
{
  using namespace dealii;
  class ElasticSystem;
  class ExactSolution;

  /** The largest (or smallest) value of a stress figure and where it is. */
  struct StressExtreme
  {
    double   value = 0;
    Point<3> point;
    /** The exact solution's value of the figure at the same point (NaN without
     * one). */
    double exact = std::numeric_limits<double>::quiet_NaN();
  };

  /** The stress extremes of one body. */
  struct BodyStress
  {
    StressExtreme von_mises, max_principal, min_principal;
    /** The exact solution's largest von Mises stress over the same points (NaN
     * without one). */
    double exact_von_mises_max = std::numeric_limits<double>::quiet_NaN();
  };

  /** The solution at a point. */
  struct PointValue
  {
    bool         found = false;
    unsigned int body  = 0;
    /** How far the point lies outside the body's cells it was taken on (0
     * inside), or, when not found, from the nearest body (and which). */
    double                distance     = 0;
    unsigned int          nearest_body = 0;
    Tensor<1, 3>          displacement;
    SymmetricTensor<2, 3> stress;
    double                von_mises = 0;
  };

  /**
   * The von Mises and principal stress extremes of every body, sampled at
   * the Gauss-Lobatto points of degree p + 1 of every cell (its faces, edges
   * and corners included, where a surface stress peaks; each cell's own
   * stress, so a singular corner shows as the maximum it is on that mesh).
   * Of values within 1e-5 of the extreme the lexicographically first point
   * is taken, so that the answer does not depend on round-off, the ranks or
   * the cell order (a symmetric scene has several equal maxima). With
   * @p exact, also the exact values there. Collective.
   */
  std::vector<BodyStress>
  stress_extremes(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const ExactSolution                                           *exact);

  /**
   * The displacement and stress at each of @p points (scene coordinates):
   * on the first body (in the order of 'Bodies') whose cells hold the point,
   * inside or within point_tolerance of a cell's size; of the cells that
   * hold it the one with the lowest CellId (the stress jumps between cells,
   * and the answer must not depend on the ranks). Collective.
   */
  std::vector<PointValue>
  evaluate_points(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const std::vector<Point<3>>                                   &points);

  /** sqrt(3/2 s:s), s the deviator of @p stress. */
  double
  von_mises(const SymmetricTensor<2, 3> &stress);
} // namespace meshtie

#endif
