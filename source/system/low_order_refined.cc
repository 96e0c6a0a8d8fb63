#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_tools.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <meshtie/system/low_order_refined.h>
#include <meshtie/system/node_blocks.h>

#include <array>

namespace meshtie
{
  namespace
  {
    /**
     * Stiffness of the trilinear elasticity element with corners @p x (in
     * deal.II's vertex order), 2x2x2 Gauss points; DoF 3 v + c is component
     * c of vertex v.
     */
    void
    trilinear_stiffness(const std::array<Point<3>, 8> &x,
                        const double                   lambda,
                        const double                   mu,
                        FullMatrix<double>            &k)
    {
      k                 = 0;
      const double g[2] = {0.5 - 0.5 / std::sqrt(3.),
                           0.5 + 0.5 / std::sqrt(3.)};
      for (unsigned int q = 0; q < 8; ++q)
        {
          const double xi[3] = {g[q & 1], g[(q >> 1) & 1], g[(q >> 2) & 1]};
          // reference gradients of the 8 shape functions
          Tensor<1, 3> dref[8];
          for (unsigned int v = 0; v < 8; ++v)
            for (unsigned int d = 0; d < 3; ++d)
              {
                double p = 1;
                for (unsigned int e = 0; e < 3; ++e)
                  {
                    const bool   one = (v >> e) & 1;
                    const double f   = one ? xi[e] : 1 - xi[e];
                    p *= (e == d) ? (one ? 1. : -1.) : f;
                  }
                dref[v][d] = p;
              }
          Tensor<2, 3> jac;
          for (unsigned int v = 0; v < 8; ++v)
            for (unsigned int a = 0; a < 3; ++a)
              for (unsigned int d = 0; d < 3; ++d)
                jac[a][d] += x[v][a] * dref[v][d];
          const double       det = determinant(jac);
          const Tensor<2, 3> inv = invert(jac);
          // dN/dx = J^-T dN/dxi
          Tensor<1, 3> grad[8];
          for (unsigned int v = 0; v < 8; ++v)
            grad[v] = transpose(inv) * dref[v];
          const double w = std::abs(det) / 8.;
          for (unsigned int i = 0; i < 8; ++i)
            for (unsigned int j = 0; j < 8; ++j)
              {
                const double gg = grad[i] * grad[j];
                for (unsigned int a = 0; a < 3; ++a)
                  for (unsigned int b = 0; b < 3; ++b)
                    {
                      // a(u, v) = lambda div u div v + mu (grad u : grad v +
                      // grad u : grad v^T)
                      double v = lambda * grad[i][a] * grad[j][b] +
                                 mu * grad[i][b] * grad[j][a];
                      if (a == b)
                        v += mu * gg;
                      k(3 * i + a, 3 * j + b) += w * v;
                    }
              }
        }
    }

    /** Visit every sub-cell of every owned cell: f(body, cell DoFs (3 per
     * vertex), corners). */
    template <class F>
    void
    for_each_sub_cell(const ElasticSystem &system,
                      const bool           want_points,
                      const F             &f)
    {
      std::vector<types::global_dof_index> sub(24);
      std::array<Point<3>, 8>              corners;
      for (unsigned int b = 0; b < system.bodies.size(); ++b)
        {
          const Body                     &body = *system.bodies[b];
          const unsigned int              p    = body.parameters.fe_degree;
          const std::vector<unsigned int> lex =
            FETools::lexicographic_to_hierarchic_numbering<3>(p);
          FEValues<3>                          fv(body.mapping(),
                         body.scalar_fe,
                         Quadrature<3>(
                           body.scalar_fe.get_unit_support_points()),
                         update_quadrature_points);
          std::vector<types::global_dof_index> indices(
            body.fe.n_dofs_per_cell());
          for (const auto &cell : body.dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                cell->get_dof_indices(indices);
                system.dof_map.to_global(b, indices);
                if (want_points)
                  fv.reinit(typename Triangulation<3>::cell_iterator(cell));
                for (unsigned int k = 0; k < p; ++k)
                  for (unsigned int j = 0; j < p; ++j)
                    for (unsigned int i = 0; i < p; ++i)
                      {
                        for (unsigned int v = 0; v < 8; ++v)
                          {
                            const unsigned int node =
                              lex[(i + (v & 1)) +
                                  (p + 1) * ((j + ((v >> 1) & 1)) +
                                             (p + 1) * (k + ((v >> 2) & 1)))];
                            for (unsigned int c = 0; c < 3; ++c)
                              sub[3 * v + c] =
                                indices[body.fe.component_to_system_index(
                                  c, node)];
                            if (want_points)
                              corners[v] = fv.quadrature_point(node);
                          }
                        f(body, sub, corners);
                      }
              }
        }
    }
  } // namespace

  void
  assemble_low_order_refined(const ElasticSystem            &system,
                             TrilinosWrappers::SparseMatrix &lor)
  {
    TrilinosWrappers::SparsityPattern    sp(system.dof_map.locally_owned,
                                         system.dof_map.locally_owned,
                                         system.relevant_dofs,
                                         system.comm);
    std::vector<types::global_dof_index> work;
    for_each_sub_cell(system,
                      false,
                      [&](const Body &,
                          const std::vector<types::global_dof_index> &sub,
                          const auto &) {
                        // whole nodes for ML (system/node_blocks.h)
                        add_condensed_entries_by_node(system.constraints,
                                                      sub,
                                                      sp,
                                                      work);
                      });
    sp.compress();
    lor.reinit(sp);
    FullMatrix<double> k(24, 24);
    for_each_sub_cell(
      system,
      true,
      [&](const Body                                 &body,
          const std::vector<types::global_dof_index> &sub,
          const std::array<Point<3>, 8>              &corners) {
        // the shear part A of a mixed body in the saddle-point solve
        const double lambda = system.pressure && body.material.mixed() ?
                                0. :
                                body.material.lambda();
        trilinear_stiffness(corners, lambda, body.material.mu(), k);
        system.constraints.distribute_local_to_global(k, sub, lor);
      });
    lor.compress(VectorOperation::add);
  }
} // namespace meshtie
