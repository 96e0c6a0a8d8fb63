/**
 * Bonded contact ties surfaces that touch (within the gap tolerance), not
 * volumes that interpenetrate: two bodies whose volumes overlap would be tied
 * at random or not at all. This check samples the cell centres of each body
 * of every pair whose bounding boxes meet and locates them in the other body.
 */
#ifndef meshtie_scene_volume_overlap_h
#define meshtie_scene_volume_overlap_h

#include <meshtie/scene/body.h>

#include <memory>
#include <vector>

namespace meshtie
{
  /**
   * Throw InputError (on every rank) if the cell centres of one body lie
   * inside another body: the message names the bodies, the share of the
   * sampled cells and a point. Collective.
   */
  void
  check_volume_overlaps(const std::vector<std::unique_ptr<Body>> &bodies,
                        const MPI_Comm                            comm);
} // namespace meshtie

#endif
