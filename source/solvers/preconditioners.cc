#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>

#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/rigid_modes.h>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <memory>

// The two assembled solves every solver of solvers/ may use: ML's AMG with
// the rigid-body modes as its near-null space, and one MUMPS factorization.
namespace meshtie
{
  double
  setup_amg(const ElasticSystem                  &system,
            const TrilinosWrappers::SparseMatrix &matrix,
            const SolverParameters               &prm,
            TrilinosWrappers::PreconditionAMG    &amg,
            const bool                            low_order,
            const Epetra_MultiVector             *given_modes)
  {
    unsigned int max_degree = 1;
    if (!low_order)
      for (const auto &b : system.bodies)
        max_degree = std::max(max_degree, b->parameters.fe_degree);
    const double threshold = prm.aggregation_threshold >= 0 ?
                               prm.aggregation_threshold :
                               (max_degree == 1 ? 1e-3 : 0.02);
    TrilinosWrappers::PreconditionAMG::AdditionalData data;
    data.elliptic              = true;
    data.higher_order_elements = max_degree > 1;
    data.n_cycles              = 1;
    data.w_cycle               = false;
    data.aggregation_threshold = threshold;
    data.smoother_sweeps       = prm.smoother_sweeps;
    data.smoother_type         = "Chebyshev";
    data.coarse_type           = "Amesos-KLU";
    data.output_details        = false;

    Teuchos::ParameterList              list;
    std::unique_ptr<Epetra_MultiVector> constant_modes;
    data.set_parameters(list, constant_modes, matrix);
    const Epetra_Map  &map = matrix.trilinos_matrix().RowMap();
    Epetra_MultiVector modes(map, 6, true);
    if (given_modes)
      modes = *given_modes;
    else
      fill_rigid_body_modes(system, modes);
    list.set("PDE equations", 3);
    list.set("null space: type", "pre-computed");
    list.set("null space: dimension", prm.rigid_body_null_space ? 6 : 3);
    // (a rank that owns no rows has no storage: ML takes a null pointer as
    // "no null space given" and warns; give it a valid one)
    static double no_rows = 0;
    list.set("null space: vectors",
             modes.MyLength() > 0 ? modes.Values() : &no_rows);
    list.set("null space: add default vectors", false);
    amg.initialize(matrix, list);
    return threshold;
  }

  struct DirectFactorization::Data
  {
    SolverControl                  control{1, 0};
    TrilinosWrappers::SolverDirect solver{
      control,
      TrilinosWrappers::SolverDirect::AdditionalData(false, "Amesos_Mumps")};
  };

  DirectFactorization::DirectFactorization(
    const TrilinosWrappers::SparseMatrix &matrix)
    : data(std::make_unique<Data>())
  {
    data->solver.initialize(matrix);
  }

  DirectFactorization::~DirectFactorization() = default;

  void
  DirectFactorization::solve(TrilinosWrappers::MPI::Vector       &x,
                             const TrilinosWrappers::MPI::Vector &b) const
  {
    data->solver.solve(x, b);
  }
} // namespace meshtie
