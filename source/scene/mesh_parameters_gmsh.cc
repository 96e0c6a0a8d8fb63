#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/expressions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/mesh_parameters.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

// What a body's mesh entries ask of a gmsh file: the tag of its 'Physical
// volume', the names its boundary conditions may use, the physical names of
// the file (each name once).
namespace meshtie
{
  int
  MeshParameters::physical_volume_tag(const std::string &body) const
  {
    if (source != Source::gmsh || physical_volume.empty())
      return -1;
    const auto names = gmsh_physical_names(3);
    const auto it    = names.find(physical_volume);
    if (it != names.end())
      return it->second;
    const bool numeric =
      physical_volume.find_first_not_of("0123456789") == std::string::npos;
    if (numeric && physical_volume.size() < 10)
      return std::stoi(physical_volume);
    std::string have;
    for (const auto &k : names)
      have += (have.empty() ? "" : ", ") + k.first + " (" +
              std::to_string(k.second) + ")";
    throw InputError(
      "Body '" + body +
      "', subsection Mesh, entry 'Physical volume': the gmsh "
      "file '" +
      file_name + "' has no physical volume named '" + physical_volume +
      "'; its physical volumes are " +
      (have.empty() ? std::string("not named (give a numeric tag)") : have) +
      ".");
  }

  std::map<std::string, types::boundary_id>
  MeshParameters::boundary_names() const
  {
    switch (source)
      {
        case Source::box:
          return {
            {"x0", 0}, {"x1", 1}, {"y0", 2}, {"y1", 3}, {"z0", 4}, {"z1", 5}};
        case Source::cylinder:
          return {{"hull", 0}, {"x0", 1}, {"x1", 2}};
        case Source::tube:
          {
            std::map<std::string, types::boundary_id> n = {{"inner", 0},
                                                           {"outer", 1},
                                                           {"bottom", 2},
                                                           {"top", 3}};
            if (sector_angle < 360)
              {
                n["cut0"] = 4;
                n["cut1"] = 5;
              }
            return n;
          }
        case Source::gmsh:
          {
            std::map<std::string, types::boundary_id> n;
            for (const auto &k : gmsh_physical_names(2))
              if (k.second >= 0 && k.second <= 254)
                n[k.first] = static_cast<types::boundary_id>(k.second);
            return n;
          }
      }
    return {};
  }

  std::map<std::string, int>
  MeshParameters::gmsh_physical_names(const int wanted_dim) const
  {
    // $PhysicalNames (formats 2.2 and 4.1): "dim tag \"name\"" per line, before
    // $Nodes
    std::map<std::string, int> n;
    std::ifstream              in(file_name);
    std::string                line;
    while (std::getline(in, line))
      if (Utilities::trim(line) == "$PhysicalNames")
        {
          unsigned int count = 0;
          if (!(in >> count))
            break;
          for (unsigned int i = 0; i < count; ++i)
            {
              int dim = 0, tag = 0;
              in >> dim >> tag;
              std::getline(in, line);
              if (!in)
                break;
              const auto a = line.find('"'), b = line.rfind('"');
              if (dim == wanted_dim && a != std::string::npos && b > a)
                {
                  // one name, one group: a second group of the same name
                  // would be dropped (its cells, or its load) without a word
                  const std::string name = line.substr(a + 1, b - a - 1);
                  const auto        seen = n.find(name);
                  if (seen != n.end() && seen->second != tag)
                    throw InputError(
                      "the gmsh file '" + file_name + "' names two physical " +
                      (dim == 3 ? "volumes" :
                       dim == 2 ? "surfaces" :
                                  "groups") +
                      " '" + name + "' (tags " + std::to_string(seen->second) +
                      " and " + std::to_string(tag) +
                      "); meshtie takes a name as one " +
                      (dim == 3 ? "body" : "boundary") +
                      " and would use only one of them. Give each group its own name in gmsh, "
                      "or make them one group: Physical " +
                      (dim == 3 ? "Volume" : "Surface") + "(\"" + name +
                      "\") = {...all their entities...};");
                  n[name] = tag;
                }
            }
          break;
        }
      else if (Utilities::trim(line) == "$Nodes")
        break;
    return n;
  }
} // namespace meshtie
