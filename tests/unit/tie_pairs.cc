// The orientation of tie pairs (ties/tie_pairs.h): the slave -> master graph
// of bodies must be acyclic; the most clear-cut pairs keep their preferred
// orientation, a pair that would close a cycle is reversed, and with the
// sides fixed by the user the closing pair is named.

#include <meshtie/ties/tie_pairs.h>

#include "check.h"

using namespace meshtie;

namespace
{
  TiePairStatistics
  pair(const unsigned int slave,
       const unsigned int master,
       const double       slave_density,
       const double       master_density)
  {
    TiePairStatistics p;
    p.slave          = slave;
    p.master         = master;
    p.slave_density  = slave_density;
    p.master_density = master_density;
    return p;
  }
} // namespace

int
main()
{
  // a chain 0 -> 1 -> 2
  const std::vector<TiePairStatistics> chain = {pair(0, 1, 2, 1),
                                                pair(1, 2, 2, 1)};
  unit::check(slave_chain_reaches(chain, 3, 0, 2), "0 reaches 2 through 1");
  unit::check(!slave_chain_reaches(chain, 3, 2, 0), "2 does not reach 0");
  unit::check(slave_chain_reaches(chain, 3, 1, 1), "a body reaches itself");

  // a triangle 0 -> 1 -> 2 -> 0: the least clear-cut pair (2 -> 0, densities
  // 1.1 : 1) is reversed, the others keep their sides
  {
    std::vector<TiePairStatistics> p       = {pair(0, 1, 4, 1),
                                              pair(1, 2, 3, 1),
                                              pair(2, 0, 1.1, 1)};
    unsigned int                   closing = 99;
    const bool                     ok = orient_acyclic(p, 3, false, closing);
    unit::check(ok && p.size() == 3, "a cycle of three pairs is oriented");
    unsigned int reversed = 0;
    for (const auto &q : p)
      reversed += q.reversed;
    bool found = false;
    for (const auto &q : p)
      found = found || (q.reversed && q.slave == 0 && q.master == 2 &&
                        q.slave_density == 1 && q.master_density == 1.1);
    unit::check(
      reversed == 1 && found,
      "only the least clear-cut pair is reversed (0 becomes its slave)");
    bool acyclic = true;
    for (const auto &q : p)
      acyclic = acyclic && !slave_chain_reaches(p, 3, q.master, q.slave);
    unit::check(acyclic, "the oriented graph is acyclic");
  }
  // the same triangle with the sides as listed: refused, naming the third pair
  {
    std::vector<TiePairStatistics> p       = {pair(0, 1, 4, 1),
                                              pair(1, 2, 3, 1),
                                              pair(2, 0, 1.1, 1)};
    unsigned int                   closing = 99;
    unit::check(
      !orient_acyclic(p, 3, true, closing) && closing == 2,
      "with 'Slave side = first listed' the pair that closes the cycle is named");
  }
  // no cycle: nothing reversed
  {
    std::vector<TiePairStatistics> p       = {pair(0, 1, 1, 2),
                                              pair(0, 2, 1, 1),
                                              pair(1, 2, 5, 1)};
    unsigned int                   closing = 99;
    bool                           ok = orient_acyclic(p, 3, false, closing);
    for (const auto &q : p)
      ok = ok && !q.reversed;
    unit::check(ok, "an acyclic set of pairs is left as it is");
  }
  return unit::finish();
}
