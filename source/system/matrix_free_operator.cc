#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_values.h>

#include <deal.II/matrix_free/fe_evaluation.h>
#include <deal.II/matrix_free/matrix_free.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/system/matrix_free_operator.h>

#include <cstring>

namespace meshtie
{
  namespace
  {
    /**
     * The elasticity cell operator of degree @p degree on Gauss points
     * (degree + 1 per direction, as the assembled matrix), times @p k:
     * sigma = 2 mu eps(u) + lambda tr(eps(u)) I tested with eps(v); plus
     * @p rho_m times the consistent mass, rho_m u tested with v.
     */
    template <int degree>
    void
    elastic_cell_loop(const MatrixFree<3, double>                      &mf,
                      LinearAlgebra::distributed::Vector<double>       &dst,
                      const LinearAlgebra::distributed::Vector<double> &src,
                      const double                                      lambda,
                      const double                                      mu,
                      const double                                      k,
                      const double                                      rho_m)
    {
      const EvaluationFlags::EvaluationFlags flags =
        (k != 0 ? EvaluationFlags::gradients : EvaluationFlags::nothing) |
        (rho_m != 0 ? EvaluationFlags::values : EvaluationFlags::nothing);
      mf.template cell_loop<LinearAlgebra::distributed::Vector<double>,
                            LinearAlgebra::distributed::Vector<double>>(
        [lambda, mu, k, rho_m, flags](
          const MatrixFree<3, double>                      &data,
          LinearAlgebra::distributed::Vector<double>       &out,
          const LinearAlgebra::distributed::Vector<double> &in,
          const std::pair<unsigned int, unsigned int>      &range) {
          FEEvaluation<3, degree, degree + 1, 3, double> phi(data);
          for (unsigned int cell = range.first; cell < range.second; ++cell)
            {
              phi.reinit(cell);
              phi.gather_evaluate(in, flags);
              for (unsigned int q = 0; q < phi.n_q_points; ++q)
                {
                  if (k != 0)
                    {
                      SymmetricTensor<2, 3, VectorizedArray<double>> s =
                        phi.get_symmetric_gradient(q);
                      const VectorizedArray<double> l_tr =
                        (k * lambda) * trace(s);
                      s *= 2. * k * mu;
                      for (unsigned int d = 0; d < 3; ++d)
                        s[d][d] += l_tr;
                      phi.submit_symmetric_gradient(s, q);
                    }
                  if (rho_m != 0)
                    phi.submit_value(rho_m * phi.get_value(q), q);
                }
              phi.integrate_scatter(flags, out);
            }
        },
        dst,
        src,
        true);
    }

    void
    copy_owned(LinearAlgebra::distributed::Vector<double> &dst,
               const TrilinosWrappers::MPI::Vector        &src)
    {
      const unsigned int n = dst.locally_owned_size();
      if (n > 0)
        std::memcpy(dst.begin(), src.trilinos_vector()[0], n * sizeof(double));
    }

    void
    copy_owned(TrilinosWrappers::MPI::Vector                    &dst,
               const LinearAlgebra::distributed::Vector<double> &src)
    {
      const unsigned int n = src.locally_owned_size();
      if (n > 0)
        std::memcpy(dst.trilinos_vector()[0], src.begin(), n * sizeof(double));
    }
  } // namespace

