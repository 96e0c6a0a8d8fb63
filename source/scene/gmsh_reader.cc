/**
 * The gmsh reader: validates an ASCII file (formats 2.2 and 4.1) line by line
 * and writes the first-order text deal.II's GridIn reads (see gmsh_reader.h).
 */
#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/gmsh_convert.h>
#include <meshtie/scene/gmsh_reader.h>

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

namespace meshtie
{
  namespace
  {
    /** What a gmsh element type becomes at first order. */
    struct Lowering
    {
      int type;    // the first-order type
      int corners; // nodes kept
      int nodes;   // nodes of the element
    };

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

  } // namespace

  struct CheckedGmshFile
  {
    std::string file_name;
    /** How the file came to be ASCII 4.1, for the messages ("" when it was). */
    std::string converted;
    /** $PhysicalNames: (dim, tag) -> name. */
    std::map<std::pair<int, int>, std::string> physical_names;
    /**
     * An entity in several physical groups (format 4.1: an $Entities line;
     * 2.2: an element written once per group): its dimension, what it is for
     * the messages, its groups.
     */
    struct Choice
    {
      int              dim;
      std::string      entity;
      std::vector<int> tags;
    };
    std::vector<Choice> choices;
    /** The first-order text in pieces: fixed text, or text a choice decides. */
    struct Piece
    {
      enum class Kind
      {
        fixed,       // text, as it is
        entity_line, // text, "1 <chosen tag>", suffix
        copy         // text (one element line) if physical is the chosen tag
      };
      Kind        kind = Kind::fixed;
      std::string text, suffix;
      int         choice = -1, physical = -1;
      /** The second-order hexahedra that come with this piece's text. */
      std::size_t hex_begin = 0, hex_end = 0;
    };
    std::vector<Piece>                 pieces;
    std::vector<std::vector<Point<3>>> hexes;
    std::vector<int>                   hex_types;
  };

