#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <meshtie/solvers/polynomial_multigrid.h>
#include <meshtie/solvers/solver_plan.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/node_blocks.h>
#include <meshtie/system/rigid_modes.h>

#include <Epetra_MultiVector.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>

#include "trilinear_transfer.h"

namespace meshtie
{
  PolynomialMultigrid::PolynomialMultigrid(const ElasticSystem       &system_,
                                           MatrixFreeElasticOperator &fine_,
                                           const SolverParameters    &prm,
                                           const SolverPlan          &plan,
                                           const CoarseLevel         *coarse)
    : system(system_)
    , fine(fine_)
    , given_coarse(coarse)
  {
    degree = plan.smoother_degree;
    if (!given_coarse)
      build_coarse_space();
    compute_diagonal();
    fine_.set_constrained_diagonal(diag);
    if (given_coarse)
      {
        coarse_residual.reinit(given_coarse->owned, system.comm);
        coarse_correction.reinit(coarse_residual);
      }
    else
      build_transfer_and_coarse_matrix(prm);
    residual.reinit(diag);
    update.reinit(diag);
    work.reinit(diag);
    // the smoother's preconditioner (the plan: cell blocks on stretched
    // cells without hanging nodes)
    if (plan.smoother == SolverPlan::Smoother::cell_blocks)
      {
        blocks = std::make_unique<CellBlockSmoother>(system, fine_);
        preconditioned.reinit(diag);
        constrained_inverse_diagonal.reinit(diag);
        for (const auto &line : system.constraints.get_lines())
          if (system.dof_map.locally_owned.is_element(line.index))
            constrained_inverse_diagonal(line.index) =
              inverse_diagonal(line.index);
        constrained_inverse_diagonal.compress(VectorOperation::insert);
      }
    estimate_max_eigenvalue();
  }

  PolynomialMultigrid::~PolynomialMultigrid() = default;

  void
  PolynomialMultigrid::build_coarse_space()
  {
    const FESystem<3>                  q1(FE_Q<3>(1), 3);
    std::vector<const DoFHandler<3> *> handlers;
    std::vector<IndexSet>              relevant;
    for (const auto &body : system.bodies)
      {
        auto dh = std::make_unique<DoFHandler<3>>(*body->triangulation);
        dh->distribute_dofs(q1);
        DoFRenumbering::support_point_wise(*dh);
        IndexSet rel;
        DoFTools::extract_locally_relevant_dofs(*dh, rel);
        relevant.push_back(rel);
        handlers.push_back(dh.get());
        coarse_dof_handlers.push_back(std::move(dh));
      }
    coarse_map.initialize(handlers, relevant, system.comm);
  }

