#include <deal.II/base/mpi.h>

#include <meshtie/scene/dof_map.h>

namespace meshtie
{
  void
  GlobalDoFMap::initialize(const std::vector<const DoFHandler<3> *> &dhs,
                           const std::vector<IndexSet>              &relevant,
                           const MPI_Comm                            comm)
  {
    const unsigned int n_ranks  = Utilities::MPI::n_mpi_processes(comm);
    my_rank                     = Utilities::MPI::this_mpi_process(comm);
    const unsigned int n_bodies = dhs.size();

    // owned[b][r]: number of DoFs of body b owned by rank r
    std::vector<types::global_dof_index> my_counts(n_bodies),
      my_firsts(n_bodies);
    for (unsigned int b = 0; b < n_bodies; ++b)
      {
        const IndexSet &o = dhs[b]->locally_owned_dofs();
        my_counts[b]      = o.n_elements();
        my_firsts[b]      = o.n_elements() > 0 ? o.nth_index_in_set(0) : 0;
      }
    const auto all_counts = Utilities::MPI::all_gather(comm, my_counts);

    rank_start.assign(n_bodies,
                      std::vector<types::global_dof_index>(n_ranks + 1));
    global_start.assign(n_bodies,
                        std::vector<types::global_dof_index>(n_ranks + 1));
    body_size.resize(n_bodies);
    types::global_dof_index offset = 0;
    for (unsigned int r = 0; r < n_ranks; ++r)
      for (unsigned int b = 0; b < n_bodies; ++b)
        {
          global_start[b][r] = offset;
          offset += all_counts[r][b];
        }
    total = offset;
    for (unsigned int b = 0; b < n_bodies; ++b)
      {
        // DoFHandler numbers owned ranges in rank order
        rank_start[b][0] = 0;
        for (unsigned int r = 0; r < n_ranks; ++r)
          rank_start[b][r + 1] = rank_start[b][r] + all_counts[r][b];
        global_start[b][n_ranks] = total;
        body_size[b]             = rank_start[b][n_ranks];
        AssertThrow(n_ranks == 1 ||
                      dhs[b]->locally_owned_dofs().n_elements() == 0 ||
                      my_firsts[b] == rank_start[b][my_rank],
                    ExcInternalError());
      }

    locally_owned.set_size(total);
    types::global_dof_index mine = 0;
    for (unsigned int b = 0; b < n_bodies; ++b)
      mine += all_counts[my_rank][b];
    locally_owned.add_range(global_start[0][my_rank],
                            global_start[0][my_rank] + mine);
    locally_owned.compress();

    locally_relevant.set_size(total);
    std::vector<types::global_dof_index> indices;
    for (unsigned int b = 0; b < n_bodies; ++b)
      {
        indices.clear();
        for (const auto i : relevant[b])
          indices.push_back(to_global(b, i));
        std::sort(indices.begin(), indices.end());
        locally_relevant.add_indices(indices.begin(), indices.end());
      }
    locally_relevant.add_indices(locally_owned);
    locally_relevant.compress();
  }
} // namespace meshtie
