/**
 * Dual mortar ties: the constraint of every tied slave DoF is
 *
 *   D_i u_s,i + sum_b E_ib u_s,b = sum_j M_ij u_m,j,
 *   D_i = int psi_i phi_i,  E_ib = int psi_i phi_b,  M_ij = int psi_i phi_j^m,
 *
 * integrated over the slave surface, with psi_i the dual (biorthogonal) basis
 * of the slave face: psi_i = sum_k a_ik phi_k, a = D N^-1 (Wohlmuth; Popp et
 * al. 2012). Nodes that are not tied (outside the master coverage, or with a
 * Dirichlet condition in that component) have no dual function: their shape
 * function is given to the tied nodes of the face (phi_l + gamma_l phi_b), so
 * the dual functions of a face still sum to one and the constraint stays
 * consistent; their values enter the constraints of their neighbours (E_ib).
 *
 * The integrals are segment-based: each master face that overlaps a slave
 * face is projected with it onto the plane tangent to the slave face at its
 * centre, clipped against it (Sutherland-Hodgman), the overlap polygon is
 * mapped into the slave face's reference coordinates and cut into triangles,
 * and a collapsed Gauss rule on every triangle integrates exactly what a
 * flat interface of straight-edged faces needs (degree 2 max(p_s, p_m) + 2).
 * Every quadrature point is projected onto its master face (Newton). With the
 * rigid-body correction the master's infinitesimal rotation W_m times the
 * offset is added: W_m R_i / D_i with R_i = int psi_i (x_s - x_p) and W_m taken
 * at the node's own projection (constant for rigid and linear fields, so all
 * six rigid motions and the patch test stay exact across gaps; one master
 * cell per line, as in the node-to-face rule).
 */
#ifndef meshtie_ties_mortar_h
#define meshtie_ties_mortar_h

#include <deal.II/base/array_view.h>

#include <deal.II/lac/full_matrix.h>

#include <meshtie/ties/master_surface.h>
#include <meshtie/ties/mortar_geometry.h>

#include <algorithm>
#include <map>
#include <vector>

namespace meshtie
{
  /** The accumulated constraint equation of one slave DoF (summed over faces
   * and ranks). */
  struct MortarRow
  {
    /** D_i over the covered slave surface, and the integral of phi_i over the
     * same faces. */
    double d = 0, d_full = 0;
    /**
     * M_ij for master DoFs, -E_ib for untied slave DoFs: contributions in the
     * order they were integrated (an index may appear many times) until
     * compress() sums them.
     */
    std::vector<std::pair<types::global_dof_index, double>> entries;
    /** R_i = int psi_i (x_s - x_p): the offset the rigid-body correction
     * rotates. */
    Tensor<1, 3> moment;
    /**
     * sum over faces of D_i(face) times the change of the face's coefficients
     * when the face is integrated with half the pieces (curved faces only):
     * change / d bounds the change of the row's coefficients.
     */
    double change = 0;

    /** Sort the entries by index and sum the contributions to each. */
    void
    compress()
    {
      std::stable_sort(entries.begin(),
                       entries.end(),
                       [](const auto &a, const auto &b) {
                         return a.first < b.first;
                       });
      unsigned int n = 0;
      for (unsigned int i = 0; i < entries.size(); ++i)
        if (n > 0 && entries[n - 1].first == entries[i].first)
          entries[n - 1].second += entries[i].second;
        else
          entries[n++] = entries[i];
      entries.resize(n);
    }

    template <class Archive>
    void
    serialize(Archive &ar, const unsigned int)
    {
      ar &d &d_full &entries &moment &change;
    }
  };

  /** What the integration of one slave face found. */
  struct MortarFaceResult
  {
    /** Area of the face covered by master faces, per master face's body. */
    std::map<unsigned int, double> covered_area;
    double                         face_area = 0;
    /** Overlap segments dropped (projection failed or too far). */
    unsigned int dropped_segments = 0;
    /** Tied nodes (per set of components) left out of this face's dual
     * basis: their dual function on the covered part was ill-conditioned
     * or singular (a sliver of coverage). */
    unsigned int unstable_nodes = 0;
    /** Every overlap was integrated exactly (both faces parallelograms, or the
     * element-based rule, which is not refined by subdivision). */
    bool exact = true;
  };

  /** A quadrature point of the covered part of a slave face. */
  struct MortarPoint
  {
    double w;
    /** The slave face's shape functions (in the order of face_nodes()). */
    std::vector<double> phi;
    /** The master face (index into the surface) and its cell's shape functions
     * at x_p. */
    unsigned int        master;
    std::vector<double> values;
    /** x_s - x_p. */
    Tensor<1, 3> offset;
  };

  /**
   * The dual basis of the tied nodes @p act of a slave face,
   * psi_i = sum_l a_il (phi_act[l] + gamma_l sum_b phi_rem[b]): the untied
   * nodes' shape functions (@p rem) are given to the tied ones in proportion
   * to their integrals, so that the dual functions still sum to one.
   */
  struct FaceDualBasis
  {
    std::vector<unsigned int> act, rem;
    std::vector<double>       gamma;
    FullMatrix<double>        a;
  };

