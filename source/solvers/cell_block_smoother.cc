#include <deal.II/base/polynomial.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/lac/lapack_full_matrix.h>

#include <deal.II/matrix_free/fe_evaluation.h>
#include <deal.II/matrix_free/matrix_free.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/solvers/cell_block_smoother.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace meshtie
{
  namespace
  {
    /** The end of a cell in one direction: a neighbour of this extent ratio,
     * free, or dropped. */
    struct End
    {
      enum Kind
      {
        neighbour,
        free,
        dropped
      } kind       = free;
      double ratio = 1;
      /** A key for the cache of 1D problems (ratios to 1e-6 relative). */
      long
      key() const
      {
        return kind == neighbour ? std::lround(1e6 * std::log(ratio)) * 4 :
               kind == free      ? 1 :
                                   3;
      }
    };

    /** The extent of cell @p c along its reference direction @p dir: the
     * distance of the face centres. */
    template <typename Iterator>
    double
    extent(const Iterator &c, const unsigned int dir)
    {
      return c->face(2 * dir)->center().distance(
        c->face(2 * dir + 1)->center());
    }

    /** The 1D stiffness and mass matrices of GLL Lagrange polynomials on [0,
     * 1], Gauss points. */
    void
    reference_matrices(const unsigned int  p,
                       FullMatrix<double> &L,
                       FullMatrix<double> &M)
    {
      const unsigned int n     = p + 1;
      const auto         basis = Polynomials::generate_complete_Lagrange_basis(
        QGaussLobatto<1>(n).get_points());
      const QGauss<1> q(n);
      L.reinit(n, n);
      M.reinit(n, n);
      std::vector<double>              v(2);
      std::vector<std::vector<double>> val(n, std::vector<double>(q.size())),
        der(n, std::vector<double>(q.size()));
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int k = 0; k < q.size(); ++k)
          {
            basis[i].value(q.point(k)[0], v);
            val[i][k] = v[0];
            der[i][k] = v[1];
          }
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int j = 0; j < n; ++j)
          for (unsigned int k = 0; k < q.size(); ++k)
            {
              L(i, j) += der[i][k] * der[j][k] * q.weight(k);
              M(i, j) += val[i][k] * val[j][k] * q.weight(k);
            }
    }

    /**
     * The generalized eigenproblem L s = lambda M s of unit extent with the
     * neighbours' diagonal entries added at the ends (a neighbour of extent
     * ratio r adds L_nn / r and r M_nn), or the end's node decoupled.
     */
    CellBlockSmoother::Eigen1D
    solve_1d(const FullMatrix<double> &L_ref,
             const FullMatrix<double> &M_ref,
             const End                 low,
             const End                 high)
    {
      const unsigned int       n = L_ref.m();
      LAPACKFullMatrix<double> L(n, n), M(n, n);
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int j = 0; j < n; ++j)
          {
            L(i, j) = L_ref(i, j);
            M(i, j) = M_ref(i, j);
          }
      const auto apply_end = [&](const End &end, const unsigned int node) {
        if (end.kind == End::neighbour)
          {
            L(node, node) += L_ref(n - 1 - node, n - 1 - node) / end.ratio;
            M(node, node) += end.ratio * M_ref(n - 1 - node, n - 1 - node);
          }
        else if (end.kind == End::dropped)
          {
            // decoupled: the smoother's input and output are zero there
            for (unsigned int j = 0; j < n; ++j)
              L(node, j) = L(j, node) = M(node, j) = M(j, node) = 0;
            L(node, node) = M(node, node) = 1;
          }
      };
      apply_end(low, 0);
      apply_end(high, n - 1);
      std::vector<dealii::Vector<double>> vectors(n);
      L.compute_generalized_eigenvalues_symmetric(M, vectors);
      CellBlockSmoother::Eigen1D e;
      e.vectors.resize(n * n);
      e.values.resize(n);
      for (unsigned int k = 0; k < n; ++k)
        {
          e.values[k] = std::max(L.eigenvalue(k).real(), 0.);
          for (unsigned int i = 0; i < n; ++i)
            e.vectors[i * n + k] = vectors[k][i];
        }
      return e;
    }

    /**
     * data = (A (x) A (x) A) data on n^3 lexicographic values, with A = S^T
     * (@p transpose) or S per direction (S row i: node, column k: mode).
     */
    template <int n, bool transpose>
    void
    apply_tensor(const std::array<const double *, 3> &S, double *data)
    {
      double tmp[n];
      // direction 0 (x, lines contiguous)
      {
        const double *A = S[0];
        for (int line = 0; line < n * n; ++line)
          {
            double *x = data + line * n;
            for (int i = 0; i < n; ++i)
              {
                double sum = 0;
                for (int j = 0; j < n; ++j)
                  sum += (transpose ? A[j * n + i] : A[i * n + j]) * x[j];
                tmp[i] = sum;
              }
            for (int i = 0; i < n; ++i)
              x[i] = tmp[i];
          }
      }
      // directions 1 and 2: rows of n values along x at a time; direction 1
      // within each slab of constant z (offset z n^2, stride n), direction 2
      // for each y (offset y n, stride n^2)
      double rows[n][n];
      for (int dir = 1; dir < 3; ++dir)
        {
          const double *A      = S[dir];
          const int     stride = dir == 1 ? n : n * n;
          const int     step   = dir == 1 ? n * n : n;
          for (int o = 0; o < n; ++o)
            {
              double *x = data + o * step;
              for (int i = 0; i < n; ++i)
                {
                  for (int q = 0; q < n; ++q)
                    rows[i][q] = 0;
                  for (int j = 0; j < n; ++j)
                    {
                      const double  a = transpose ? A[j * n + i] : A[i * n + j];
                      const double *y = x + j * stride;
                      for (int q = 0; q < n; ++q)
                        rows[i][q] += a * y[q];
                    }
                }
              for (int i = 0; i < n; ++i)
                for (int q = 0; q < n; ++q)
                  x[i * stride + q] = rows[i][q];
            }
        }
    }

    template <int degree>
    void
    block_loop(const MatrixFree<3, double>                      &mf,
               LinearAlgebra::distributed::Vector<double>       &dst,
               const LinearAlgebra::distributed::Vector<double> &src,
               const std::vector<CellBlockSmoother::Eigen1D>    &problems,
               const std::vector<CellBlockSmoother::CellData>   &cells,
               const std::array<std::array<double, 3>, 3>       &k,
               const double                                      mass)
    {
      constexpr int n = degree + 1, n3 = n * n * n;
      mf.template cell_loop<LinearAlgebra::distributed::Vector<double>,
                            LinearAlgebra::distributed::Vector<double>>(
        [&](const MatrixFree<3, double>                      &data,
            LinearAlgebra::distributed::Vector<double>       &out,
            const LinearAlgebra::distributed::Vector<double> &in,
            const std::pair<unsigned int, unsigned int>      &range) {
          FEEvaluation<3, degree, degree + 1, 3, double> phi(data);
          constexpr unsigned int width = VectorizedArray<double>::size();
          double                 values[n3];
          for (unsigned int batch = range.first; batch < range.second; ++batch)
            {
              phi.reinit(batch);
              phi.read_dof_values(in);
              VectorizedArray<double> *v = phi.begin_dof_values();
              for (unsigned int lane = 0;
                   lane < data.n_active_entries_per_cell_batch(batch);
                   ++lane)
                {
                  const auto  &cell  = cells[batch * width + lane];
                  const double h[3]  = {cell.extent[0],
                                        cell.extent[1],
                                        cell.extent[2]};
                  const double scale = 1. / (h[0] * h[1] * h[2]);
                  for (unsigned int d = 0; d < 3; ++d)
                    {
                      const CellBlockSmoother::Eigen1D *e[3] = {
                        &problems[cell.problem[3 * d]],
                        &problems[cell.problem[3 * d + 1]],
                        &problems[cell.problem[3 * d + 2]]};
                      const std::array<const double *, 3> S = {
                        {e[0]->vectors.data(),
                         e[1]->vectors.data(),
                         e[2]->vectors.data()}};
                      for (int i = 0; i < n3; ++i)
                        values[i] = v[d * n3 + i][lane];
                      apply_tensor<n, true>(S, values);
                      // the eigenvalues of A_c,d: sum_e k_de lambda_e / h_e^2 +
                      // m rho
                      double ev[3][n], largest = 0;
                      for (unsigned int e2 = 0; e2 < 3; ++e2)
                        {
                          const double c = k[d][e2] / (h[e2] * h[e2]);
                          for (int i = 0; i < n; ++i)
                            ev[e2][i] = c * e[e2]->values[i];
                          largest += ev[e2][n - 1];
                        }
                      const double floor = 1e-3 * largest;
                      for (int i2 = 0, i = 0; i2 < n; ++i2)
                        for (int i1 = 0; i1 < n; ++i1)
                          {
                            const double base = ev[2][i2] + ev[1][i1] + mass;
                            for (int i0 = 0; i0 < n; ++i0, ++i)
                              values[i] *=
                                scale / std::max(base + ev[0][i0], floor);
                          }
                      apply_tensor<n, false>(S, values);
                      for (int i = 0; i < n3; ++i)
                        v[d * n3 + i][lane] = values[i];
                    }
                }
              phi.distribute_local_to_global(out);
            }
        },
        dst,
        src,
        true);
    }
  } // namespace

  CellBlockSmoother::CellBlockSmoother(const ElasticSystem             &system_,
                                       const MatrixFreeElasticOperator &op_)
    : system(system_)
    , op(op_)
  {
    const unsigned int n_bodies = system.bodies.size();
    problems.resize(n_bodies);
    cells.resize(n_bodies);
    for (unsigned int b = 0; b < n_bodies; ++b)
      {
        const Body                  &body = *system.bodies[b];
        const MatrixFree<3, double> &mf   = op.body_matrix_free(b);
        const unsigned int           p    = body.parameters.fe_degree;
        FullMatrix<double>           L_ref, M_ref;
        reference_matrices(p, L_ref, M_ref);
        std::map<std::pair<long, long>, unsigned int> known;
        const auto problem = [&](const End &low, const End &high) {
          const auto key = std::make_pair(low.key(), high.key());
          const auto it  = known.find(key);
          if (it != known.end())
            return it->second;
          problems[b].push_back(solve_1d(L_ref, M_ref, low, high));
          return known[key] = problems[b].size() - 1;
        };

        constexpr unsigned int width = VectorizedArray<double>::size();
        cells[b].resize(mf.n_cell_batches() * width);
        const FiniteElement<3>              &fe = body.fe;
        std::vector<types::global_dof_index> face_dofs(fe.n_dofs_per_face());
        for (unsigned int batch = 0; batch < mf.n_cell_batches(); ++batch)
          for (unsigned int lane = 0;
               lane < mf.n_active_entries_per_cell_batch(batch);
               ++lane)
            {
              const auto cell = mf.get_cell_iterator(batch, lane);
              CellData  &data = cells[b][batch * width + lane];
              std::array<std::array<End, 6>, 3> ends; // per component, per face
              for (unsigned int dir = 0; dir < 3; ++dir)
                data.extent[dir] = extent(cell, dir);
              for (const unsigned int f : GeometryInfo<3>::face_indices())
                {
                  const double h = data.extent[f / 2];
                  if (!cell->at_boundary(f))
                    {
                      const bool         coarser = cell->neighbor_is_coarser(f);
                      const auto         nb      = cell->neighbor(f);
                      const unsigned int nf =
                        coarser ? cell->neighbor_of_coarser_neighbor(f).first :
                                  cell->neighbor_of_neighbor(f);
                      double h_nb = extent(nb, nf / 2);
                      if (nb->has_children())
                        h_nb /= 2;
                      for (unsigned int d = 0; d < 3; ++d)
                        {
                          ends[d][f].kind  = End::neighbour;
                          ends[d][f].ratio = h_nb / h;
                        }
                      continue;
                    }
                  // a boundary face: dropped for the components it constrains
                  // entirely
                  cell->face(f)->get_dof_indices(face_dofs);
                  system.dof_map.to_global(b, face_dofs);
                  std::array<bool, 3> all = {{true, true, true}};
                  for (unsigned int i = 0; i < face_dofs.size(); ++i)
                    if (!system.constraints.is_constrained(face_dofs[i]))
                      all[fe.face_system_to_component_index(i).first] = false;
                  for (unsigned int d = 0; d < 3; ++d)
                    ends[d][f].kind = all[d] ? End::dropped : End::free;
                }
              for (unsigned int d = 0; d < 3; ++d)
                for (unsigned int dir = 0; dir < 3; ++dir)
                  data.problem[3 * d + dir] =
                    problem(ends[d][2 * dir], ends[d][2 * dir + 1]);
            }
      }

    // W: 1 / sqrt(number of cells sharing the DoF), in the global numbering
    // (every DoF belongs to one body), applied to the input and the output
    MatrixFreeElasticOperator::LocalVector count(system.dof_map.locally_owned,
                                                 system.relevant_dofs,
                                                 system.comm);
    for (unsigned int b = 0; b < n_bodies; ++b)
      {
        const Body                          &body = *system.bodies[b];
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell->get_dof_indices(indices);
              system.dof_map.to_global(b, indices);
              for (const auto i : indices)
                count(i) += 1.;
            }
      }
    count.compress(VectorOperation::add);
    weight.reinit(system.dof_map.locally_owned, system.comm);
    scaled.reinit(weight);
    for (unsigned int i = 0; i < count.locally_owned_size(); ++i)
      weight.trilinos_vector()[0][i] =
        1. / std::sqrt(std::max(count.local_element(i), 1.));
  }

  void
  CellBlockSmoother::vmult(Vector &y, const Vector &x) const
  {
    scaled = x;
    scaled.scale(weight);
    op.apply_cellwise(
      y, scaled, [this](const unsigned int b, auto &dst, const auto &src) {
        const Body  &body   = *system.bodies[b];
        const double lambda = body.material.lambda(), mu = body.material.mu();
        std::array<std::array<double, 3>, 3> k;
        for (unsigned int d = 0; d < 3; ++d)
          for (unsigned int e = 0; e < 3; ++e)
            k[d][e] = d == e ? lambda + 2 * mu : mu;
        const double mass = op.mass_factor() * body.material.density;
        switch (body.parameters.fe_degree)
          {
#define MESHTIE_BLOCK_LOOP(P)                                            \
  case P:                                                                \
    block_loop<P>(                                                       \
      op.body_matrix_free(b), dst, src, problems[b], cells[b], k, mass); \
    break;
            MESHTIE_BLOCK_LOOP(1)
            MESHTIE_BLOCK_LOOP(2)
            MESHTIE_BLOCK_LOOP(3)
            MESHTIE_BLOCK_LOOP(4)
            MESHTIE_BLOCK_LOOP(5)
            MESHTIE_BLOCK_LOOP(6)
            MESHTIE_BLOCK_LOOP(7)
            MESHTIE_BLOCK_LOOP(8)
#undef MESHTIE_BLOCK_LOOP
            default:
              AssertThrow(false, ExcInternalError());
          }
      });
    y.scale(weight);
  }

  double
  max_cell_aspect_ratio(const ElasticSystem &system)
  {
    double ratio = 1;
    for (const auto &body : system.bodies)
      for (const auto &cell : body->triangulation->active_cell_iterators())
        if (cell->is_locally_owned())
          {
            const double h[3] = {extent(cell, 0),
                                 extent(cell, 1),
                                 extent(cell, 2)};
            ratio             = std::max(ratio,
                             std::max({h[0], h[1], h[2]}) /
                               std::min({h[0], h[1], h[2]}));
          }
    return Utilities::MPI::max(ratio, system.comm);
  }

} // namespace meshtie
