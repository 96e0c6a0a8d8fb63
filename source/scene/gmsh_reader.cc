/**
 * The gmsh reader's second half: a checked file (gmsh_check.cc) lowered for
 * one body, each entity in several physical groups read with the one that
 * body uses (see gmsh_reader.h).
 */
#include <meshtie/base/exceptions.h>
#include <meshtie/scene/gmsh_reader.h>

#include <algorithm>
#include <set>

#include "gmsh_checked_file.h"

namespace meshtie
{
  GmshFile
  lower_gmsh_file(const CheckedGmshFile &checked,
                  const std::string     &what,
                  const GmshGroups      &groups)
  {
    const auto fail = [&](const std::string &why) {
      gmsh_check::fail_reading(what, checked.file_name, checked.converted, why);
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
