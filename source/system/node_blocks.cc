#include <meshtie/system/node_blocks.h>

#include <algorithm>

namespace meshtie
{
  void
  complete_node_blocks(std::vector<types::global_dof_index> &indices)
  {
    const std::size_t n = indices.size();
    for (std::size_t i = 0; i < n; ++i)
      {
        const types::global_dof_index first = indices[i] - indices[i] % 3;
        for (unsigned int c = 0; c < 3; ++c)
          if (first + c != indices[i])
            indices.push_back(first + c);
      }
    std::sort(indices.begin(), indices.end());
    indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  }

  void
  add_condensed_entries_by_node(
    const AffineConstraints<double>            &constraints,
    const std::vector<types::global_dof_index> &indices,
    TrilinosWrappers::SparsityPattern          &sp,
    std::vector<types::global_dof_index>       &work)
  {
    work.clear();
    for (const auto i : indices)
      if (constraints.is_constrained(i))
        {
          for (const auto &e : *constraints.get_constraint_entries(i))
            work.push_back(e.first);
          sp.add(i, i);
        }
      else
        work.push_back(i);
    complete_node_blocks(work);
    for (const auto r : work)
      sp.add_entries(r, work.begin(), work.end(), true);
  }
} // namespace meshtie
