#include <meshtie/base/format.h>
#include <meshtie/solvers/cell_block_smoother.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/static_solver.h>

// Which static solver a run uses ('Type', 'Preconditioner' = automatic):
// the matrix-free operator or the assembled matrix, AMG on K or on the
// low-order refined matrix, by measurement (the figures below).
namespace meshtie
{
  bool
  use_matrix_free(const ElasticSystem    &system,
                  const SolverParameters &prm,
                  const bool              modal,
                  std::string            &why)
  {
    unsigned int max_degree = 1;
    for (const auto &b : system.bodies)
      max_degree = std::max(max_degree, b->parameters.fe_degree);
    const auto n = system.dof_map.n_dofs();
    if (system.any_mixed())
      {
        // (an explicit matrix-free solve is refused when the parameters are
        // read)
        why =
          "a body has the mixed u-p formulation, which the matrix-free operator does not";
        return false;
      }
    switch (prm.type)
      {
        case SolverParameters::Type::direct:
        case SolverParameters::Type::amg_cg:
          return false;
        case SolverParameters::Type::matrix_free:
          // (a modal analysis or 'Preconditioner = stiffness matrix' with it is
          // refused when the parameters are read)
          why = "'Type = matrix-free'";
          return true;
        case SolverParameters::Type::automatic:
          break;
      }
    if (prm.preconditioner == SolverParameters::Preconditioner::p_multigrid)
      {
        why =
          "'Preconditioner = p-multigrid' smooths on the matrix-free operator";
        return true;
      }
    if (modal)
      why = "the modal analysis needs the assembled stiffness matrix";
    else if (max_degree < 2)
      why = "p = 1: the assembled matrix is as cheap as the operator";
    else if (prm.preconditioner == SolverParameters::Preconditioner::stiffness)
      why = "'Preconditioner = stiffness matrix' needs the assembled matrix";
    else if (n >= 20000)
      {
        why = "static analysis, p = " + std::to_string(max_degree) + ", " +
              std::to_string(n) + " DoFs";
        return true;
      }
    else
      {
        // small: AMG on K is nearly a direct solve, unless the cells are
        // stretched (split cantilever, p = 3, 15333 DoFs, uniform cells of
        // aspect 3: 88 iterations, 8.1 s, against 20 and 0.9 s matrix-free
        // with the cell-block smoother; graded to aspect 17: 142, 8.4 s
        // against 21, 0.66 s)
        const double aspect = max_cell_aspect_ratio(system);
        if (aspect > 2)
          {
            why = "static analysis, p = " + std::to_string(max_degree) + ", " +
                  std::to_string(n) + " DoFs, cells of aspect ratio up to " +
                  num(aspect, 3) +
                  " (AMG on the assembled matrix is slow on stretched cells)";
            return true;
          }
        why =
          "fewer than 20000 DoFs and no cell of aspect ratio above 2: AMG on the "
          "assembled matrix is nearly a direct solve";
      }
    return false;
  }

  bool
  use_low_order_refined(const ElasticSystem    &system,
                        const SolverParameters &prm)
  {
    if (prm.preconditioner != SolverParameters::Preconditioner::automatic)
      return prm.preconditioner ==
             SolverParameters::Preconditioner::low_order_refined;
    unsigned int max_degree = 1;
    for (const auto &b : system.bodies)
      max_degree = std::max(max_degree, b->parameters.fe_degree);
    // below ~2e4 DoFs AMG on K is cheap and, on few cells, nearly a direct
    // solve (a plate of 4 cells: 4 iterations against 329 on its LOR matrix)
    return max_degree >= 3 && system.dof_map.n_dofs() >= 20000;
  }
} // namespace meshtie
