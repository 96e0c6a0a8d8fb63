/**
 * The $Elements section of a gmsh file checked and lowered to first order
 * (see gmsh_checked_file.h): format 2.2 with its copies of an element per
 * physical group, format 4.1 by blocks.
 */
#include <meshtie/base/exceptions.h>

#include <algorithm>
#include <map>

#include "gmsh_checked_file.h"

namespace meshtie
{
  namespace gmsh_check
  {
    namespace
    {
      /** The first @p n_first numbers of the line @p l, as written. */
      std::string
      keep(const std::string &l, const std::size_t n_first)
      {
        std::istringstream s(l);
        std::string        w, r;
        for (std::size_t k = 0; k < n_first && (s >> w); ++k)
          r += (k ? " " : "") + w;
        return r;
      }
    } // namespace

    bool
    lowering(const int type, Lowering &l)
    {
      switch (type)
        {
            // clang-format off
          case 1:  l = {1, 2, 2};   return true; // line2
          case 8:  l = {1, 2, 3};   return true; // line3
          case 2:  l = {2, 3, 3};   return true; // tri3
          case 9:  l = {2, 3, 6};   return true; // tri6
          case 3:  l = {3, 4, 4};   return true; // quad4
          case 10: l = {3, 4, 9};   return true; // quad9
          case 16: l = {3, 4, 8};   return true; // quad8
          case 4:  l = {4, 4, 4};   return true; // tet4
          case 11: l = {4, 4, 10};  return true; // tet10
          case 5:  l = {5, 8, 8};   return true; // hex8
          case 12: l = {5, 8, 27};  return true; // hex27
          case 17: l = {5, 8, 20};  return true; // hex20
          case 6:  l = {6, 6, 6};   return true; // prism6
          case 13: l = {6, 6, 18};  return true; // prism18
          case 18: l = {6, 6, 15};  return true; // prism15
          case 7:  l = {7, 5, 5};   return true; // pyramid5
          case 14: l = {7, 5, 14};  return true; // pyramid14
          case 19: l = {7, 5, 13};  return true; // pyramid13
          case 15: l = {15, 1, 1};  return true; // point
          default: return false;
            // clang-format on
        }
    }

    Lowering
    Checker::lower(const int type) const
    {
      Lowering l;
      if (!lowering(type, l))
        fail("gmsh element type " + std::to_string(type) +
             " (third or higher order, or not a standard element) is not "
             "supported; mesh with 'Mesh.ElementOrder = 1' or '= 2'.");
      return l;
    }

    void
    Checker::known(const std::vector<double> &v,
                   const std::size_t          first,
                   const unsigned int         n,
                   const std::string         &l) const
    {
      for (unsigned int k = 0; k < n; ++k)
        if (nodes.find(static_cast<long>(v[first + k])) == nodes.end())
          fail("element line '" + l + "' refers to node " +
               std::to_string(static_cast<long>(v[first + k])) +
               ", which is not in $Nodes (line " + std::to_string(i) + ").");
    }

    void
    Checker::record(const int                  type,
                    const std::vector<double> &v,
                    const std::size_t          first)
    {
      if (type != 12 && type != 17)
        return;
      const unsigned int n = type == 12 ? 27 : 20;
      std::vector<long>  t(n);
      for (unsigned int k = 0; k < n; ++k)
        t[k] = static_cast<long>(v.at(first + k));
      hex_node_tags.push_back(t);
      hex_types.push_back(type);
    }

    void
    Checker::read_elements(const std::string &line)
    {
      out << line << '\n';
      const std::string h = next();
      out << h << '\n';
      const auto hv = numbers(h);
      if (version < 4)
        read_elements_22(h, hv);
      else
        read_element_blocks(h, hv);
    }

