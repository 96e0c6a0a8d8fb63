/**
 * What the tie diagnostics evaluate on both sides of a joint (private to
 * output/): the stress of a displacement gradient, and the projected
 * dilatation of the mixed formulation in a master face's cell, which may be
 * another rank's (tie_diagnostics.cc, interface_traction.cc).
 */
#ifndef meshtie_output_tie_fields_h
#define meshtie_output_tie_fields_h

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/symmetric_tensor.h>

#include <deal.II/fe/fe_dgp.h>
#include <deal.II/fe/fe_values.h>

#include <meshtie/system/elastic_system.h>
#include <meshtie/ties/shape_evaluator.h>
#include <meshtie/ties/ties.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>

namespace meshtie
{
  namespace tie_fields
  {
    /**
     * The stress of the displacement gradient @p grad; with the mixed
     * formulation the dilatation @p theta is the projected one of the cell
     * (NaN: trace of the strain).
     */
    inline SymmetricTensor<2, 3>
    stress(const Tensor<2, 3>       &grad,
           const MaterialParameters &m,
           const double theta = std::numeric_limits<double>::quiet_NaN())
    {
      const SymmetricTensor<2, 3> eps = symmetrize(grad);
      return m.lambda() * (std::isnan(theta) ? trace(eps) : theta) *
               unit_symmetric_tensor<3>() +
             2 * m.mu() * eps;
    }

    /**
     * The projected dilatation Pi(div u) in the cells of master faces of
     * mixed bodies, at a point of the cell's reference coordinates. The cell
     * is known by its face only (support points and DoFs, possibly of another
     * rank), so its geometry is the isoparametric one of the support points,
     * as in the projections onto it; M and B on p + 1 Gauss points per
     * direction as in the assembly.
     */
    class MasterDilatation
    {
    public:
      MasterDilatation(const ElasticSystem                 &system,
                       const TrilinosWrappers::MPI::Vector &ghosted)
        : system(system)
        , ghosted(ghosted)
      {}

      /** NaN if the face's body does not have the mixed formulation. */
      double
      value(const unsigned int face_index,
            const MasterFace  &face,
            const Point<3>    &unit)
      {
        if (!system.mixed(face.body))
          return std::numeric_limits<double>::quiet_NaN();
        const Degree &d  = degree(face.degree);
        auto          it = coefficients.find(face_index);
        if (it == coefficients.end())
          it = coefficients.emplace(face_index, project(d, face)).first;
        double v = 0;
        for (unsigned int a = 0; a < it->second.size(); ++a)
          v += it->second[a] * d.pressure.shape_value(a, unit);
        return v;
      }

    private:
      struct Degree
      {
        Degree(const unsigned int p)
          : shapes(p)
          , pressure(p - 1)
          , quadrature(p + 1)
        {
          values.resize(quadrature.size());
          gradients.resize(quadrature.size());
          pressure_values.reinit(pressure.n_dofs_per_cell(), quadrature.size());
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              shapes.evaluate(quadrature.point(q), values[q], &gradients[q]);
              for (unsigned int a = 0; a < pressure.n_dofs_per_cell(); ++a)
                pressure_values(a, q) =
                  pressure.shape_value(a, quadrature.point(q));
            }
        }
        ShapeEvaluator                         shapes;
        FE_DGP<3>                              pressure;
        QGauss<3>                              quadrature;
        std::vector<std::vector<double>>       values;
        std::vector<std::vector<Tensor<1, 3>>> gradients;
        FullMatrix<double>                     pressure_values;
      };

      const Degree &
      degree(const unsigned int p)
      {
        auto &d = degrees[p];
        if (!d)
          d = std::make_unique<Degree>(p);
        return *d;
      }

      Vector<double>
      project(const Degree &d, const MasterFace &face) const
      {
        const unsigned int n  = face.points.size(),
                           np = d.pressure.n_dofs_per_cell();
        FullMatrix<double> m(np, np);
        Vector<double>     b(np), c(np);
        for (unsigned int q = 0; q < d.quadrature.size(); ++q)
          {
            Tensor<2, 3> jacobian;
            for (unsigned int k = 0; k < n; ++k)
              for (unsigned int i = 0; i < 3; ++i)
                jacobian[i] += face.points[k][i] * d.gradients[q][k];
            const double jxw = determinant(jacobian) * d.quadrature.weight(q);
            const Tensor<2, 3> inverse_transpose = transpose(invert(jacobian));
            double             div               = 0;
            for (unsigned int k = 0; k < n; ++k)
              {
                const Tensor<1, 3> g = inverse_transpose * d.gradients[q][k];
                for (unsigned int i = 0; i < 3; ++i)
                  div += ghosted(face.dofs[i * n + k]) * g[i];
              }
            for (unsigned int a = 0; a < np; ++a)
              {
                const double qa = d.pressure_values(a, q) * jxw;
                b[a] += qa * div;
                for (unsigned int e = 0; e < np; ++e)
                  m(a, e) += qa * d.pressure_values(e, q);
              }
          }
        FullMatrix<double> inverse(np, np);
        inverse.invert(m);
        inverse.vmult(c, b);
        return c;
      }

      const ElasticSystem                            &system;
      const TrilinosWrappers::MPI::Vector            &ghosted;
      std::map<unsigned int, std::unique_ptr<Degree>> degrees;
      std::map<unsigned int, Vector<double>>          coefficients;
    };
  } // namespace tie_fields
} // namespace meshtie

#endif