  void
  PolynomialMultigrid::compute_diagonal()
  {
    // the diagonal of K cell by cell: for component c of node k,
    // (lambda + mu) int (d phi_k / dx_c)^2 + mu int |grad phi_k|^2
    LinearAlgebra::distributed::Vector<double> raw(system.dof_map.locally_owned,
                                                   system.relevant_dofs,
                                                   system.comm);
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body        &body = *system.bodies[b];
        const unsigned int p    = body.parameters.fe_degree;
        const double lambda = body.material.lambda(), mu = body.material.mu();
        FEValues<3>  fv(body.mapping(),
                       body.scalar_fe,
                       QGauss<3>(p + 1),
                       update_gradients | update_JxW_values);
        const unsigned int        ns = body.scalar_fe.n_dofs_per_cell();
        std::vector<Tensor<1, 3>> h(ns);
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fv.reinit(typename Triangulation<3>::cell_iterator(cell));
              for (unsigned int k = 0; k < ns; ++k)
                {
                  h[k] = Tensor<1, 3>();
                  for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
                    for (unsigned int d = 0; d < 3; ++d)
                      h[k][d] += fv.shape_grad(k, q)[d] *
                                 fv.shape_grad(k, q)[d] * fv.JxW(q);
                }
              cell->get_dof_indices(indices);
              system.dof_map.to_global(b, indices);
              for (unsigned int i = 0; i < indices.size(); ++i)
                {
                  const auto         ci = body.fe.system_to_component_index(i);
                  const Tensor<1, 3> hk = h[ci.second];
                  raw(indices[i]) +=
                    (lambda + mu) * hk[ci.first] + mu * (hk[0] + hk[1] + hk[2]);
                }
            }
      }
    raw.compress(VectorOperation::add);
    // the mass term of a shifted operator K + a M (modal analysis)
    if (fine.mass_factor() != 0)
      for (const auto i : system.dof_map.locally_owned)
        raw(i) += fine.mass_factor() * fine.mass_diagonal()(i);
    raw.update_ghost_values();

    // the condensed system C^T K C: a master gains c^2 K_ss of each of its
    // slaves (the cross terms between slaves are left out: a smoother's
    // scaling)
    LinearAlgebra::distributed::Vector<double> d(raw);
    d.zero_out_ghost_values();
    for (const auto &line : system.constraints.get_lines())
      if (system.dof_map.locally_owned.is_element(line.index))
        for (const auto &e : line.entries)
          d(e.first) += e.second * e.second * raw(line.index);
    d.compress(VectorOperation::add);

    diag.reinit(system.dof_map.locally_owned, system.comm);
    inverse_diagonal.reinit(diag);
    for (const auto i : system.dof_map.locally_owned)
      {
        diag(i)             = d(i);
        inverse_diagonal(i) = d(i) > 0 ? 1. / d(i) : 1.;
      }
    diag.compress(VectorOperation::insert);
    inverse_diagonal.compress(VectorOperation::insert);
  }

  void
  PolynomialMultigrid::build_transfer_and_coarse_matrix(
    const SolverParameters &prm)
  {
    const TrilinearTransfer transfer(system, coarse_dof_handlers, coarse_map);
    make_coarse_sparsity(transfer);
    assemble_coarse_matrix(transfer);
    transfer.build_prolongation(prolongation);
    setup_coarse_amg(prm);
    coarse_residual.reinit(coarse_map.locally_owned, system.comm);
    coarse_correction.reinit(coarse_residual);
  }

  void
  PolynomialMultigrid::make_coarse_sparsity(const TrilinearTransfer &transfer)
  {
    IndexSet                        writable(coarse_map.n_dofs());
    TrilinearTransfer::CellCoupling cc;
    {
      std::vector<types::global_dof_index> all;
      transfer.for_each_cell([&](const unsigned int b,
                                 const auto &,
                                 const auto &fine_indices,
                                 const auto &coarse_indices) {
        transfer.cell_coupling(b, fine_indices, coarse_indices, cc);
        complete_node_blocks(cc.columns);
        all.insert(all.end(), cc.columns.begin(), cc.columns.end());
      });
      std::sort(all.begin(), all.end());
      all.erase(std::unique(all.begin(), all.end()), all.end());
      writable.add_indices(all.begin(), all.end());
      writable.add_indices(coarse_map.locally_owned);
    }
    TrilinosWrappers::SparsityPattern sp(coarse_map.locally_owned,
                                         coarse_map.locally_owned,
                                         writable,
                                         system.comm);
    transfer.for_each_cell([&](const unsigned int b,
                               const auto &,
                               const auto &fine_indices,
                               const auto &coarse_indices) {
      transfer.cell_coupling(b, fine_indices, coarse_indices, cc);
      // whole nodes for ML (system/node_blocks.h): a tie across a gap
      // couples components
      complete_node_blocks(cc.columns);
      for (const auto r : cc.columns)
        sp.add_entries(r, cc.columns.begin(), cc.columns.end(), true);
    });
    sp.compress();
    coarse_matrix.reinit(sp);
  }

  namespace
  {
    /**
     * The values of one body's cells the coarse matrix needs: unconstrained
     * cells take the trilinear element (2 Gauss points, exact on affine
     * cells); cells with constrained DoFs the Galerkin product on the fine
     * element's quadrature.
     */
    struct CoarseCellValues
    {
      CoarseCellValues(const Body &body)
        : q1(1)
        , q1_values(body.mapping(),
                    q1,
                    QGauss<3>(2),
                    update_values | update_gradients | update_JxW_values)
        , q1_fine(body.mapping(),
                  q1,
                  QGauss<3>(body.parameters.fe_degree + 1),
                  update_values | update_gradients | update_JxW_values)
        , fine_values(body.mapping(),
                      body.scalar_fe,
                      QGauss<3>(body.parameters.fe_degree + 1),
                      update_values | update_gradients)
      {}
      FE_Q<3>     q1;
      FEValues<3> q1_values, q1_fine, fine_values;
    };

    /**
     * The displacement gradients @p g (and with a mass term the values @p u)
     * of every column of the cell's coupling at every point of @p qv: the
     * trilinear field of the vertex columns plus (Q - I) of the constrained
     * fine DoFs.
     */
    void
    coupled_column_fields(const Body                             &body,
                          const FiniteElement<3>                 &coarse_fe,
                          const TrilinearTransfer::CellCoupling  &cc,
                          const FEValues<3>                      &qv,
                          const FEValues<3>                      &fine_values,
                          const bool                              with_mass,
                          std::vector<std::vector<Tensor<2, 3>>> &g,
                          std::vector<std::vector<Tensor<1, 3>>> &u)
    {
      const unsigned int nq = qv.n_quadrature_points, m = cc.columns.size();
      g.assign(m, std::vector<Tensor<2, 3>>(nq));
      if (with_mass)
        u.assign(m, std::vector<Tensor<1, 3>>(nq));
      for (unsigned int col = 0; col < 24; ++col)
        {
          const auto cv = coarse_fe.system_to_component_index(col);
          for (unsigned int q = 0; q < nq; ++q)
            {
              g[col][q][cv.first] = qv.shape_grad(cv.second, q);
              if (with_mass)
                u[col][q][cv.first] = qv.shape_value(cv.second, q);
            }
        }
      for (unsigned int k = 0; k < cc.constrained.size(); ++k)
        {
          const auto ci = body.fe.system_to_component_index(cc.constrained[k]);
          for (unsigned int col = 0; col < m; ++col)
            if (cc.difference[k][col] != 0)
              for (unsigned int q = 0; q < nq; ++q)
                {
                  g[col][q][ci.first] += cc.difference[k][col] *
                                         fine_values.shape_grad(ci.second, q);
                  if (with_mass)
                    u[col][q][ci.first] +=
                      cc.difference[k][col] *
                      fine_values.shape_value(ci.second, q);
                }
        }
    }
  } // namespace

  void
  PolynomialMultigrid::assemble_coarse_matrix(const TrilinearTransfer &transfer)
  {
    std::vector<std::unique_ptr<CoarseCellValues>> values;
    for (const auto &body : system.bodies)
      values.push_back(std::make_unique<CoarseCellValues>(*body));
    TrilinearTransfer::CellCoupling        cc;
    FullMatrix<double>                     a;
    std::vector<std::vector<Tensor<2, 3>>> g;
    // the mass term of a shifted operator: the consistent mass of the
    // coarse field (the Galerkin product of a lumped fine mass is close
    // to it; the coarse level only has to see the rigid motions' mass)
    const double                           mass_factor = fine.mass_factor();
    std::vector<std::vector<Tensor<1, 3>>> u;
    transfer.for_each_cell([&](const unsigned int b,
                               const auto        &cell,
                               const auto        &fine_indices,
                               const auto        &coarse_indices) {
      const Body  &body   = *system.bodies[b];
      const double lambda = body.material.lambda(), mu = body.material.mu();
      transfer.cell_coupling(b, fine_indices, coarse_indices, cc);
      const bool   constrained = !cc.constrained.empty();
      FEValues<3> &qv = constrained ? values[b]->q1_fine : values[b]->q1_values;
      qv.reinit(typename Triangulation<3>::cell_iterator(cell));
      if (constrained)
        values[b]->fine_values.reinit(
          typename Triangulation<3>::cell_iterator(cell));
      coupled_column_fields(body,
                            coarse_dof_handlers[b]->get_fe(),
                            cc,
                            qv,
                            values[b]->fine_values,
                            mass_factor != 0,
                            g,
                            u);
      const unsigned int nq = qv.n_quadrature_points, m = cc.columns.size();
      a.reinit(m, m);
      for (unsigned int q = 0; q < nq; ++q)
        {
          const double w = qv.JxW(q);
          for (unsigned int i = 0; i < m; ++i)
            {
              const Tensor<2, 3> &gi  = g[i][q];
              const double        tri = trace(gi);
              // stress of column i
              Tensor<2, 3> s = mu * (gi + transpose(gi));
              for (unsigned int d = 0; d < 3; ++d)
                s[d][d] += lambda * tri;
              for (unsigned int j = 0; j < m; ++j)
                a(i, j) += w * scalar_product(s, g[j][q]);
              if (mass_factor != 0)
                {
                  const double wm = w * mass_factor * body.material.density;
                  for (unsigned int j = 0; j < m; ++j)
                    a(i, j) += wm * (u[i][q] * u[j][q]);
                }
            }
        }
      coarse_matrix.add(cc.columns, a);
    });
    coarse_matrix.compress(VectorOperation::add);
    // a coarse DoF that no fine DoF sees (a vertex of a p = 1 body whose
    // fine DoF is constrained): a decoupled unit row
    for (const auto i : coarse_map.locally_owned)
      if (!(coarse_matrix.diag_element(i) > 0))
        coarse_matrix.set(i, i, 1.);
    coarse_matrix.compress(VectorOperation::insert);
  }

  void
  PolynomialMultigrid::setup_coarse_amg(const SolverParameters &prm)
  {
    // ML on the coarse matrix with the rigid-body modes at the vertices
    const Epetra_Map  &map = coarse_matrix.trilinos_matrix().RowMap();
    Epetra_MultiVector modes(map, 6, true);
    const auto         extent = assembly_extent(system);
    const auto coarse_first   = coarse_map.locally_owned.n_elements() > 0 ?
                                  coarse_map.locally_owned.nth_index_in_set(0) :
                                  0;
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body                          &body = *system.bodies[b];
        std::vector<types::global_dof_index> coarse_indices(24);
        for (const auto &cell : coarse_dof_handlers[b]->active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell->get_dof_indices(coarse_indices);
              coarse_map.to_global(b, coarse_indices);
              for (unsigned int i = 0; i < 24; ++i)
                if (coarse_map.locally_owned.is_element(coarse_indices[i]))
                  {
                    const auto cv = cell->get_fe().system_to_component_index(i);
                    const Point<3> x =
                      body.mapping().transform_unit_to_real_cell(
                        cell, GeometryInfo<3>::unit_cell_vertex(cv.second));
                    for (unsigned int m = 0; m < 6; ++m)
                      modes[m][coarse_indices[i] - coarse_first] =
                        rigid_mode_value(
                          m, cv.first, x, extent.first, extent.second);
                  }
            }
      }
    setup_amg(system, coarse_matrix, prm, coarse_amg, true, &modes);
  }


  void
  PolynomialMultigrid::estimate_max_eigenvalue()
  {
    // power iterations on D^-1 A from a rough start (no rigid motion)
    Vector &v = work;
    for (const auto i : system.dof_map.locally_owned)
      v(i) = std::sin(0.37 * i) + 0.5 * std::cos(0.011 * i);
    v.compress(VectorOperation::insert);
    v /= v.l2_norm();
    double lambda = 0;
    for (unsigned int it = 0; it < 30; ++it)
      {
        fine.vmult(residual, v);
        precondition(residual);
        const double norm = residual.l2_norm();
        if (!(norm > 0))
          break;
        const double previous = lambda;
        lambda                = norm;
        v.equ(1. / norm, residual);
        if (it > 5 && std::abs(lambda - previous) < 1e-3 * lambda)
          break;
      }
    lambda_max = lambda;
  }

  std::string
  PolynomialMultigrid::smoother_description() const
  {
    return blocks ? "Chebyshev smoothing on cell blocks" :
                    "Chebyshev-Jacobi smoothing";
  }

  void
  PolynomialMultigrid::precondition(Vector &v) const
  {
    if (!blocks)
      {
        v.scale(inverse_diagonal);
        return;
      }
    blocks->vmult(preconditioned, v);
    // the constrained rows: Jacobi (the operator is d_i x_i there)
    double       *out = preconditioned.trilinos_vector()[0];
    const double *in  = v.trilinos_vector()[0];
    const double *c   = constrained_inverse_diagonal.trilinos_vector()[0];
    const auto    n   = v.locally_owned_size();
    for (unsigned int i = 0; i < n; ++i)
      out[i] += c[i] * in[i];
    v = preconditioned;
  }

  void
  PolynomialMultigrid::smooth(Vector       &x,
                              const Vector &b,
                              const bool    zero_start) const
  {
    // Chebyshev iteration on [upper / range, upper], upper = 1.2 lambda_max;
    // [upper / 30, upper] with cell blocks (measured: 72 instead of 76
    // iterations on the aspect-270 split cantilever, the same on cubic cells)
    const double upper = 1.2 * lambda_max, lower = upper / (blocks ? 30. : 20.);
    const double theta = 0.5 * (upper + lower), delta = 0.5 * (upper - lower);
    const double sigma   = theta / delta;
    double       rho_old = 1. / sigma;
    if (zero_start)
      residual = b;
    else
      {
        fine.vmult(residual, x);
        residual.sadd(-1., 1., b);
      }
    precondition(residual);
    update.equ(1. / theta, residual);
    x += update;
    for (unsigned int k = 1; k < degree; ++k)
      {
        fine.vmult(residual, x);
        residual.sadd(-1., 1., b);
        precondition(residual);
        const double rho = 1. / (2. * sigma - rho_old);
        update.sadd(rho * rho_old, 2. * rho / delta, residual);
        x += update;
        rho_old = rho;
      }
  }

  void
  PolynomialMultigrid::vmult(Vector &z, const Vector &r) const
  {
    z = 0;
    smooth(z, r, true);
    fine.vmult(work, z);
    work.sadd(-1., 1., r);
    const TrilinosWrappers::SparseMatrix &p =
      given_coarse ? given_coarse->prolongation : prolongation;
    p.Tvmult(coarse_residual, work);
    if (given_coarse)
      given_coarse->solve(coarse_correction, coarse_residual);
    else
      coarse_amg.vmult(coarse_correction, coarse_residual);
    p.vmult(work, coarse_correction);
    z += work;
    smooth(z, r, false);
  }
} // namespace meshtie
