/**
 * The FEValues and scratch data of one body's cell kernels (private to
 * system/: elastic_system.cc, assembly.cc).
 */
#ifndef meshtie_system_assembly_scratch_h
#define meshtie_system_assembly_scratch_h

#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_dgp.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <meshtie/system/elastic_system.h>

#include <memory>
#include <vector>

namespace meshtie
{
  /** FEValues objects of one body, reused over its cells. */
  struct AssemblyScratch
  {
    AssemblyScratch(const Body &body)
      : fe_values(body.mapping(),
                  body.scalar_fe,
                  QGauss<3>(body.parameters.fe_degree + 1),
                  update_values | update_gradients | update_JxW_values |
                    update_quadrature_points)
      , fe_face_values(body.mapping(),
                       body.scalar_fe,
                       QGauss<2>(body.parameters.fe_degree + 1),
                       update_values | update_JxW_values |
                         update_quadrature_points | update_normal_vectors)
    {
      const unsigned int n = body.fe.n_dofs_per_cell();
      component.resize(n);
      base.resize(n);
      for (unsigned int i = 0; i < n; ++i)
        {
          component[i] = body.fe.system_to_component_index(i).first;
          base[i]      = body.fe.system_to_component_index(i).second;
        }
      if (body.material.mixed())
        {
          // the pressure basis P_{p-1} at the quadrature points
          pressure_fe =
            std::make_unique<FE_DGP<3>>(body.parameters.fe_degree - 1);
          const auto &q = fe_values.get_quadrature();
          pressure_values.reinit(pressure_fe->n_dofs_per_cell(), q.size());
          for (unsigned int a = 0; a < pressure_fe->n_dofs_per_cell(); ++a)
            for (unsigned int k = 0; k < q.size(); ++k)
              pressure_values(a, k) = pressure_fe->shape_value(a, q.point(k));
        }
    }
    /**
     * M and B of the mixed formulation on the cell fe_values is at: B(a, i)
     * = (q_a, div N_i) (the divergence of N_i is dN_base / dx_component).
     */
    void
    dilatation_blocks(CellDilatation &out)
    {
      const unsigned int np = pressure_values.m(),
                         nq = fe_values.n_quadrature_points,
                         n  = component.size();
      out.m.reinit(np, np);
      out.b.reinit(np, n);
      for (unsigned int q = 0; q < nq; ++q)
        {
          const double w = fe_values.JxW(q);
          for (unsigned int a = 0; a < np; ++a)
            {
              const double qa = pressure_values(a, q) * w;
              for (unsigned int c = 0; c < np; ++c)
                out.m(a, c) += qa * pressure_values(c, q);
              for (unsigned int i = 0; i < n; ++i)
                out.b(a, i) +=
                  qa * fe_values.shape_grad(base[i], q)[component[i]];
            }
        }
    }
    /** c = M^-1 B u: the coefficients of the projected dilatation of @p u on
     * the cell. */
    void
    project_dilatation(const CellDilatation &blocks,
                       const Vector<double> &u,
                       Vector<double>       &c)
    {
      Vector<double> bu(blocks.m.m());
      blocks.b.vmult(bu, u);
      inverse_mass.reinit(blocks.m.m(), blocks.m.n());
      inverse_mass.invert(blocks.m);
      c.reinit(bu.size());
      inverse_mass.vmult(c, bu);
    }
    FEValues<3>                 fe_values;
    FEFaceValues<3>             fe_face_values;
    std::vector<unsigned int>   component, base;
    FullMatrix<double>          d, g;
    std::vector<Vector<double>> load_values;
    /** Mixed formulation: the pressure element and its values at the quadrature
     * points. */
    std::unique_ptr<FE_DGP<3>> pressure_fe;
    FullMatrix<double>         pressure_values;
    CellDilatation             blocks;
    FullMatrix<double>         inverse_mass, mb;
  };
} // namespace meshtie

#endif
