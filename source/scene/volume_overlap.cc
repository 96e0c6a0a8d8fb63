#include <deal.II/base/mpi.h>

#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/grid_tools_cache.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/volume_overlap.h>

#include <limits>
#include <sstream>

namespace meshtie
{
  void
  check_volume_overlaps(const std::vector<std::unique_ptr<Body>> &bodies,
                        const MPI_Comm                            comm)
  {
    // at most this many sample points per body and pair (over all ranks)
    const unsigned int max_samples = 500;
    const unsigned int n_ranks     = Utilities::MPI::n_mpi_processes(comm);
    std::vector<std::unique_ptr<GridTools::Cache<3>>> caches(bodies.size());
    for (unsigned int a = 0; a < bodies.size(); ++a)
      for (unsigned int b = 0; b < bodies.size(); ++b)
        {
          if (a == b ||
              bodies[a]->bounding_box.get_neighbor_type(
                bodies[b]->bounding_box) == NeighborType::not_neighbors)
            continue;
          const Body &A = *bodies[a];
          const Body &B = *bodies[b];
          // the centres of A's cells inside B's box, a stride of them
          std::vector<Point<3>> mine;
          unsigned long long    n_in_box = 0;
          for (const auto &cell : A.triangulation->active_cell_iterators())
            if (cell->is_locally_owned() &&
                B.bounding_box.point_inside(cell->center()))
              ++n_in_box;
          const unsigned long long total = Utilities::MPI::sum(n_in_box, comm);
          if (total == 0)
            continue;
          const unsigned long long stride =
            std::max<unsigned long long>(1, total / max_samples);
          unsigned long long k = 0;
          for (const auto &cell : A.triangulation->active_cell_iterators())
            if (cell->is_locally_owned() &&
                B.bounding_box.point_inside(cell->center()))
              if (k++ % stride == 0)
                mine.push_back(cell->center());
          std::vector<Point<3>> samples;
          for (const auto &list : Utilities::MPI::all_gather(comm, mine))
            samples.insert(samples.end(), list.begin(), list.end());

          // locate them in B's cells owned here (every point is owned by at
          // most one rank)
          if (!caches[b])
            caches[b] = std::make_unique<GridTools::Cache<3>>(*B.triangulation,
                                                              B.mapping());
          unsigned long long inside = 0;
          Point<3>           first;
          bool               have_first = false;
          for (const auto &x : samples)
            {
              std::pair<Triangulation<3>::active_cell_iterator, Point<3>> found;
              try
                {
                  found =
                    GridTools::find_active_cell_around_point(*caches[b], x);
                }
              catch (...)
                {
                  continue;
                }
              if (found.first.state() != IteratorState::valid ||
                  !found.first->is_locally_owned())
                continue;
              ++inside;
              if (!have_first)
                {
                  first      = x;
                  have_first = true;
                }
            }
          inside = Utilities::MPI::sum(inside, comm);
          if (inside == 0)
            continue;
          // the first point of the lowest rank that found one
          const unsigned int rank = Utilities::MPI::this_mpi_process(comm);
          const unsigned int owner =
            Utilities::MPI::min(have_first ? rank : n_ranks, comm);
          first = Utilities::MPI::broadcast(comm, first, owner);
          // how deep, at most: the thinnest side of the common part of the
          // boxes
          double depth = std::numeric_limits<double>::max();
          for (unsigned int d = 0; d < 3; ++d)
            depth = std::min(
              depth,
              std::min(A.bounding_box.get_boundary_points().second[d],
                       B.bounding_box.get_boundary_points().second[d]) -
                std::max(A.bounding_box.get_boundary_points().first[d],
                         B.bounding_box.get_boundary_points().first[d]));
          std::ostringstream o;
          o << "bodies '" << A.parameters.name << "' and '" << B.parameters.name
            << "' overlap in volume, up to " << num(depth, 3)
            << " deep (the thinnest side of the common part of their bounding boxes): "
            << inside << " of " << samples.size()
            << " sampled cell centres of '" << A.parameters.name
            << "' (those inside the box of '" << B.parameters.name
            << "') lie inside '" << B.parameters.name << "', for example "
            << vec(first)
            << ". Bonded contact ties surfaces that touch (within the gap tolerance of "
               "subsection Contact), not volumes that interpenetrate. Check the meshes "
               "and the 'Transform' of these bodies (units, shifts, rotations).";
          throw InputError(o.str());
        }
  }
} // namespace meshtie
