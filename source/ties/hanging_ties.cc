/**
 * Mortar ties on slave faces with hanging nodes (local refinement that ends
 * on a tied surface): see Ties::give_hanging_rows().
 */
#include <meshtie/ties/ties.h>

#include <set>

namespace meshtie
{
  void
  Ties::give_hanging_rows(
    const std::vector<types::global_dof_index>   &cell_dofs,
    const std::vector<unsigned int>              &fn,
    const unsigned int                            ns,
    std::map<types::global_dof_index, MortarRow> &face_rows) const
  {
    for (unsigned int c = 0; c < 3; ++c)
      {
        // the face's hanging DoFs of component c, and the DoFs their lines name
        std::vector<types::global_dof_index> hanging_dofs;
        std::set<types::global_dof_index>    coarse;
        for (const auto k : fn)
          if (const HangingLine *line = hanging_line(cell_dofs[c * ns + k]))
            {
              hanging_dofs.push_back(cell_dofs[c * ns + k]);
              for (const auto &e : *line)
                coarse.insert(e.first);
            }
        if (hanging_dofs.empty())
          continue;
        // the sinks: the face's other tied DoFs, neither hanging nor on the
        // coarse edge (their equations may refer to the coarse edge's DoFs,
        // whose equations refer to the master only: no cycle)
        std::vector<std::pair<MortarRow *, double>> sinks;
        double                                      sum = 0;
        for (const auto k : fn)
          {
            const auto g  = cell_dofs[c * ns + k];
            const auto it = face_rows.find(g);
            if (it == face_rows.end() || hanging(g) || coarse.count(g) > 0)
              continue;
            sinks.emplace_back(&it->second, it->second.d_full);
            sum += it->second.d_full;
          }
        for (const auto h : hanging_dofs)
          {
            const auto it = face_rows.find(h);
            if (it == face_rows.end())
              continue;
            const MortarRow &row = it->second;
            if (sinks.empty() || !(sum > 0))
              ++mortar_hanging_unshared;
            else
              for (auto &sink : sinks)
                {
                  const double g = sink.second / sum;
                  for (const auto &e : row.entries)
                    sink.first->entries.emplace_back(e.first, g * e.second);
                  // its own share of the slave side: gamma_s D_h u_h
                  sink.first->entries.emplace_back(h, -g * row.d);
                  sink.first->moment += g * row.moment;
                  sink.first->change += g * row.change;
                }
            face_rows.erase(it);
          }
      }
  }
} // namespace meshtie