    /** Format 2.2 writes an element once per physical group it is in: the
     * copies (same type, same nodes) are one element, read with the group
     * the run uses. */
    void
    Checker::read_elements_22(const std::string         &h,
                              const std::vector<double> &hv)
    {
      if (hv.empty())
        fail("the $Elements section has no element count.");
      const long n = count(hv[0], "element count of $Elements", lines_left());
      // format 2.2 writes an element once per physical group it is
      // in: the copies (same type, same nodes) are one element, read
      // with the group the run uses
      struct Element
      {
        std::vector<double> v;
        std::size_t         first_node;
        int                 type, physical;
        std::string         lowered;
        std::size_t         line;
      };
      std::vector<Element> elements;
      std::map<std::pair<int, std::vector<long>>, std::vector<std::size_t>>
        copies;
      for (long k = 0; k < n; ++k)
        {
          const std::string &l = next();
          const auto         v = numbers(l);
          if (v.size() < 3)
            fail("element line '" + l + "' is not 'tag type n-tags ...'.");
          whole(v, 0, 2, l, "element tag and type");
          const int      type   = static_cast<int>(v[1]);
          const Lowering low    = lower(type);
          const auto     n_tags = static_cast<std::size_t>(
            count(v[2], "tag count of element line '" + l + "'", v.size()));
          if (v.size() < 3 + n_tags + low.nodes)
            fail("element line '" + l + "' has fewer nodes than its type.");
          whole(v, 3, 3 + n_tags + low.nodes, l, "tags and nodes");
          known(v, 3 + n_tags, low.nodes, l);
          std::string r = keep(l, 3 + n_tags + low.corners);
          // the type is the second number
          std::istringstream s(r);
          std::string        tag, t, rest;
          s >> tag >> t;
          std::getline(s, rest);
          Element e;
          e.v          = v;
          e.first_node = 3 + n_tags;
          e.type       = type;
          e.physical   = n_tags > 0 ? static_cast<int>(v[3]) : 0;
          e.lowered    = tag + ' ' + std::to_string(low.type) + rest;
          e.line       = i;
          std::vector<long> key;
          for (int j = 0; j < low.nodes; ++j)
            key.push_back(static_cast<long>(v[3 + n_tags + j]));
          std::sort(key.begin(), key.end());
          copies[{type, key}].push_back(elements.size());
          elements.push_back(std::move(e));
        }
      // the copies of an element: one choice, each copy a piece
      // kept when its group is the one chosen (one of them is)
      std::vector<int> choice_of(elements.size(), -1);
      std::size_t      n_kept = elements.size();
      for (const auto &c : copies)
        if (c.second.size() > 1)
          {
            const Lowering   low = lower(c.first.first);
            const int        dim = low.type == 15 ? 0 :
                                   low.type == 1  ? 1 :
                                   low.type <= 3  ? 2 :
                                                    3;
            std::vector<int> tags;
            for (const auto e : c.second)
              {
                tags.push_back(elements[e].physical);
                choice_of[e] = static_cast<int>(checked->choices.size());
              }
            const Element &first = elements[c.second[0]];
            checked->choices.push_back(
              {dim,
               "element " + std::to_string(static_cast<long>(first.v[0])) +
                 " (line " + std::to_string(first.line) +
                 ", written once per physical group it is in)",
               tags});
            n_kept -= c.second.size() - 1;
          }
      // the count line was written as read: it is the first line of
      // the section, rewritten here with the copies left out
      std::string text = out.str();
      text.erase(text.size() - h.size() - 1);
      out.str("");
      out.clear();
      out << text << n_kept << '\n';
      for (std::size_t k = 0; k < elements.size(); ++k)
        {
          const Element &e = elements[k];
          if (choice_of[k] < 0)
            {
              record(e.type, e.v, e.first_node);
              out << e.lowered << '\n';
              continue;
            }
          flush();
          CheckedGmshFile::Piece p;
          p.kind      = CheckedGmshFile::Piece::Kind::copy;
          p.choice    = choice_of[k];
          p.physical  = e.physical;
          p.text      = e.lowered + '\n';
          p.hex_begin = hexes_flushed;
          record(e.type, e.v, e.first_node);
          p.hex_end = hexes_flushed = hex_node_tags.size();
          checked->pieces.push_back(std::move(p));
        }
    }

    void
    Checker::read_element_blocks(const std::string         &h,
                                 const std::vector<double> &hv)
    {
      if (hv.size() < 4)
        fail("the $Elements header '" + h +
             "' is not 'blocks elements min max'.");
      const long n_blocks =
        count(hv[0], "block count of $Elements", lines_left());
      const long n_total =
        count(hv[1], "element count of $Elements", lines_left());
      long n_read = 0;
      for (long b = 0; b < n_blocks; ++b)
        {
          const std::string &bh = next();
          const auto         bv = numbers(bh);
          if (bv.size() < 4)
            fail("element block header '" + bh + "' is not 'dim tag type n'.");
          whole(bv, 0, 3, bh, "dimension, entity tag and type");
          const int      type = static_cast<int>(bv[2]);
          const Lowering low  = lower(type);
          const long     n_elements =
            count(bv[3], "element count of block '" + bh + "'", lines_left());
          n_read += n_elements;
          if (n_read > n_total)
            fail(
              "its element blocks hold more elements than the $Elements header '" +
              h + "' says (" + std::to_string(n_total) + ").");
          out << static_cast<long>(bv[0]) << ' ' << static_cast<long>(bv[1])
              << ' ' << low.type << ' ' << n_elements << '\n';
          for (long k = 0; k < n_elements; ++k)
            {
              const std::string &l = next();
              const auto         v = numbers(l);
              if (v.size() < 1 + static_cast<std::size_t>(low.nodes))
                fail("element line '" + l + "' has fewer nodes than its type.");
              whole(v, 0, 1 + low.nodes, l, "element tag and nodes");
              known(v, 1, low.nodes, l);
              record(type, v, 1);
              out << keep(l, 1 + low.corners) << '\n';
            }
        }
      if (n_read != n_total)
        fail("its element blocks hold " + std::to_string(n_read) +
             " elements, but the $Elements header '" + h + "' says " +
             std::to_string(n_total) + ".");
    }
  } // namespace gmsh_check
} // namespace meshtie