  /**
   * The dual basis a = D N^-1 of a slave face from its mass matrix @p mc
   * over the covered part (face nodes), the row sums @p dc of it, the
   * integrals @p d_full over the whole face and which face nodes are tied.
   * Returns false if N is singular (reciprocal condition below 1e-12: a
   * sliver of coverage); with no tied node, `act` is empty.
   */
  bool
  make_dual_basis(const FullMatrix<double>  &mc,
                  const std::vector<double> &dc,
                  const std::vector<double> &d_full,
                  const std::vector<bool>   &tied_nodes,
                  FaceDualBasis             &basis);

  class MortarIntegrator
  {
  public:
    /**
     * @p cos_angle: the master normal must oppose the slave normal within this;
     * @p max_distance(diameter): largest gap of a quadrature point to its
     * master face, given the master face diameter.
     */
    MortarIntegrator(const MasterSurface                 &surface,
                     const bool                           rigid_correction,
                     const unsigned int                   edge_subdivisions,
                     const bool                           element_based,
                     const double                         cos_angle,
                     const std::function<double(double)> &max_distance);

    /**
     * Integrate slave face @p slave (a MasterFace record of the slave cell)
     * against the master faces @p candidates (indices into the surface) and
     * add the equations of its tied DoFs to @p rows. @p tied[c * n_face + j]
     * says whether component c of face node j (in the order of
     * face_nodes()) is tied.
     */
    MortarFaceResult
    integrate(const MasterFace                             &slave,
              const std::vector<unsigned int>              &candidates,
              const std::vector<bool>                      &tied,
              std::map<types::global_dof_index, MortarRow> &rows) const;

    /** Straight pieces per master edge where a face is curved or distorted. */
    unsigned int
    pieces() const
    {
      return edge_subdivisions > 0 ? edge_subdivisions : 16;
    }

    /** Cell-local indices of the scalar shape functions of face @p face_no,
     * degree @p p. */
    const std::vector<unsigned int> &
    face_nodes(const unsigned int degree, const unsigned int face_no) const;

  private:
    /** The quadrature points of one face, in storage reused over faces. */
    struct PointPool
    {
      std::vector<MortarPoint> &pool;
      unsigned int              size = 0;

      MortarPoint &
      add()
      {
        if (size == pool.size())
          pool.emplace_back();
        return pool[size++];
      }
    };

    const FE_Q<3> &
    fe(const unsigned int degree) const;

    /** The candidates whose normals oppose the slave face's (within the angle).
     */
    std::vector<AffineFaceMap>
    facing_masters(const SlaveFacePlane            &plane,
                   const std::vector<unsigned int> &candidates) const;
    /**
     * The points of the overlap of the slave face (outline @p slave_poly)
     * with master face @p md: clipping, the overlap's rule, every point
     * projected onto the master face. A segment whose projection fails or
     * lies too far is dropped.
     */
    void
    segment_points(const MasterFace          &slave,
                   const SlaveFacePlane      &plane,
                   const std::vector<Point2> &slave_poly,
                   const AffineFaceMap       &md,
                   MortarFaceResult          &result,
                   PointPool                 &pool) const;
    /** The points of the element-based variant: a Gauss rule on the whole slave
     * face. */
    void
    element_points(const MasterFace                 &slave,
                   const SlaveFacePlane             &plane,
                   const std::vector<AffineFaceMap> &masters,
                   MortarFaceResult                 &result,
                   PointPool                        &pool) const;
    /** The face mass, the dual basis of each set of tied components, and the
     * rows. */
    /**
     * make_dual_basis() for the tied nodes @p tied_nodes of a face, leaving
     * out (untying on this face, counted in @p result) the nodes whose dual
     * function on the covered part @p points is ill-conditioned: int |psi_i|
     * above 100 times the node's full-face integral, or N singular.
     */
    void
    stable_dual_basis(const ArrayView<const MortarPoint> &points,
                      const FullMatrix<double>           &mc,
                      const std::vector<double>          &dc,
                      const std::vector<double>          &d_full,
                      std::vector<bool>                  &tied_nodes,
                      FaceDualBasis                      &basis,
                      MortarFaceResult                   &result) const;

    void
    add_rows(const MasterFace                             &slave,
             const ArrayView<const MortarPoint>           &points,
             const std::vector<double>                    &d_full,
             const std::vector<bool>                      &tied,
             MortarFaceResult                             &result,
             std::map<types::global_dof_index, MortarRow> &rows) const;

    const MasterSurface &surface;
    const bool           rigid_correction;
    const unsigned int   edge_subdivisions;
    /** Gauss points of the whole slave face projected, no clipping (the cheap
     * variant). */
    const bool                                               element_based;
    const double                                             cos_angle;
    const std::function<double(double)>                      max_distance;
    mutable std::map<unsigned int, std::unique_ptr<FE_Q<3>>> fe_cache;
    mutable std::map<std::pair<unsigned int, unsigned int>,
                     std::vector<unsigned int>>
      nodes_cache;
  };
} // namespace meshtie

#endif
