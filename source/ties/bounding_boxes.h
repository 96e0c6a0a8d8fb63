/**
 * Bounding-box helpers of the tie search (private to ties/).
 */
#ifndef meshtie_ties_bounding_boxes_h
#define meshtie_ties_bounding_boxes_h

#include <deal.II/base/bounding_box.h>

namespace meshtie
{
  /** @p box grown by @p amount on every side. */
  inline dealii::BoundingBox<3>
  inflated(const dealii::BoundingBox<3> &box, const double amount)
  {
    dealii::BoundingBox<3> b = box;
    b.extend(amount);
    return b;
  }
} // namespace meshtie

#endif
