/**
 * The pairs of bodies that are tied, and the orientation of each (which body
 * is the slave): the slave -> master graph of bodies must be acyclic, so that
 * chains of constraints always end (the constraint system is then in echelon
 * form body by body). Pure functions of the pairs, apart from the search
 * (ties.h) that finds and counts them.
 */
#ifndef meshtie_ties_tie_pairs_h
#define meshtie_ties_tie_pairs_h

#include <vector>

namespace meshtie
{
  /** What the search found for one pair of bodies (all ranks). */
  struct TiePairStatistics
  {
    unsigned int slave = 0, master = 0;
    bool         requested = false;
    /** Tied by dual mortar (else node-to-face): 'Tie method' or 'Pair tie
     * methods'. */
    bool mortar = false;
    /** The denser side was made master to keep the body graph acyclic. */
    bool reversed = false;
    /** Face DoFs per length on the contact region (p / mean face diameter). */
    double slave_density = 0, master_density = 0;
    /**
     * Area of each side's tie-surface faces that lie wholly (centre and
     * corners) on the other side's surface (within three gap tolerances,
     * facing it). The slave is the
     * denser side unless its faces are wider than the joint: then less than a
     * quarter as much of its face area lies on the other side as of the other's
     * on it (a wide plate's cells under a narrow rib), and the other side is
     * the slave
     * (`by_coverage`): a slave whose faces straddle the joint's rim ties only
     * the few nodes inside it.
     */
    double             slave_area_on_master = 0, master_area_on_slave = 0;
    bool               by_coverage   = false;
    unsigned long long contact_nodes = 0, tied = 0, untied = 0;
    /** Mortar: contact nodes that meet the master along an edge or at a point
     * only (no face around them overlaps it): nothing to tie, so not tied. */
    unsigned long long edge_only = 0;
    /** Untied contact nodes whose projection on a nearby master face did not
     * converge. */
    unsigned long long unconverged         = 0;
    unsigned long long dropped_constrained = 0;
    /** Slave DoFs that are hanging nodes (local refinement on the tied face):
     * their value is the interpolation of the coarse face's DoFs, tied
     * themselves. */
    unsigned long long dropped_hanging = 0;
    /** Largest gap (slave outside master) and overlap among tied nodes. */
    double max_gap = 0, max_overlap = 0;
    /** Largest distance of an untied contact node to its nearest master face.
     */
    double max_untied_distance = 0;
    /** Mortar ties: slave area covered by this master, and the slave faces that
     * touch it. */
    double             mortar_area  = 0;
    unsigned long long mortar_faces = 0;
  };

  /** Whether the slave -> master edges of @p graph lead from body @p from to
   * body @p to. */
  bool
  slave_chain_reaches(const std::vector<TiePairStatistics> &graph,
                      const unsigned int                    n_bodies,
                      const unsigned int                    from,
                      const unsigned int                    to);

  /**
   * Orient @p pairs (slave and master as preferred) so that the slave ->
   * master graph of the @p n_bodies bodies is acyclic: the most clear-cut
   * pairs first (largest ratio of face densities; in the given order if
   * @p as_listed), and a pair whose preferred orientation would close a
   * cycle is reversed (`reversed = true`). With @p as_listed no pair may be
   * reversed: the index (into @p pairs) of the first that would be is
   * returned in @p closing, and the function returns false.
   */
  bool
  orient_acyclic(std::vector<TiePairStatistics> &pairs,
                 const unsigned int              n_bodies,
                 const bool                      as_listed,
                 unsigned int                   &closing);
} // namespace meshtie

#endif
