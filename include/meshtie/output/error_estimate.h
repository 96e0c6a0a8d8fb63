/**
 * The estimated discretisation error of a static solution, without an exact
 * answer: p-hierarchical. The same scene is solved again with every body's
 * order raised by one on the same meshes (and ties); the difference d =
 * u_{p+1} - u_p estimates the error e = u - u_p. With nested spaces Galerkin
 * orthogonality gives |e|^2 = |d|^2 + |u - u_{p+1}|^2 in the energy norm, so
 * the estimate is below the true error by the factor sqrt(1 - theta^2),
 * theta = |u - u_{p+1}| / |u - u_p| (about 0.9 to 1 on smooth solutions,
 * less where a singularity makes p-enrichment slow: measured, see the
 * README). The difference is measured cell by cell at the reference points
 * of a Gauss rule of p + 3 points per direction on both meshes (the same
 * cells, built the same way), in the energy norm of each body's material:
 * per cell (the indicator of the graphics and of refinement), per body and
 * for the assembly.
 */
#ifndef meshtie_output_error_estimate_h
#define meshtie_output_error_estimate_h

#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <vector>

namespace meshtie
{
  using namespace dealii;

  class ElasticSystem;

  /** The energy norm of u_{p+1} - u_p, by cell, body and assembly. */
  struct EnergyDifference
  {
    /** sqrt(int sigma(d) : eps(d)) over the assembly, and per body. */
    double              energy = 0;
    std::vector<double> body_energy;
    /** sqrt(int sigma(u_{p+1}) : eps(u_{p+1})): the norm the estimate is
     * relative to. */
    double energy_norm = 0;
    /**
     * sqrt(int (lambda + 2 mu) |u_{p+1}|^2): divided by a length L, the energy
     * norm of a strain |u| / L, the scale below which energy figures are
     * round-off (a rigid motion).
     */
    double displacement_norm = 0;
    /** Per body, per active cell of this rank's part (0 elsewhere): the cell's
     * share of @p energy. */
    std::vector<Vector<float>> cell_energy;
  };

  /**
   * The energy norm of the difference of @p u_fine on @p fine (the same
   * meshes, every order raised) and @p u on @p system. Throws a
   * ComputationError if the two systems' meshes do not match cell by cell
   * (they are built alike, so this is a defect). Collective.
   */
  EnergyDifference
  energy_difference(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const ElasticSystem                                           &fine,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u_fine);

  /**
   * The field @p x of @p system (a global vector, constraints distributed)
   * interpolated cell by cell into the spaces of @p fine (the same meshes,
   * orders raised): a global vector of @p fine with its constrained entries
   * 0 (the form the eigen-solvers iterate on). The start of the enriched
   * eigen-problem of the modal estimate. Collective.
   */
  TrilinosWrappers::MPI::Vector
  interpolate_to_enriched(const ElasticSystem                 &system,
                          const TrilinosWrappers::MPI::Vector &x,
                          const ElasticSystem                 &fine);
} // namespace meshtie

#endif
