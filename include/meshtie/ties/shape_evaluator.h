/**
 * Fast evaluation of the scalar FE_Q shape functions on Gauss-Lobatto points
 * (values, reference gradients and second derivatives) at one reference
 * point, by their tensor-product structure: the (p+1) one-dimensional
 * Lagrange polynomials are evaluated once per direction and multiplied,
 * (p+1)^3 products instead of (p+1)^3 separate polynomial evaluations. The
 * numbering is FE_Q's. Used by the projections onto master faces and the
 * mortar integration, which evaluate whole cells at many points.
 */
#ifndef meshtie_ties_shape_evaluator_h
#define meshtie_ties_shape_evaluator_h

#include <deal.II/base/point.h>
#include <deal.II/base/polynomial.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/tensor.h>

#include <deal.II/fe/fe_tools.h>

#include <array>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  class ShapeEvaluator
  {
  public:
    explicit ShapeEvaluator(const unsigned int degree)
      : n1(degree + 1)
      , basis(Polynomials::generate_complete_Lagrange_basis(
          QGaussLobatto<1>(degree + 1).get_points()))
      , lexicographic(FETools::hierarchic_to_lexicographic_numbering<3>(degree))
    {
      for (unsigned int face_no = 0; face_no < 6; ++face_no)
        {
          const unsigned int d = face_no / 2, end = face_no % 2 ? n1 - 1 : 0;
          unsigned int       a[2], n_free         = 0;
          for (unsigned int e = 0; e < 3; ++e)
            if (e != d)
              a[n_free++] = e;
          for (unsigned int h = 0; h < lexicographic.size(); ++h)
            {
              const unsigned int l      = lexicographic[h];
              const unsigned int idx[3] = {l % n1,
                                           (l / n1) % n1,
                                           l / (n1 * n1)};
              if (idx[d] == end)
                faces[face_no].push_back({h, idx[a[0]], idx[a[1]]});
            }
        }
    }

    /**
     * A shape function that lives on a face: its number, and the indices of its
     * one-dimensional factors along the face's two free directions (in
     * ascending order). The others vanish on the face with their tangential
     * derivatives (Gauss-Lobatto nodes include the ends).
     */
    struct FaceNode
    {
      unsigned int index, i, j;
    };
    const std::vector<FaceNode> &
    face_nodes(const unsigned int face_no) const
    {
      return faces[face_no];
    }

    /** The one-dimensional functions at @p x: out[k][i] is the k-th derivative
     * of the i-th (k <= 2). */
    void
    evaluate_1d(const double x, double (&out)[3][16]) const
    {
      double tmp[3];
      for (unsigned int i = 0; i < n1; ++i)
        {
          basis[i].value(x, 2, tmp);
          for (unsigned int k = 0; k < 3; ++k)
            out[k][i] = tmp[k];
        }
    }

    unsigned int
    n_shape_functions() const
    {
      return n1 * n1 * n1;
    }

    /**
     * Values (and, if the pointers are not null, reference gradients and
     * Hessians) of all shape functions at @p xi.
     */
    void
    evaluate(const Point<3>            &xi,
             std::vector<double>       &values,
             std::vector<Tensor<1, 3>> *gradients = nullptr,
             std::vector<Tensor<2, 3>> *hessians  = nullptr) const
    {
      const unsigned int n_derivatives = hessians ? 2 : (gradients ? 1 : 0);
      double             v[3][3][16];
      double             tmp[3];
      for (unsigned int d = 0; d < 3; ++d)
        for (unsigned int i = 0; i < n1; ++i)
          {
            basis[i].value(xi[d], n_derivatives, tmp);
            for (unsigned int k = 0; k <= n_derivatives; ++k)
              v[d][k][i] = tmp[k];
          }
      const unsigned int n = n_shape_functions();
      values.resize(n);
      if (gradients)
        gradients->resize(n);
      if (hessians)
        hessians->resize(n);
      for (unsigned int h = 0; h < n; ++h)
        {
          const unsigned int l = lexicographic[h];
          const unsigned int i = l % n1, j = (l / n1) % n1, k = l / (n1 * n1);
          const double       x0 = v[0][0][i], y0 = v[1][0][j], z0 = v[2][0][k];
          values[h] = x0 * y0 * z0;
          if (gradients)
            {
              const double x1 = v[0][1][i], y1 = v[1][1][j], z1 = v[2][1][k];
              (*gradients)[h][0] = x1 * y0 * z0;
              (*gradients)[h][1] = x0 * y1 * z0;
              (*gradients)[h][2] = x0 * y0 * z1;
              if (hessians)
                {
                  const double x2 = v[0][2][i], y2 = v[1][2][j],
                               z2 = v[2][2][k];
                  Tensor<2, 3> &H = (*hessians)[h];
                  H[0][0]         = x2 * y0 * z0;
                  H[1][1]         = x0 * y2 * z0;
                  H[2][2]         = x0 * y0 * z2;
                  H[0][1] = H[1][0] = x1 * y1 * z0;
                  H[0][2] = H[2][0] = x1 * y0 * z1;
                  H[1][2] = H[2][1] = x0 * y1 * z1;
                }
            }
        }
    }

  private:
    const unsigned int                                 n1;
    const std::vector<Polynomials::Polynomial<double>> basis;
    const std::vector<unsigned int>                    lexicographic;
    std::array<std::vector<FaceNode>, 6>               faces;
  };
} // namespace meshtie

#endif