  MatrixFreeElasticOperator::MatrixFreeElasticOperator(
    const ElasticSystem &system_)
    : system(system_)
  {
    const auto &bodies = system.bodies;
    global_src.reinit(system.dof_map.locally_owned,
                      system.relevant_dofs,
                      system.comm);
    global_dst.reinit(global_src);
    const auto &partitioner = *global_src.get_partitioner();

    matrix_free.resize(bodies.size());
    body_src.resize(bodies.size());
    body_dst.resize(bodies.size());
    body_to_global.resize(bodies.size());
    body_owned.resize(bodies.size());
    const AffineConstraints<double> no_constraints;
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const Body        &body = *bodies[b];
        const unsigned int p    = body.parameters.fe_degree;
        MESHTIE_REQUIRE(p >= 1 && p <= 8,
                        "Body '" + body.parameters.name +
                          "': the matrix-free operator "
                          "is built for polynomial degrees 1 to 8, not " +
                          std::to_string(p) + ".");
        typename MatrixFree<3, double>::AdditionalData data;
        data.tasks_parallel_scheme =
          MatrixFree<3, double>::AdditionalData::none;
        data.mapping_update_flags = update_gradients | update_JxW_values;
        matrix_free[b]            = std::make_unique<MatrixFree<3, double>>();
        matrix_free[b]->reinit(body.mapping(),
                               body.dof_handler,
                               no_constraints,
                               QGauss<1>(p + 1),
                               data);
        matrix_free[b]->initialize_dof_vector(body_src[b]);
        matrix_free[b]->initialize_dof_vector(body_dst[b]);

        const auto &bp = *body_src[b].get_partitioner();
        body_owned[b]  = bp.locally_owned_size();
        body_to_global[b].resize(bp.locally_owned_size() +
                                 bp.n_ghost_indices());
        for (unsigned int k = 0; k < body_to_global[b].size(); ++k)
          {
            const auto g = system.dof_map.to_global(b, bp.local_to_global(k));
            AssertThrow(partitioner.in_local_range(g) ||
                          partitioner.is_ghost_entry(g),
                        ExcInternalError());
            body_to_global[b][k] = partitioner.global_to_local(g);
          }
      }

