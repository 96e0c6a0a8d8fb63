#include <meshtie/ties/tie_pairs.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace meshtie
{
  bool
  slave_chain_reaches(const std::vector<TiePairStatistics> &graph,
                      const unsigned int                    n_bodies,
                      const unsigned int                    from,
                      const unsigned int                    to)
  {
    std::vector<bool>         seen(n_bodies, false);
    std::vector<unsigned int> stack{from};
    while (!stack.empty())
      {
        const unsigned int v = stack.back();
        stack.pop_back();
        if (v == to)
          return true;
        if (seen[v])
          continue;
        seen[v] = true;
        for (const auto &e : graph)
          if (e.slave == v)
            stack.push_back(e.master);
      }
    return false;
  }

  bool
  orient_acyclic(std::vector<TiePairStatistics> &pairs,
                 const unsigned int              n_bodies,
                 const bool                      as_listed,
                 unsigned int                   &closing)
  {
    std::vector<unsigned int> order(pairs.size());
    std::iota(order.begin(), order.end(), 0u);
    auto confidence = [&](const TiePairStatistics &p) {
      // a side chosen by coverage goes first: the other way ties too few
      // nodes; to 1e-9 (the densities are sums over the ranks: pairs of the
      // same confidence, such as mirror images, keep their order on any
      // number of ranks)
      return p.by_coverage ?
               1e300 :
               std::round(
                 1e9 * std::abs(std::log(std::max(p.slave_density, 1e-300) /
                                         std::max(p.master_density, 1e-300))));
    };
    if (!as_listed)
      std::stable_sort(order.begin(),
                       order.end(),
                       [&](unsigned int a, unsigned int b) {
                         return confidence(pairs[a]) > confidence(pairs[b]);
                       });
    std::vector<TiePairStatistics> oriented;
    for (const unsigned int i : order)
      {
        TiePairStatistics p = pairs[i];
        if (slave_chain_reaches(oriented, n_bodies, p.master, p.slave))
          {
            if (as_listed)
              {
                closing = i;
                return false;
              }
            std::swap(p.slave, p.master);
            std::swap(p.slave_density, p.master_density);
            std::swap(p.slave_area_on_master, p.master_area_on_slave);
            p.reversed = true;
          }
        oriented.push_back(p);
      }
    pairs = oriented;
    return true;
  }
} // namespace meshtie