  std::shared_ptr<const CheckedGmshFile>
  check_gmsh_file(const std::string &file_name, const std::string &what)
  {
    std::ifstream in(file_name, std::ios::binary);
    MESHTIE_REQUIRE(in.good(),
                    what + ": cannot open the gmsh file '" + file_name + "'.");
    {
      // gzip (gmsh writes .msh.gz when asked): its magic bytes 1f 8b
      char magic[2] = {0, 0};
      in.read(magic, 2);
      MESHTIE_REQUIRE(
        !(in.gcount() == 2 && static_cast<unsigned char>(magic[0]) == 0x1f &&
          static_cast<unsigned char>(magic[1]) == 0x8b),
        what + ": cannot read the gmsh file '" + file_name +
          "' ('File name' in subsection Mesh): it is gzip-compressed; "
          "uncompress it first ('gunzip -k " +
          file_name + "').");
      in.clear();
      in.seekg(0);
    }
    std::vector<std::string> lines;
    const auto               split = [&lines](std::istream &text) {
      lines.clear();
      for (std::string line; std::getline(text, line);)
        {
          if (!line.empty() && line.back() == '\r')
            line.pop_back();
          lines.push_back(line);
        }
    };
    split(in);
    // a binary file or another format version that gmsh writes (2.0, 2.1,
    // 3.0, 4.0; 2.2 and 4.1 are read here): converted by the gmsh library
    // into ASCII 4.1, then read and checked as any other
    std::string converted;
    if (lines.size() >= 2 && lines[0] == "$MeshFormat")
      {
        std::istringstream format(lines[1]);
        double             version = 0, file_type = 0;
        const auto         written_by_gmsh = [](const double v) {
          for (const double w : {2.0, 2.1, 2.2, 3.0, 4.0, 4.1})
            if (v == w)
              return true;
          return false;
        };
        if (format >> version >> file_type && written_by_gmsh(version) &&
            (file_type == 1 || (version != 2.2 && version != 4.1)))
          {
            const std::string original =
              file_type == 1 ?
                std::string("a binary file") :
                "format " + lines[1].substr(0, lines[1].find(' '));
            std::istringstream text(gmsh_ascii_text(file_name, what));
            split(text);
            converted =
              " (" + original +
              ", read through the gmsh library's ASCII 4.1 conversion: line "
              "numbers are that conversion's)";
          }
      }

    const auto checked = std::make_shared<CheckedGmshFile>();
    checked->file_name = file_name;
    checked->converted = converted;
    std::ostringstream                 out;
    std::unordered_map<long, Point<3>> nodes;
    std::vector<std::vector<long>>     hex_node_tags;
    std::vector<int>                   hex_types;
    double                             version = 0;
    const auto                         fail    = [&](const std::string &why) {
      throw InputError(what + ": cannot read the gmsh file '" + file_name +
                       "'" + converted +
                       " ('File name' in subsection Mesh): " + why);
    };
    // the numbers of a line, every word of it a whole finite number (a word
    // that is not, '1e999', '0.5x', 'nan', is a broken file: deal.II's own
    // reader would stop there and read garbage after it)
    std::size_t i       = 0;
    const auto  numbers = [&](const std::string &line) {
      std::istringstream  s(line);
      std::vector<double> v;
      for (std::string word; s >> word;)
        {
          char        *end = nullptr;
          const double x   = std::strtod(word.c_str(), &end);
          if (end != word.c_str() + word.size() || !std::isfinite(x))
            throw InputError(what + ": cannot read the gmsh file '" +
                             file_name + "'" + converted +
                             " ('File name' in subsection Mesh): line " +
                             std::to_string(i) + " '" + line + "' has '" +
                             word + "' where a finite number belongs.");
          v.push_back(x);
        }
      return v;
    };

    // a node, once: a tag defined twice is a broken file (which position?)
    const auto add_node = [&](const double tag, const Point<3> &x) {
      if (!nodes.emplace(static_cast<long>(tag), x).second)
        fail("node " + std::to_string(static_cast<long>(tag)) +
             " is defined twice in $Nodes; each node tag must be given once.");
    };
    // a count of the file (nodes, elements, blocks, tags): a whole number
    // that the lines left can hold (a negative or huge count is a broken
    // file, not a request for memory)
    const auto count = [&](const double       x,
                           const std::string &name,
                           const std::size_t  at_most) {
      if (!(x >= 0 && x == std::floor(x) && x <= static_cast<double>(at_most)))
        {
          std::ostringstream o;
          o << "the " << name << " is " << x << " (line " << i << "), ";
          if (x >= 0 && x == std::floor(x))
            o << "but the rest of the file can hold at most " << at_most
              << " (is the file cut short?).";
          else
            o << "not a count (a whole number, 0 or more).";
          fail(o.str());
        }
      return static_cast<long>(x);
    };
    const auto lines_left = [&]() {
      return lines.size() - std::min(i, lines.size());
    };
    // tags, types and node references: whole numbers deal.II's reader can
    // hold in an int (1e20 made it write past its arrays)
    const auto whole = [&](const std::vector<double> &v,
                           const std::size_t          from,
                           const std::size_t          to,
                           const std::string         &l,
                           const std::string         &what_) {
      for (std::size_t k = from; k < std::min(to, v.size()); ++k)
        if (!(std::isfinite(v[k]) && v[k] >= 0 && v[k] <= 2147483647. &&
              v[k] == std::floor(v[k])))
          {
            std::ostringstream o;
            o << "the " << what_ << " of '" << l << "' (line " << i
              << ") include " << v[k]
              << "; tags, types and node numbers are whole numbers from 0 to 2147483647.";
            fail(o.str());
          }
    };
    const auto next = [&]() -> const std::string & {
      if (i >= lines.size())
        fail("the file ends inside a section.");
      return lines[i++];
    };
    // $PhysicalNames, for the messages: (dim, tag) -> name
    auto &physical_names = checked->physical_names;
    // the text written so far becomes a fixed piece, with the hexahedra
    // recorded since the last piece
    std::size_t hexes_flushed = 0;
    const auto  flush         = [&]() {
      CheckedGmshFile::Piece p;
      p.text        = out.str();
      p.hex_begin   = hexes_flushed;
      p.hex_end     = hex_node_tags.size();
      hexes_flushed = p.hex_end;
      checked->pieces.push_back(std::move(p));
      out.str("");
      out.clear();
    };
    // every $Section closed by its $EndSection before the next one opens
    // (deal.II's reader hung on a section that was not)
    std::string open_section;
    std::size_t opened_at = 0;
    while (i < lines.size())
      {
        const std::string line = lines[i++];
        if (!line.empty() && line[0] == '$')
          {
            const std::string here = " (line " + std::to_string(i) + ")";
            if (line.compare(0, 4, "$End") == 0)
              {
                if (line.substr(4) != open_section)
                  fail("'" + line + "'" + here + " closes no open section" +
                       (open_section.empty() ?
                          std::string(".") :
                          "; $" + open_section + " (line " +
                            std::to_string(opened_at) + ") is open."));
                open_section.clear();
              }
            else
              {
                if (!open_section.empty())
                  fail("section $" + open_section + " (line " +
                       std::to_string(opened_at) + ") is not closed by $End" +
                       open_section + " before '" + line + "'" + here + ".");
                open_section = line.substr(1);
                opened_at    = i;
              }
          }
        if (line == "$MeshFormat")
          {
            out << line << '\n';
            const std::string f = next();
            out << f << '\n';
            std::vector<double> v;
            try
              {
                v = numbers(f);
              }
            catch (const InputError &)
              {
                // (not a number at all: no gmsh file, a clearer message)
              }
            if (v.size() < 2)
              fail("the $MeshFormat line '" + f +
                   "' is not 'version file-type data-size'.");
            version = v[0];
            // (binary files and the other versions gmsh writes came here
            // converted: what is left is no gmsh file)
            if (!(std::abs(version - 2.2) < 1e-9 ||
                  std::abs(version - 4.1) < 1e-9))
              fail(
                "the $MeshFormat line '" + f + "' names format version " +
                num(version) +
                ", which gmsh does not write (it writes 2.0, 2.1, 2.2, 3.0, 4.0 and 4.1; "
                "save the mesh again with 'Mesh.MshFileVersion = 4.1').");
            if (v[1] != 0)
              fail(
                "the $MeshFormat line '" + f + "' names file type " +
                num(v[1]) +
                ", which is neither 0 (ASCII) nor 1 (binary); save the mesh again "
                "with gmsh.");
          }
        else if (line == "$PhysicalNames")
          {
            // copied as it is; read for the messages (deal.II checks it)
            out << line << '\n';
            while (i < lines.size() && (lines[i].empty() || lines[i][0] != '$'))
              {
                const std::string &l = lines[i++];
                out << l << '\n';
                std::istringstream ls(l);
                int                dim = 0, tag = 0;
                const auto         a = l.find('"'), b = l.rfind('"');
                const auto         v =
                  numbers(l.substr(0, a == std::string::npos ? l.size() : a));
                if (v.size() == 1)
                  continue; // the count
                whole(v, 0, 2, l, "dimension and tag");
                if ((ls >> dim >> tag) && a != std::string::npos && b > a)
                  physical_names[{dim, tag}] = l.substr(a + 1, b - a - 1);
              }
          }
        else if (line == "$Entities" && version > 4)
          {
            // an entity in several physical groups (gmsh allows it, deal.II
            // refuses it) keeps the one this body uses
            out << line << '\n';
            const std::string h = next();
            out << h << '\n';
            const auto hv = numbers(h);
            if (hv.size() < 4)
              fail("the $Entities header '" + h +
                   "' is not 'points curves surfaces volumes'.");
            std::array<long, 4> n_entities;
            for (unsigned int d = 0; d < 4; ++d)
              n_entities[d] =
                count(hv[d], "entity count of $Entities", lines_left());
            const char *kind[4] = {"point", "curve", "surface", "volume"};
            for (int dim = 0; dim < 4; ++dim)
              for (long k = 0; k < n_entities[dim]; ++k)
                {
                  const std::string &l = next();
                  const auto         v = numbers(l);
                  const std::size_t  at =
                    dim == 0 ? 4 : 7; // where numPhysicalTags is
                  if (v.size() < at + 1)
                    fail(std::string(kind[dim]) + " entity line '" + l +
                         "' (line " + std::to_string(i) + ") is not 'tag " +
                         (dim == 0 ? "x y z" :
                                     "min-x min-y min-z max-x max-y max-z") +
                         " physical-tag-count physical-tags ...'.");
                  whole(v, 0, 1, l, "entity tag");
                  const std::size_t np = static_cast<std::size_t>(
                    count(v[at],
                          "physical tag count of entity line '" + l + "'",
                          v.size() - at - 1));
                  whole(v, at + 1, at + 1 + np, l, "physical tags");
                  if (np < 2)
                    {
                      out << l << '\n';
                      continue;
                    }
                  std::vector<int> tags;
                  for (std::size_t j = 0; j < np; ++j)
                    tags.push_back(static_cast<int>(v[at + 1 + j]));
                  // the line as written, its physical tags to be replaced by
                  // the one a body reads it with (lower_gmsh_file)
                  flush();
                  CheckedGmshFile::Piece p;
                  p.kind   = CheckedGmshFile::Piece::Kind::entity_line;
                  p.choice = static_cast<int>(checked->choices.size());
                  checked->choices.push_back(
                    {dim,
                     std::string(kind[dim]) + " entity " +
                       std::to_string(static_cast<long>(v[0])) + " (line " +
                       std::to_string(i) + ")",
                     tags});
                  std::istringstream       ls(l);
                  std::vector<std::string> w;
                  for (std::string x; ls >> x;)
                    w.push_back(x);
                  for (std::size_t j = 0; j < at; ++j)
                    p.text += w[j] + ' ';
                  for (std::size_t j = at + 1 + np; j < w.size(); ++j)
                    p.suffix += ' ' + w[j];
                  p.hex_begin = p.hex_end = hexes_flushed;
                  checked->pieces.push_back(std::move(p));
                }
          }
        else if (line == "$Nodes")
          {
            out << line << '\n';
            const std::string h = next();
            out << h << '\n';
            const auto hv = numbers(h);
            if (version < 4)
              {
                if (hv.empty())
                  fail("the $Nodes section has no node count.");
                const long n =
                  count(hv[0], "node count of $Nodes", lines_left());
                for (long k = 0; k < n; ++k)
                  {
                    const std::string &l = next();
                    out << l << '\n';
                    const auto v = numbers(l);
                    if (v.size() < 4)
                      fail("node line '" + l + "' is not 'tag x y z'.");
                    whole(v, 0, 1, l, "node tag");
                    add_node(v[0], Point<3>(v[1], v[2], v[3]));
                  }
              }
            else
              {
                if (hv.size() < 4)
                  fail("the $Nodes header '" + h +
                       "' is not 'blocks nodes min max'.");
                const long n_blocks =
                  count(hv[0], "block count of $Nodes", lines_left());
                const long n_total =
                  count(hv[1], "node count of $Nodes", lines_left());
                long n_read = 0;
                for (long b = 0; b < n_blocks; ++b)
                  {
                    const std::string &bh = next();
                    out << bh << '\n';
                    const auto bv = numbers(bh);
                    if (bv.size() < 4)
                      fail("node block header '" + bh +
                           "' is not 'dim tag parametric n'.");
                    whole(bv, 0, 2, bh, "dimension and entity tag");
                    if (bv[2] != 0)
                      fail(
                        "its nodes carry parametric coordinates (node block '" +
                        bh +
                        "'), which meshtie does not read; save without them "
                        "('Mesh.SaveParametric = 0', no '-save_parametric').");
                    const long n = count(bv[3],
                                         "node count of block '" + bh + "'",
                                         lines_left() / 2);
                    n_read += n;
                    if (n_read > n_total)
                      fail(
                        "its node blocks hold more nodes than the $Nodes header '" +
                        h + "' says (" + std::to_string(n_total) + ").");
                    std::vector<long> tags(n);
                    for (long k = 0; k < n; ++k)
                      {
                        const std::string &l = next();
                        out << l << '\n';
                        const auto t = numbers(l);
                        if (t.empty())
                          fail("node tag line '" + l + "' is not a number.");
                        whole(t, 0, 1, l, "node tag");
                        if (!(t[0] >= hv[2] && t[0] <= hv[3]))
                          fail("node tag " + l + " is outside the range " +
                               std::to_string(static_cast<long>(hv[2])) +
                               " .. " +
                               std::to_string(static_cast<long>(hv[3])) +
                               " that the $Nodes header '" + h + "' gives.");
                        tags[k] = static_cast<long>(t[0]);
                      }
                    for (long k = 0; k < n; ++k)
                      {
                        const std::string &l = next();
                        out << l << '\n';
                        const auto v = numbers(l);
                        if (v.size() < 3)
                          fail("node coordinates '" + l + "' are not 'x y z'.");
                        add_node(tags[k], Point<3>(v[0], v[1], v[2]));
                      }
                  }
                if (n_read != n_total)
                  fail("its node blocks hold " + std::to_string(n_read) +
                       " nodes, but the $Nodes header '" + h + "' says " +
                       std::to_string(n_total) + ".");
              }
          }
        else if (line == "$Elements")
          {
            out << line << '\n';
            const std::string h = next();
            out << h << '\n';
            const auto hv   = numbers(h);
            const auto keep = [&](const std::string &l,
                                  const std::size_t  n_first) {
              // the first n_first numbers of the line, as written
              std::istringstream s(l);
              std::string        w, r;
              for (std::size_t k = 0; k < n_first && (s >> w); ++k)
                r += (k ? " " : "") + w;
              return r;
            };
            const auto lower = [&](const int type) {
              Lowering l;
              if (!lowering(type, l))
                fail(
                  "gmsh element type " + std::to_string(type) +
                  " (third or higher order, or not a standard element) is not "
                  "supported; mesh with 'Mesh.ElementOrder = 1' or '= 2'.");
              return l;
            };
            // every node an element names must be in $Nodes (deal.II's
            // reader crashed on a corner that was not)
            const auto known = [&](const std::vector<double> &v,
                                   const std::size_t          first,
                                   const unsigned int         n,
                                   const std::string         &l) {
              for (unsigned int k = 0; k < n; ++k)
                if (nodes.find(static_cast<long>(v[first + k])) == nodes.end())
                  fail("element line '" + l + "' refers to node " +
                       std::to_string(static_cast<long>(v[first + k])) +
                       ", which is not in $Nodes (line " + std::to_string(i) +
                       ").");
            };
            const auto record = [&](const int                  type,
                                    const std::vector<double> &v,
                                    const std::size_t          first) {
              if (type != 12 && type != 17)
                return;
              const unsigned int n = type == 12 ? 27 : 20;
              std::vector<long>  t(n);
              for (unsigned int k = 0; k < n; ++k)
                t[k] = static_cast<long>(v.at(first + k));
              hex_node_tags.push_back(t);
              hex_types.push_back(type);
            };
            if (version < 4)
              {
                if (hv.empty())
                  fail("the $Elements section has no element count.");
                const long n =
                  count(hv[0], "element count of $Elements", lines_left());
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
                std::map<std::pair<int, std::vector<long>>,
                         std::vector<std::size_t>>
                  copies;
                for (long k = 0; k < n; ++k)
                  {
                    const std::string &l = next();
                    const auto         v = numbers(l);
                    if (v.size() < 3)
                      fail("element line '" + l +
                           "' is not 'tag type n-tags ...'.");
                    whole(v, 0, 2, l, "element tag and type");
                    const int      type   = static_cast<int>(v[1]);
                    const Lowering low    = lower(type);
                    const auto     n_tags = static_cast<std::size_t>(count(
                      v[2], "tag count of element line '" + l + "'", v.size()));
                    if (v.size() < 3 + n_tags + low.nodes)
                      fail("element line '" + l +
                           "' has fewer nodes than its type.");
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
                          choice_of[e] =
                            static_cast<int>(checked->choices.size());
                        }
                      const Element &first = elements[c.second[0]];
                      checked->choices.push_back(
                        {dim,
                         "element " +
                           std::to_string(static_cast<long>(first.v[0])) +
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
            else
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
                      fail("element block header '" + bh +
                           "' is not 'dim tag type n'.");
                    whole(bv, 0, 3, bh, "dimension, entity tag and type");
                    const int      type = static_cast<int>(bv[2]);
                    const Lowering low  = lower(type);
                    const long     n_elements =
                      count(bv[3],
                            "element count of block '" + bh + "'",
                            lines_left());
                    n_read += n_elements;
                    if (n_read > n_total)
                      fail(
                        "its element blocks hold more elements than the $Elements header '" +
                        h + "' says (" + std::to_string(n_total) + ").");
                    out << static_cast<long>(bv[0]) << ' '
                        << static_cast<long>(bv[1]) << ' ' << low.type << ' '
                        << n_elements << '\n';
                    for (long k = 0; k < n_elements; ++k)
                      {
                        const std::string &l = next();
                        const auto         v = numbers(l);
                        if (v.size() < 1 + static_cast<std::size_t>(low.nodes))
                          fail("element line '" + l +
                               "' has fewer nodes than its type.");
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
          }
        else
          out << line << '\n';
      }

    if (!open_section.empty())
      fail("section $" + open_section + " (line " + std::to_string(opened_at) +
           ") is not closed: the file ends before $End" + open_section + ".");
    flush();
    checked->hexes.reserve(hex_node_tags.size());
    for (const auto &t : hex_node_tags)
      {
        std::vector<Point<3>> x;
        x.reserve(t.size());
        for (const long tag : t)
          {
            const auto it = nodes.find(tag);
            if (it == nodes.end())
              fail("an element refers to node " + std::to_string(tag) +
                   ", which is not in $Nodes.");
            x.push_back(it->second);
          }
        checked->hexes.push_back(std::move(x));
      }
    checked->hex_types = std::move(hex_types);
    return checked;
  }


  std::shared_ptr<const CheckedGmshFile>
  check_gmsh_file_once(const std::string &file_name, const std::string &what)
  {
    // the file's identity: a file written again (a deck translated anew, a
    // mesh saved again) is read again
    struct stat s;
    if (stat(file_name.c_str(), &s) != 0)
      return check_gmsh_file(file_name, what); // (which says what is wrong)
    const std::string key = file_name + '\n' + std::to_string(s.st_dev) + ' ' +
                            std::to_string(s.st_ino) + ' ' +
                            std::to_string(s.st_size) + ' ' +
                            std::to_string(s.st_mtim.tv_sec) + '.' +
                            std::to_string(s.st_mtim.tv_nsec);
    static std::map<std::string, std::shared_ptr<const CheckedGmshFile>> read;
    const auto it = read.find(key);
    if (it != read.end())
      return it->second;
    const auto checked = check_gmsh_file(file_name, what);
    read[key]          = checked;
    return checked;
  }


  GmshFile
  lower_gmsh_file(const CheckedGmshFile &checked,
                  const std::string     &what,
                  const GmshGroups      &groups)
  {
    const auto fail = [&](const std::string &why) {
      throw InputError(what + ": cannot read the gmsh file '" +
                       checked.file_name + "'" + checked.converted +
                       " ('File name' in subsection Mesh): " + why);
    };
    const auto group = [&](const int dim, const int tag) {
      const auto        it = checked.physical_names.find({dim, tag});
      const std::string t  = std::to_string(tag);
      return it != checked.physical_names.end() ?
               "'" + it->second + "' (" + t + ")" :
               "tag " + t;
    };
    // the one physical group an entity in several is read with: the one of
    // them the run uses (its first where it uses none: no name finds it)
    const auto choose = [&](const int               dim,
                            const std::string      &entity,
                            const std::vector<int> &tags) {
      const std::set<int> *used = dim == 3 ? &groups.volumes :
                                  dim == 2 ? &groups.surfaces :
                                             nullptr;
      std::vector<int>     hits;
      for (const int t : tags)
        if (used != nullptr && used->count(t) > 0 &&
            std::find(hits.begin(), hits.end(), t) == hits.end())
          hits.push_back(t);
      if (hits.size() >= 2)
        {
          const std::string both =
            group(dim, hits[0]) + " and " + group(dim, hits[1]);
          if (dim == 3)
            fail(
              entity + " is in the physical volumes " + both +
              ", which are both bodies of this run ('Bodies from file' makes a body of "
              "every named physical volume, 'Physical volume' of a body names one); a "
              "cell belongs to one body. Keep the entity in one of them, or read the "
              "bodies with 'Physical volume' set to groups that do not share entities.");
          fail(
            entity + " is in the physical surfaces " + both +
            ", which both carry a condition, a contact surface or a local refinement "
            "of this body; a face takes one of them. Give the shared surface a "
            "physical group of its own and name that group where it is meant.");
        }
      return hits.size() == 1 ? hits[0] : tags[0];
    };
    GmshFile file;
    for (const auto &c : checked.choices)
      file.choices.push_back(choose(c.dim, c.entity, c.tags));
    std::size_t size = 0;
    for (const auto &p : checked.pieces)
      size += p.text.size() + p.suffix.size() + 16;
    file.first_order_text.reserve(size);
    std::vector<char> kept(checked.choices.size(), 0);
    for (const auto &p : checked.pieces)
      {
        using Kind = CheckedGmshFile::Piece::Kind;
        bool take  = true;
        if (p.kind == Kind::fixed)
          file.first_order_text += p.text;
        else if (p.kind == Kind::entity_line)
          file.first_order_text += p.text + "1 " +
                                   std::to_string(file.choices[p.choice]) +
                                   p.suffix + '\n';
        else
          {
            // the first copy in the chosen group
            take = kept[p.choice] == 0 && p.physical == file.choices[p.choice];
            if (take)
              {
                kept[p.choice] = 1;
                file.first_order_text += p.text;
              }
          }
        if (take)
          for (std::size_t h = p.hex_begin; h < p.hex_end; ++h)
            {
              file.high_order_hexes.push_back(checked.hexes[h]);
              file.hex_types.push_back(checked.hex_types[h]);
            }
      }
    return file;
  }


  GmshFile
  read_gmsh_file(const std::string &file_name,
                 const std::string &what,
                 const GmshGroups  &groups)
  {
    return lower_gmsh_file(*check_gmsh_file(file_name, what), what, groups);
  }

} // namespace meshtie
