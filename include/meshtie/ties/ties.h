/**
 * Bonded contact between bodies: automatic detection of node-to-face pairs
 * (the criteria of Kukushkin et al. 2019, section 3.1), closest-point
 * projection (section 3.2), and the constraint lines of every tied slave
 * DoF (section 3.3) that the system puts into its one AffineConstraints
 * object together with the Dirichlet conditions.
 *
 * Slave and master sides are chosen per body pair (the denser side is slave
 * by default); the resulting body graph must be acyclic, so constraints never
 * form cycles. A slave DoF that already carries a Dirichlet condition keeps
 * it (the tie on that DoF is dropped and counted).
 */
#ifndef meshtie_ties_ties_h
#define meshtie_ties_ties_h

#include <meshtie/scene/body.h>
#include <meshtie/scene/dof_map.h>
#include <meshtie/ties/contact_parameters.h>
#include <meshtie/ties/master_surface.h>
#include <meshtie/ties/mortar.h>
#include <meshtie/ties/tie_pairs.h>
#include <meshtie/ties/tie_rule.h>

#include <array>
#include <functional>
#include <limits>
#include <map>

namespace meshtie
{
  /**
   * A slave node owned by this rank that faces a master face (normal
   * criterion) and projects inside it within three times the gap tolerance
   * (a contact node); it is tied if the distance is within the tolerance.
   */
  struct SlaveNode
  {
    unsigned int                           body = 0;
    std::array<types::global_dof_index, 3> dofs;
    Point<3>                               position;
    bool                                   tied = false;
    /** Mortar: it meets its master along an edge or at a point only: not tied,
     * or tied through the faces of other masters (then 'tied' stays true). */
    bool         edge_only = false;
    unsigned int master    = 0;
    unsigned int face      = 0;
    Projection   projection;
    /** (x_s - x_p) . n_master: positive for a gap, negative for an overlap. */
    double signed_gap = 0;
  };

  class Ties
  {
  public:
    Ties(const std::vector<std::unique_ptr<Body>> &bodies,
         const GlobalDoFMap                       &dof_map,
         const ContactParameters                  &parameters,
         const MPI_Comm                            comm);

    /**
     * Detect, project and build the constraint lines. @p is_constrained tells
     * which (locally relevant) DoFs already carry a condition, @p hanging
     * the hanging-node line of a (locally relevant) DoF, nullptr if it does
     * not hang (local refinement that ends on a tied face). A hanging slave
     * DoF keeps its hanging-node line; its dual function goes to the face's
     * other DoFs (give_hanging_rows()).
     * Collective.
     */
    using HangingLine = std::vector<std::pair<types::global_dof_index, double>>;
    void
    build(const std::function<bool(types::global_dof_index)> &is_constrained,
          const std::function<const HangingLine *(types::global_dof_index)>
            &hanging = {});

    /** Whether body @p body is the slave of some pair. */
    bool
    is_slave(const unsigned int body) const;
    /** The index in 'pairs' of the pair slave @p s, master @p m (0 if there is
     * none). */
    unsigned int
    pair_index(const unsigned int s, const unsigned int m) const;
    /** Whether the pair that tied @p node uses mortar ties. */
    bool
    is_mortar(const SlaveNode &node) const;

    /**
     * The pieces the ties join: (slave body, slave piece, master body, master
     * piece) for every pair of pieces with a tied node between them, from all
     * ranks. Collective.
     */
    std::vector<std::array<unsigned int, 4>>
    piece_links() const;

    std::vector<TieLine> lines;
    /** Mortar ties: nodes left free (barely covered), segments dropped, tied
     * nodes left out of a face's ill-conditioned dual basis. */
    unsigned long long mortar_weak_nodes = 0, mortar_dropped_segments = 0,
                       mortar_unstable = 0;
    /** Mortar ties: hanging slave DoFs on a face with no other tied DoF to
     * take their dual function (their part of the multiplier is lost). */
    mutable unsigned long long mortar_hanging_unshared = 0;
    /**
     * Mortar ties on curved or distorted faces (not integrated exactly): how
     * many slave faces, the pieces per master edge, and the largest change of
     * a tie coefficient (sum over the row of |c_ij(n) - c_ij(n/2)|, every
     * face's own equations) when the faces are integrated again with half the
     * pieces: the error falls like n^-4, so the error at n is about this / 15.
     */
    unsigned long long             mortar_curved_faces       = 0;
    unsigned int                   mortar_pieces             = 0;
    double                         mortar_integration_change = 0;
    std::vector<TiePairStatistics> pairs;
    std::vector<SlaveNode>         nodes;
    MasterSurface                  surface;

  private:
    // which pairs are tied, which side is slave (pair_selection.cc)
    void
    select_pairs();
    void
    compute_max_face_diameters();
    /** The pairs to consider (listed or all, less the excluded ones), and
     * whether each was listed. */
    std::vector<std::pair<std::pair<unsigned int, unsigned int>, bool>>
    candidate_pairs() const;
    /** Bodies @p a and @p b (boxes @p box_a, @p box_b, grown by @p g): the
     * denser side as slave unless its faces are wider than the joint. */
    TiePairStatistics
    orient_pair(unsigned int          a,
                unsigned int          b,
                bool                  requested,
                double                g,
                const BoundingBox<3> &box_a,
                const BoundingBox<3> &box_b) const;
    /** 'Slave side = first listed' with a slave too coarse: refused. */
    void
    check_coarser_slaves() const;

