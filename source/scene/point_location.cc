/**
 * Finding the cell that holds a point (see point_location.h).
 */
#include <deal.II/base/bounding_box.h>

#include <deal.II/fe/mapping.h>

#include <meshtie/scene/body.h>
#include <meshtie/scene/point_location.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace meshtie
{
  PointLocation
  locate_point(const std::vector<std::unique_ptr<Body>> &bodies,
               const Point<3>                           &p,
               const MPI_Comm                            comm)
  {
    using Key                   = std::array<unsigned int, 6>;
    constexpr unsigned int none = std::numeric_limits<unsigned int>::max();
    PointLocation          out;
    // the best cell this rank holds: (inside ? 0 : 1, body, CellId)
    Key key;
    key.fill(none);
    DoFHandler<3>::active_cell_iterator best_cell;
    Point<3>                            best_unit;
    double                              best_distance = 0;
    // the nearest body, when no cell holds the point
    double       nearest      = std::numeric_limits<double>::max();
    unsigned int nearest_body = 0;
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const Body &body = *bodies[b];
        // the distance to the body's box (its vertices': a curved surface
        // bulges beyond them, so the cells decide)
        double box_distance = 0;
        for (unsigned int d = 0; d < 3; ++d)
          {
            const double lo = body.bounding_box.lower_bound(d),
                         hi = body.bounding_box.upper_bound(d);
            const double e  = std::max({lo - p[d], p[d] - hi, 0.});
            box_distance += e * e;
          }
        box_distance = std::sqrt(box_distance);
        if (box_distance < nearest)
          {
            nearest      = box_distance;
            nearest_body = b;
          }
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              // (a curved cell's faces bulge beyond its vertices' box by
              // less than a quarter of its diameter)
              BoundingBox<3> bb = cell->bounding_box();
              bb.extend(0.25 * cell->diameter());
              if (!bb.point_inside(p))
                continue;
              Point<3> unit;
              try
                {
                  unit = body.mapping().transform_real_to_unit_cell(cell, p);
                }
              catch (const Mapping<3>::ExcTransformationFailed &)
                {
                  continue;
                }
              const Point<3> on = GeometryInfo<3>::project_to_unit_cell(unit);
              const double   distance =
                GeometryInfo<3>::is_inside_unit_cell(unit, 1e-10) ?
                    0. :
                    p.distance(
                    body.mapping().transform_unit_to_real_cell(cell, on));
              if (distance < nearest)
                {
                  nearest      = distance;
                  nearest_body = b;
                }
              if (distance > point_tolerance * cell->diameter())
                continue;
              const auto id = cell->id().to_binary<3>();
              const Key  k  = {
                  {distance > 0 ? 1u : 0u, b, id[0], id[1], id[2], id[3]}};
              if (k < key)
                {
                  key           = k;
                  best_cell     = cell;
                  best_unit     = on;
                  best_distance = distance;
                }
            }
      }
    const auto all_keys = Utilities::MPI::all_gather(comm, key);
    const Key  winner   = *std::min_element(all_keys.begin(), all_keys.end());
    out.found           = winner[0] != none;
    if (!out.found)
      {
        // the nearest body over the ranks
        const auto all =
          Utilities::MPI::all_gather(comm,
                                     std::make_pair(nearest, nearest_body));
        const auto it    = std::min_element(all.begin(), all.end());
        out.distance     = it->first;
        out.nearest_body = it->second;
        return out;
      }
    out.body = winner[1];
    if (key == winner)
      {
        out.mine     = true;
        out.cell     = best_cell;
        out.unit     = best_unit;
        out.distance = best_distance;
      }
    return out;
  }
} // namespace meshtie
