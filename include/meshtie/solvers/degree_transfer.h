/**
 * The transfer between a scene and the same scene with other orders on the
 * same meshes (the p-hierarchical error estimate's scene at p + 1): body by
 * body, cell by cell, the coarse order's field interpolated at the fine
 * order's nodes. The bodies of both systems must have the same cells in the
 * same order and partition (built from the same parameters); a cell that
 * does not match is an exception.
 */
#ifndef meshtie_solvers_degree_transfer_h
#define meshtie_solvers_degree_transfer_h

#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/trilinos_vector.h>

#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/elastic_system.h>

#include <vector>

namespace meshtie
{
  /**
   * The prolongation of @p level (owned, n_dofs and the matrix; not its
   * solve): rows the owned DoFs of @p fine (its constrained rows empty),
   * columns the unconstrained DoFs of @p coarse (a constrained coarse DoF
   * enters through its masters: the condensed coarse system). Collective.
   */
  void
  build_degree_transfer(const ElasticSystem &coarse,
                        const ElasticSystem &fine,
                        CoarseLevel         &level);

  /**
   * @p x = the coarse solution (per body, ghosted: @p u) interpolated into
   * @p fine's space, condensed as a matrix-free solve starts from it: the
   * constrained rows at their prescribed values (0 for ties).
   */
  void
  interpolate_degree(
    const ElasticSystem                                           &coarse,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const ElasticSystem                                           &fine,
    TrilinosWrappers::MPI::Vector                                 &x);
} // namespace meshtie

#endif