    // the constraint lines of every owned or ghost entry, in local positions
    // (closed: every entry is an unconstrained DoF, so one pass distributes)
    line_start.push_back(0);
    for (const auto &line : system.constraints.get_lines())
      {
        if (!(partitioner.in_local_range(line.index) ||
              partitioner.is_ghost_entry(line.index)))
          continue;
        line_row.push_back(partitioner.global_to_local(line.index));
        for (const auto &e : line.entries)
          {
            AssertThrow(
              partitioner.in_local_range(e.first) ||
                partitioner.is_ghost_entry(e.first),
              ExcMessage(
                "a master DoF of a constraint is not locally relevant"));
            entry_column.push_back(partitioner.global_to_local(e.first));
            entry_value.push_back(e.second);
          }
        line_start.push_back(entry_column.size());
        line_inhomogeneity.push_back(line.inhomogeneity);
        if (partitioner.in_local_range(line.index))
          {
            owned_constrained.push_back(line_row.back());
            owned_inhomogeneity.push_back(line.inhomogeneity);
          }
      }
    constrained_diagonal.assign(owned_constrained.size(), 1.);
  }

  MatrixFreeElasticOperator::~MatrixFreeElasticOperator() = default;

  void
  MatrixFreeElasticOperator::set_constrained_diagonal(
    const TrilinosWrappers::SparseMatrix &matrix)
  {
    const auto first = system.dof_map.locally_owned.nth_index_in_set(0);
    for (unsigned int k = 0; k < owned_constrained.size(); ++k)
      constrained_diagonal[k] =
        matrix.diag_element(first + owned_constrained[k]);
  }

  void
  MatrixFreeElasticOperator::set_constrained_diagonal(const Vector &diagonal)
  {
    for (unsigned int k = 0; k < owned_constrained.size(); ++k)
      constrained_diagonal[k] =
        diagonal.trilinos_vector()[0][owned_constrained[k]];
  }

  void
  MatrixFreeElasticOperator::apply_body(const unsigned int b,
                                        const double       k,
                                        const double       m) const
  {
    const Body  &body   = *system.bodies[b];
    const double lambda = body.material.lambda(), mu = body.material.mu();
    // the consistent mass in the cell loop (the lumped one is diagonal)
    const double rho_m = lumped ? 0. : m * body.material.density;
    auto        &src   = gather_body(b);
    auto        &dst   = body_dst[b];
    switch (body.parameters.fe_degree)
      {
#define MESHTIE_CELL_LOOP(P)                                               \
  case P:                                                                  \
    elastic_cell_loop<P>(*matrix_free[b], dst, src, lambda, mu, k, rho_m); \
    break;
        MESHTIE_CELL_LOOP(1)
        MESHTIE_CELL_LOOP(2)
        MESHTIE_CELL_LOOP(3)
        MESHTIE_CELL_LOOP(4)
        MESHTIE_CELL_LOOP(5)
        MESHTIE_CELL_LOOP(6)
        MESHTIE_CELL_LOOP(7)
        MESHTIE_CELL_LOOP(8)
#undef MESHTIE_CELL_LOOP
        default:
          AssertThrow(false, ExcInternalError());
      }
    scatter_body(b);
  }

  MatrixFreeElasticOperator::LocalVector &
  MatrixFreeElasticOperator::gather_body(const unsigned int b) const
  {
    // owned and ghost entries straight from the global vector, whose ghosts
    // are current: the cell loop then needs no exchange of its own
    auto &src = body_src[b];
    src.zero_out_ghost_values();
    for (unsigned int i = 0; i < body_to_global[b].size(); ++i)
      src.local_element(i) = global_src.local_element(body_to_global[b][i]);
    src.set_ghost_state(true);
    return src;
  }

  void
  MatrixFreeElasticOperator::scatter_body(const unsigned int b) const
  {
    for (unsigned int i = 0; i < body_owned[b]; ++i)
      global_dst.local_element(body_to_global[b][i]) +=
        body_dst[b].local_element(i);
  }

  void
  MatrixFreeElasticOperator::apply_and_condense(const double k,
                                                const double m) const
  {
    global_dst = 0.;
    global_dst.zero_out_ghost_values();
    if (k != 0 || (m != 0 && !lumped))
      for (unsigned int b = 0; b < system.bodies.size(); ++b)
        apply_body(b, k, m);
    // the lumped mass: diagonal in the global numbering
    const unsigned int n_owned = global_dst.locally_owned_size();
    if (m != 0 && lumped)
      for (unsigned int i = 0; i < n_owned; ++i)
        global_dst.local_element(i) +=
          m * mass_diag.local_element(i) * global_src.local_element(i);
    // condense: the owner of a constrained row holds its complete value and
    // adds it to the row's masters (owned or ghost) with the line's weights
    for (unsigned int l = 0; l < line_row.size(); ++l)
      {
        const unsigned int row = line_row[l];
        if (row >= n_owned)
          continue;
        const double v = global_dst.local_element(row);
        for (unsigned int e = line_start[l]; e < line_start[l + 1]; ++e)
          global_dst.local_element(entry_column[e]) += entry_value[e] * v;
      }
    global_dst.compress(VectorOperation::add);
  }

  void
  MatrixFreeElasticOperator::distribute(const Vector &x) const
  {
    copy_owned(global_src, x);
    global_src.update_ghost_values();
    // distribute the homogeneous constraints: x_i = sum_j c_ij x_j
    for (unsigned int l = 0; l < line_row.size(); ++l)
      {
        double v = 0;
        for (unsigned int e = line_start[l]; e < line_start[l + 1]; ++e)
          v += entry_value[e] * global_src.local_element(entry_column[e]);
        global_src.local_element(line_row[l]) = v;
      }
  }

  void
  MatrixFreeElasticOperator::vmult(Vector &y, const Vector &x) const
  {
    distribute(x);
    apply_and_condense(1., mass_coefficient);
    for (unsigned int k = 0; k < owned_constrained.size(); ++k)
      global_dst.local_element(owned_constrained[k]) =
        constrained_diagonal[k] * x.trilinos_vector()[0][owned_constrained[k]];
    copy_owned(y, global_dst);
  }

  void
  MatrixFreeElasticOperator::apply_cellwise(Vector           &y,
                                            const Vector     &x,
                                            const BodyKernel &kernel) const
  {
    copy_owned(global_src, x);
    global_src.update_ghost_values();
    for (const auto row : line_row)
      global_src.local_element(row) = 0.;
    global_dst = 0.;
    global_dst.zero_out_ghost_values();
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const auto &src = gather_body(b);
        body_dst[b]     = 0.;
        kernel(b, body_dst[b], src);
        scatter_body(b);
      }
    global_dst.compress(VectorOperation::add);
    for (const auto k : owned_constrained)
      global_dst.local_element(k) = 0.;
    copy_owned(y, global_dst);
  }

  void
  MatrixFreeElasticOperator::vmult_mass(Vector &y, const Vector &x) const
  {
    AssertThrow(mass_diag.size() > 0,
                ExcMessage("vmult_mass() before set_mass()"));
    distribute(x);
    apply_and_condense(0., 1.);
    for (const auto k : owned_constrained)
      global_dst.local_element(k) = 0.;
    copy_owned(y, global_dst);
  }

  void
  MatrixFreeElasticOperator::set_mass(const bool lumped_, const double factor)
  {
    lumped           = lumped_;
    mass_coefficient = factor;
    // the diagonal of M: sum over cells of rho int phi_i^2 on the mass's
    // quadrature (GLL collocated with the nodes: the lumped mass itself)
    mass_diag.reinit(global_src);
    std::vector<types::global_dof_index> indices;
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body         &body = *system.bodies[b];
        const unsigned int  p    = body.parameters.fe_degree;
        const Quadrature<3> q    = mass_quadrature(p, lumped);
        FEValues<3>         fv(body.mapping(),
                       body.scalar_fe,
                       q,
                       update_values | update_JxW_values);
        const unsigned int  ns  = body.scalar_fe.n_dofs_per_cell();
        const double        rho = body.material.density;
        std::vector<double> m(ns);
        indices.resize(body.fe.n_dofs_per_cell());
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fv.reinit(typename Triangulation<3>::cell_iterator(cell));
              for (unsigned int i = 0; i < ns; ++i)
                {
                  m[i] = 0;
                  for (unsigned int qp = 0; qp < fv.n_quadrature_points; ++qp)
                    m[i] += rho * fv.shape_value(i, qp) *
                            fv.shape_value(i, qp) * fv.JxW(qp);
                }
              cell->get_dof_indices(indices);
              system.dof_map.to_global(b, indices);
              for (unsigned int i = 0; i < indices.size(); ++i)
                mass_diag(indices[i]) +=
                  m[body.fe.system_to_component_index(i).second];
            }
      }
    mass_diag.compress(VectorOperation::add);
    mass_diag.update_ghost_values();
  }

  void
  MatrixFreeElasticOperator::condensed_rhs(Vector &rhs) const
  {
    // u_0: zero at free DoFs, the inhomogeneity at constrained ones
    global_src = 0.;
    bool any   = false;
    for (unsigned int l = 0; l < line_row.size(); ++l)
      {
        global_src.local_element(line_row[l]) = line_inhomogeneity[l];
        any = any || line_inhomogeneity[l] != 0;
      }
    if (Utilities::MPI::max(any ? 1 : 0, system.comm) > 0)
      {
        apply_and_condense(1., 0.);
        TrilinosWrappers::MPI::Vector k_u0(rhs);
        copy_owned(k_u0, global_dst);
        rhs -= k_u0;
      }
    set_constrained_rows(rhs);
  }

  void
  MatrixFreeElasticOperator::set_constrained_rows(Vector &rhs) const
  {
    for (unsigned int k = 0; k < owned_constrained.size(); ++k)
      rhs.trilinos_vector()[0][owned_constrained[k]] =
        constrained_diagonal[k] * owned_inhomogeneity[k];
  }

  double
  MatrixFreeElasticOperator::norm_estimate() const
  {
    Vector v(system.dof_map.locally_owned, system.comm), y(v);
    for (const auto i : system.dof_map.locally_owned)
      v(i) = 1. + (i % 7) / 7.;
    vmult(y, v);
    return y.l2_norm() / v.l2_norm();
  }

  std::size_t
  MatrixFreeElasticOperator::memory_consumption() const
  {
    std::size_t bytes =
      global_src.memory_consumption() + global_dst.memory_consumption() +
      (mass_diag.size() > 0 ? mass_diag.memory_consumption() : 0);
    for (unsigned int b = 0; b < matrix_free.size(); ++b)
      bytes += matrix_free[b]->memory_consumption() +
               body_src[b].memory_consumption() +
               body_dst[b].memory_consumption() +
               body_to_global[b].size() * sizeof(unsigned int);
    bytes += (line_row.size() + line_start.size() + entry_column.size() +
              owned_constrained.size()) *
               sizeof(unsigned int) +
             (entry_value.size() + line_inhomogeneity.size() +
              constrained_diagonal.size()) *
               sizeof(double);
    return bytes;
  }
} // namespace meshtie
