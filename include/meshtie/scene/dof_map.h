/**
 * One global DoF index space over all bodies. Every body's DoFHandler
 * numbers its own DoFs [0, n_b); each rank owns one contiguous range of
 * each body. The global numbering puts, rank after rank, the owned ranges
 * of body 0, body 1, ... one after another, so that each rank owns one
 * contiguous block of the global space (simple Trilinos maps) and the three
 * components of a node stay consecutive (ML's "PDE equations = 3").
 */
#ifndef meshtie_scene_dof_map_h
#define meshtie_scene_dof_map_h

#include <deal.II/base/index_set.h>

#include <deal.II/dofs/dof_handler.h>

#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** Per locally owned DoF of one body: the support point and the displacement
   * component. */
  struct NodalData
  {
    std::vector<Point<3>>      points;
    std::vector<unsigned char> components;
  };

  class GlobalDoFMap
  {
  public:
    /** Build the map; collective over @p comm. */
    void
    initialize(const std::vector<const DoFHandler<3> *> &dof_handlers,
               const std::vector<IndexSet>              &locally_relevant_dofs,
               const MPI_Comm                            comm);

    /** Global index of DoF @p local of body @p body. */
    types::global_dof_index
    to_global(const unsigned int            body,
              const types::global_dof_index local) const
    {
      const auto &starts = rank_start[body];
      const auto  r = std::upper_bound(starts.begin(), starts.end(), local) -
                     starts.begin() - 1;
      return global_start[body][r] + (local - starts[r]);
    }

    /** Replace body-local indices by global ones, in place. */
    void
    to_global(const unsigned int                    body,
              std::vector<types::global_dof_index> &indices) const
    {
      for (auto &i : indices)
        i = to_global(body, i);
    }

    /** Body-local index of a DoF this rank owns in body @p body. */
    types::global_dof_index
    owned_to_local(const unsigned int            body,
                   const types::global_dof_index global) const
    {
      return global - global_start[body][my_rank] + rank_start[body][my_rank];
    }

    /** Global indices of the DoFs of body @p b owned here: [first, first + n).
     */
    types::global_dof_index
    first_owned(const unsigned int body) const
    {
      return global_start[body][my_rank];
    }

    /** The rank that owns global index @p g. */
    unsigned int
    owner(const types::global_dof_index g) const
    {
      const auto &s = global_start[0];
      return std::upper_bound(s.begin(), s.end(), g) - s.begin() - 1;
    }

    types::global_dof_index
    n_dofs() const
    {
      return total;
    }
    types::global_dof_index
    n_dofs(const unsigned int body) const
    {
      return body_size[body];
    }

    /** DoFs owned by this rank (one contiguous range). */
    IndexSet locally_owned;
    /** Union over bodies of the locally relevant DoFs, in global numbering. */
    IndexSet locally_relevant;

  private:
    unsigned int                                      my_rank = 0;
    types::global_dof_index                           total   = 0;
    std::vector<types::global_dof_index>              body_size;
    std::vector<std::vector<types::global_dof_index>> rank_start;
    std::vector<std::vector<types::global_dof_index>> global_start;
  };
} // namespace meshtie

#endif
