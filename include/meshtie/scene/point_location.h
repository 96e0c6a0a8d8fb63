/**
 * Finding the cell of the assembly that holds a point (scene coordinates), on
 * the curved geometry of the bodies' mappings, the same on any number of
 * ranks: probes and point forces.
 */
#ifndef meshtie_scene_point_location_h
#define meshtie_scene_point_location_h

#include <deal.II/base/mpi.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <deal.II/dofs/dof_handler.h>

#include <memory>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  class Body;

  /** Points this close to a cell (relative to its diameter) are taken on it. */
  constexpr double point_tolerance = 1e-3;

  /** A force at a point ('Point forces' of subsection Loads). */
  struct PointForce
  {
    Point<3>     point;
    Tensor<1, 3> force;
  };

  /** Where a point is. */
  struct PointLocation
  {
    /** A cell holds the point (inside, or within point_tolerance of its size).
     */
    bool found = false;
    /** The body of that cell. */
    unsigned int body = 0;
    /** This rank owns the cell: cell and unit are set. */
    bool                                mine = false;
    DoFHandler<3>::active_cell_iterator cell;
    /** The point in the cell's reference coordinates (projected onto it). */
    Point<3> unit;
    /**
     * Found: the distance from the point to the cell (0 inside; on the
     * owning rank only). Not found: the distance to the nearest body.
     */
    double distance = 0;
    /** Not found: the nearest body. */
    unsigned int nearest_body = 0;
  };

  /**
   * The cell that holds @p p: of the first body (in the order of 'Bodies')
   * whose cells hold it, inside or within point_tolerance of a cell's size,
   * the cell with the lowest CellId (cells meet at faces, and the answer
   * must not depend on the ranks). Collective.
   */
  PointLocation
  locate_point(const std::vector<std::unique_ptr<Body>> &bodies,
               const Point<3>                           &p,
               const MPI_Comm                            comm);
} // namespace meshtie

#endif