    /** A slave body's boundary node on the tied surfaces. */
    struct BoundaryNode
    {
      Point<3>                               position;
      std::array<types::global_dof_index, 3> dofs;
      /** The outward normals of its boundary faces. */
      std::vector<Tensor<1, 3>> normals;
    };
    /** What the search of one slave node's master faces found. */
    struct MasterSearch
    {
      /** Near a master face (a contact node); its projection failed there. */
      bool         near = false, unconverged = false;
      double       nearest   = std::numeric_limits<double>::max();
      unsigned int best_pair = 0;
    };
    /** The master faces near each slave body, indexed. */
    void
    collect_master_faces();
    /** The owned boundary nodes of slave body @p s, by their x DoF. */
    std::map<types::global_dof_index, BoundaryNode>
    slave_boundary_nodes(unsigned int s) const;
    /** The closest master face @p bn faces within the tolerances of the pairs
     * @p pair_ids: @p node tied to it, if any. */
    MasterSearch
    search_master(const BoundaryNode              &bn,
                  const std::vector<unsigned int> &pair_ids,
                  SlaveNode                       &node) const;
    /** Slave node @p bn of body @p s searched, counted and (node-to-face)
     * tied. */
    void
    tie_node(
      unsigned int                                        s,
      const BoundaryNode                                 &bn,
      const std::vector<unsigned int>                    &pair_ids,
      const NodeToFaceRule                               &rule,
      const std::function<bool(types::global_dof_index)> &is_constrained);
    /** The pair statistics over all ranks; a listed pair without ties
     * refused. */
    void
    reduce_pair_statistics();
    /** Mortar equations of the tied DoFs of slave body @p s on the faces this
     * rank owns. */
    void
    build_mortar_rows(
      const unsigned int                                  s,
      const std::vector<unsigned int>                    &pair_ids,
      const std::function<bool(types::global_dof_index)> &is_constrained,
      std::map<types::global_dof_index, MortarRow>       &rows);
    /**
     * Which components of slave face nodes @p fn (cell DoFs @p local of body
     * @p s) get a dual function: the tied nodes' (@p is_tied of a DoF of
     * body @p s), except nodes with every component given (a clamp), which
     * give theirs to their neighbours; a node with some components free (a
     * roller) and a hanging node keep theirs. Component c of node j at
     * c * fn.size() + j.
     */
    std::vector<bool>
    tied_face_components(
      unsigned int                                        s,
      const std::vector<unsigned int>                    &fn,
      const std::vector<types::global_dof_index>         &local,
      const std::function<bool(types::global_dof_index)> &is_tied,
      const std::function<bool(types::global_dof_index)> &is_constrained) const;
    /**
     * Integrate slave face @p sf (face nodes @p fn, @p ns nodes per cell and
     * component, the components @p tied) against the masters of pairs
     * @p pair_ids it meets, into @p rows; with @p half (half the pieces per
     * master edge) on faces not integrated exactly, the integration-error
     * estimate. Adds the pairs' covered areas and the counts of dropped
     * segments and unstable nodes.
     */
    void
    integrate_slave_face(const MasterFace                &sf,
                         const std::vector<unsigned int> &fn,
                         unsigned int                     ns,
                         const std::vector<bool>         &tied,
                         const std::vector<unsigned int> &pair_ids,
                         const MortarIntegrator          &integrator,
                         const MortarIntegrator          *half,
                         std::map<types::global_dof_index, MortarRow> &rows);
    /**
     * Mortar ties on a slave face with hanging nodes (@p face_rows, the
     * face's equations; @p cell_dofs of its cell, face nodes @p fn, @p ns
     * nodes per cell and component). The face is integrated with its own dual
     * basis, the hanging nodes' included, which is biorthogonal to every
     * shape function of the face, so the equations of the face's other DoFs
     * do not refer to the hanging ones. A hanging DoF h has no equation (its
     * hanging-node line holds it); its dual function goes to the face's
     * sinks s (tied, not hanging, not on the coarse edge), psi_s + g_s psi_h
     * with g_s = D_s / sum D (full face): the multipliers still sum to one
     * (the patch test stays exact), and the sinks' equations take the
     * hanging side's term g_s D_h u_h, a chain to the coarse edge's DoFs
     * that the one AffineConstraints resolves. (The dual basis of the face's
     * constrained trace space instead holds coarse functions restricted to a
     * fine face, nearly dependent: coefficients up to 6e4 at p = 8, a
     * stagnating CG.)
     */
    void
    give_hanging_rows(
      const std::vector<types::global_dof_index>   &cell_dofs,
      const std::vector<unsigned int>              &fn,
      const unsigned int                            ns,
      std::map<types::global_dof_index, MortarRow> &face_rows) const;
    /** Sum the rows on their owners and turn them into constraint lines. */
    void
    finish_mortar_lines(
      std::map<types::global_dof_index, MortarRow>       &rows,
      const std::function<bool(types::global_dof_index)> &is_constrained);
    double
    gap_length(const double face_diameter) const;
    /** Whether faces with boundary id @p id of body @p body take part in ties.
     */
    bool
    on_surface(const unsigned int body, const types::boundary_id id) const;

    const std::vector<std::unique_ptr<Body>> &bodies;
    const GlobalDoFMap                       &dof_map;
    const ContactParameters                  &parameters;
    const MPI_Comm                            comm;
    std::vector<double>                       max_face_diameter;
    std::function<const HangingLine *(types::global_dof_index)> hanging_line;
    /** Whether @p g hangs. */
    bool
    hanging(const types::global_dof_index g) const
    {
      return hanging_line(g) != nullptr;
    }
  };
} // namespace meshtie

#endif
