/**
 * The gmsh file read and checked line by line (see gmsh_checked_file.h):
 * the file's lines, the checks every section shares, $MeshFormat,
 * $PhysicalNames, $Entities and $Nodes (the elements in
 * gmsh_check_elements.cc).
 */
#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/gmsh_convert.h>

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "gmsh_checked_file.h"

namespace meshtie
{
  namespace gmsh_check
  {
    namespace
    {
      std::vector<std::string>
      split_lines(std::istream &text)
      {
        std::vector<std::string> lines;
        for (std::string line; std::getline(text, line);)
          {
            if (!line.empty() && line.back() == '\r')
              line.pop_back();
            lines.push_back(line);
          }
        return lines;
      }
    } // namespace

    void
    fail_reading(const std::string &what,
                 const std::string &file_name,
                 const std::string &converted,
                 const std::string &why)
    {
      throw InputError(what + ": cannot read the gmsh file '" + file_name +
                       "'" + converted +
                       " ('File name' in subsection Mesh): " + why);
    }

    Checker::Checker(const std::string &file_name, const std::string &what)
      : file_name(file_name)
      , what(what)
    {}

    void
    Checker::read_lines()
    {
      std::ifstream in(file_name, std::ios::binary);
      MESHTIE_REQUIRE(in.good(),
                      what + ": cannot open the gmsh file '" + file_name +
                        "'.");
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
      lines = split_lines(in);
      // a binary file or another format version that gmsh writes (2.0, 2.1,
      // 3.0, 4.0; 2.2 and 4.1 are read here): converted by the gmsh library
      // into ASCII 4.1, then read and checked as any other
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
              lines = split_lines(text);
              converted =
                " (" + original +
                ", read through the gmsh library's ASCII 4.1 conversion: line "
                "numbers are that conversion's)";
            }
        }
    }

    void
    Checker::fail(const std::string &why) const
    {
      fail_reading(what, file_name, converted, why);
    }

    std::vector<double>
    Checker::numbers(const std::string &line) const
    {
      std::istringstream  s(line);
      std::vector<double> v;
      for (std::string word; s >> word;)
        {
          char        *end = nullptr;
          const double x   = std::strtod(word.c_str(), &end);
          if (end != word.c_str() + word.size() || !std::isfinite(x))
            fail("line " + std::to_string(i) + " '" + line + "' has '" + word +
                 "' where a finite number belongs.");
          v.push_back(x);
        }
      return v;
    }

    void
    Checker::add_node(const double tag, const Point<3> &x)
    {
      if (!nodes.emplace(static_cast<long>(tag), x).second)
        fail("node " + std::to_string(static_cast<long>(tag)) +
             " is defined twice in $Nodes; each node tag must be given once.");
    }

    long
    Checker::count(const double       x,
                   const std::string &name,
                   const std::size_t  at_most) const
    {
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
    }

    std::size_t
    Checker::lines_left() const
    {
      return lines.size() - std::min(i, lines.size());
    }

    void
    Checker::whole(const std::vector<double> &v,
                   const std::size_t          from,
                   const std::size_t          to,
                   const std::string         &l,
                   const std::string         &what_) const
    {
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
    }

    const std::string &
    Checker::next()
    {
      if (i >= lines.size())
        fail("the file ends inside a section.");
      return lines[i++];
    }

    void
    Checker::flush()
    {
      CheckedGmshFile::Piece p;
      p.text        = out.str();
      p.hex_begin   = hexes_flushed;
      p.hex_end     = hex_node_tags.size();
      hexes_flushed = p.hex_end;
      checked->pieces.push_back(std::move(p));
      out.str("");
      out.clear();
    }

    void
    Checker::track_section(const std::string &line)
    {
      if (line.empty() || line[0] != '$')
        return;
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

    void
    Checker::read_mesh_format(const std::string &line)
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
      if (!(std::abs(version - 2.2) < 1e-9 || std::abs(version - 4.1) < 1e-9))
        fail(
          "the $MeshFormat line '" + f + "' names format version " +
          num(version) +
          ", which gmsh does not write (it writes 2.0, 2.1, 2.2, 3.0, 4.0 and 4.1; "
          "save the mesh again with 'Mesh.MshFileVersion = 4.1').");
      if (v[1] != 0)
        fail("the $MeshFormat line '" + f + "' names file type " + num(v[1]) +
             ", which is neither 0 (ASCII) nor 1 (binary); save the mesh again "
             "with gmsh.");
    }

    void
    Checker::read_physical_names(const std::string &line)
    {
      auto &physical_names = checked->physical_names;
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

    /** An entity in several physical groups (gmsh allows it, deal.II refuses
     * it) keeps the one each body uses: its line becomes a piece. */
    void
    Checker::read_entities(const std::string &line)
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
        n_entities[d] = count(hv[d], "entity count of $Entities", lines_left());
      const char *kind[4] = {"point", "curve", "surface", "volume"};
      for (int dim = 0; dim < 4; ++dim)
        for (long k = 0; k < n_entities[dim]; ++k)
          {
            const std::string &l = next();
            const auto         v = numbers(l);
            const std::size_t at = dim == 0 ? 4 : 7; // where numPhysicalTags is
            if (v.size() < at + 1)
              fail(
                std::string(kind[dim]) + " entity line '" + l + "' (line " +
                std::to_string(i) + ") is not 'tag " +
                (dim == 0 ? "x y z" : "min-x min-y min-z max-x max-y max-z") +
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

    void
    Checker::read_nodes(const std::string &line)
    {
      out << line << '\n';
      const std::string h = next();
      out << h << '\n';
      const auto hv = numbers(h);
      if (version < 4)
        read_nodes_22(hv);
      else
        read_node_blocks(h, hv);
    }

    void
    Checker::read_nodes_22(const std::vector<double> &hv)
    {
      if (hv.empty())
        fail("the $Nodes section has no node count.");
      const long n = count(hv[0], "node count of $Nodes", lines_left());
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

    void
    Checker::read_node_blocks(const std::string         &h,
                              const std::vector<double> &hv)
    {
      if (hv.size() < 4)
        fail("the $Nodes header '" + h + "' is not 'blocks nodes min max'.");
      const long n_blocks = count(hv[0], "block count of $Nodes", lines_left());
      const long n_total  = count(hv[1], "node count of $Nodes", lines_left());
      long       n_read   = 0;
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
            fail("its nodes carry parametric coordinates (node block '" + bh +
                 "'), which meshtie does not read; save without them "
                 "('Mesh.SaveParametric = 0', no '-save_parametric').");
          const long n =
            count(bv[3], "node count of block '" + bh + "'", lines_left() / 2);
          n_read += n;
          if (n_read > n_total)
            fail("its node blocks hold more nodes than the $Nodes header '" +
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
                     std::to_string(static_cast<long>(hv[2])) + " .. " +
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

    void
    Checker::finish()
    {
      if (!open_section.empty())
        fail("section $" + open_section + " (line " +
             std::to_string(opened_at) +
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
    }

    std::shared_ptr<const CheckedGmshFile>
    Checker::check()
    {
      read_lines();
      checked            = std::make_shared<CheckedGmshFile>();
      checked->file_name = file_name;
      checked->converted = converted;
      while (i < lines.size())
        {
          const std::string line = lines[i++];
          track_section(line);
          if (line == "$MeshFormat")
            read_mesh_format(line);
          else if (line == "$PhysicalNames")
            read_physical_names(line);
          else if (line == "$Entities" && version > 4)
            read_entities(line);
          else if (line == "$Nodes")
            read_nodes(line);
          else if (line == "$Elements")
            read_elements(line);
          else
            out << line << '\n';
        }
      finish();
      return checked;
    }
  } // namespace gmsh_check

  std::shared_ptr<const CheckedGmshFile>
  check_gmsh_file(const std::string &file_name, const std::string &what)
  {
    return gmsh_check::Checker(file_name, what).check();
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
} // namespace meshtie
