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

namespace meshtie
{
  // ------------------------------------------------------------ Mesh
  void
  MeshParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Mesh");
    prm.declare_entry(
      "Source",
      "box",
      Patterns::Selection("box|cylinder|tube|gmsh"),
      "Where the hexahedral mesh of the body comes from. 'box': an "
      "axis-parallel brick (boundary ids 0..5 on the faces x=min, x=max, "
      "y=min, y=max, z=min, z=max). 'cylinder': a solid circular cylinder "
      "along the x axis centred at the origin (boundary id 0 on the hull, 1 "
      "at x=-length/2, 2 at x=+length/2). 'tube': a cylindrical shell along "
      "the z axis from z=0 to z=length (boundary id 0 on the inner surface, 1 "
      "on the outer, 2 at z=0, 3 at z=length; a sector of 'Sector angle' "
      "below 360 starts at the x axis and has id 4 on its face y=0 and 5 on "
      "the other cut). 'gmsh': a .msh file whose "
      "physical surface tags become boundary ids and physical volume tags "
      "material ids. Curved boundaries of generated meshes follow their "
      "exact geometry.");
    prm.declare_entry("Lower corner",
                      "0, 0, 0",
                      Patterns::List(Patterns::Double(), 3, 3),
                      std::string("Box only: the corner with the smallest "
                                  "coordinates.") +
                        vector_pattern_doc);
    prm.declare_entry("Upper corner",
                      "1, 1, 1",
                      Patterns::List(Patterns::Double(), 3, 3),
                      std::string("Box only: the corner with the largest "
                                  "coordinates.") +
                        vector_pattern_doc);
    prm.declare_entry("Subdivisions",
                      "1, 1, 1",
                      Patterns::List(Patterns::Integer(1, 10000), 3, 3),
                      "Box only: number of cells in x, y and z before global "
                      "refinement.");
    prm.declare_entry(
      "Grading",
      "",
      Patterns::Anything(),
      "Cells that shrink geometrically toward named faces, 'face: "
      "ratio' separated by ';': a box toward x0, x1, y0, y1, z0, z1, "
      "a cylinder along its axis toward its ends x0 and x1, a tube "
      "along its axis toward bottom and top. 'x0: 0.1': cells "
      "along x whose size at x0 is 0.1 of their size at x1 (a "
      "clamped root). With both faces "
      "of an axis named, each half of the cells along it shrinks "
      "toward its face, the ratio taken against the middle cell. "
      "Ratios in (0, 1]; an axis graded toward one face needs at "
      "least 2 cells, toward both at least 4. Global refinement "
      "keeps the grading of the coarse cells.");
    prm.declare_entry("Radius",
                      "1",
                      Patterns::Double(0),
                      "Cylinder only: radius, in units of length.");
    prm.declare_entry("Length",
                      "1",
                      Patterns::Double(0),
                      "Cylinder and tube: length along the axis.");
    prm.declare_entry("Inner radius",
                      "0.5",
                      Patterns::Double(0),
                      "Tube only: inner radius.");
    prm.declare_entry("Outer radius",
                      "1",
                      Patterns::Double(0),
                      "Tube only: outer radius, larger than the inner one.");
    prm.declare_entry("Axial cells",
                      "0",
                      Patterns::Integer(0, 10000),
                      "Cylinder and tube: cells along the axis before "
                      "refinement; 0 chooses cells of aspect ratio near 1.");
    prm.declare_entry("Circumferential cells",
                      "0",
                      Patterns::Integer(0, 10000),
                      "Tube only: cells around the circumference (across the "
                      "sector) before refinement; 0 chooses a default from the "
                      "radii.");
    prm.declare_entry(
      "Sector angle",
      "360",
      Patterns::Double(0, 360),
      "Tube only: the angle in degrees that the tube spans, from "
      "the x axis counter-clockwise about z; 360 is the whole tube. "
      "A sector (with symmetry conditions on its cuts) models a "
      "part of a symmetric tube.");
    prm.declare_entry(
      "File name",
      "",
      Patterns::Anything(),
      "Gmsh only: path of the .msh file (format 2 or 4), "
      "relative to the working directory or, if not found there, to "
      "the parameter file's folder. All cells must be "
      "hexahedra.");
    prm.declare_entry(
      "Physical volume",
      "",
      Patterns::Anything(),
      "Gmsh only: the physical volume (its name in $PhysicalNames "
      "or its numeric tag) whose cells make this body; empty takes "
      "every cell of the file. One file of an assembly can so feed "
      "many bodies, one per part; they are tied where they touch "
      "(parts meshed conformally in the file share nodes: they are "
      "tied node to node). A file given to two bodies needs a "
      "volume for each.");
    prm.declare_entry("Global refinements",
                      "0",
                      Patterns::Integer(0, 12),
                      "Number of times every cell is split into 8.");
    prm.declare_entry(
      "Local refinement",
      "",
      Patterns::Anything(),
      "Cells that touch named boundaries split into 8, 'boundary: "
      "levels' separated by ';' (a boundary name such as x0 of a box "
      "or a physical surface of a gmsh file, or a boundary id): "
      "'x0: 2' refines the cells at x0 twice, after 'Global "
      "refinements'; neighbours differ by at most one level, with "
      "the hanging nodes constrained in the one AffineConstraints "
      "object (also on a tied face: the ties take them). Levels 1 to 8.");
    prm.declare_entry("Distortion",
                      "0",
                      Patterns::Double(0, 0.4),
                      "Moves every interior vertex by a pseudo-random vector "
                      "(the same on every run and every number of ranks) of "
                      "at most this fraction of the local cell size, to test "
                      "robustness on distorted meshes. Boundary vertices stay "
                      "on their faces only for box meshes; keep 0 for curved "
                      "meshes.");
    prm.leave_subsection();
  }

  void
  MeshParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Mesh");
    const std::string s = prm.get("Source");
    source              = (s == "box"      ? Source::box :
                           s == "cylinder" ? Source::cylinder :
                           s == "tube"     ? Source::tube :
                                             Source::gmsh);
    lower_corner        = parse_point(prm.get("Lower corner"));
    upper_corner        = parse_point(prm.get("Upper corner"));
    const auto sub      = Utilities::string_to_int(
      Utilities::split_string_list(prm.get("Subdivisions")));
    for (unsigned int d = 0; d < 3; ++d)
      subdivisions[d] = sub[d];
    radius             = prm.get_double("Radius");
    length             = prm.get_double("Length");
    inner_radius       = prm.get_double("Inner radius");
    outer_radius       = prm.get_double("Outer radius");
    n_axial_cells      = prm.get_integer("Axial cells");
    n_radial_cells     = prm.get_integer("Circumferential cells");
    sector_angle       = prm.get_double("Sector angle");
    file_name          = prm.get("File name");
    physical_volume    = Utilities::trim(prm.get("Physical volume"));
    global_refinements = prm.get_integer("Global refinements");
    distortion         = prm.get_double("Distortion");
    grading            = Utilities::trim(prm.get("Grading"));
    local_refinement   = Utilities::trim(prm.get("Local refinement"));
    prm.leave_subsection();
  }

  namespace
  {
    /**
     * 'Grading': the ratio per face (x0, x1, y0, y1, z0, z1 of a box; the
     * ends of a cylinder and a tube in the slots of their axis; 0 where the
     * face is not graded). @p names gives the face names that can be graded
     * in those slots ("" for none), @p shape the mesh for the messages.
     */
    std::array<double, 6>
    parse_grading(const std::string                &text,
                  const std::array<std::string, 6> &names,
                  const std::string                &shape,
                  const std::string                &where)
    {
      std::array<double, 6> ratio{{0, 0, 0, 0, 0, 0}};
      std::string           known;
      for (const auto &n : names)
        if (!n.empty())
          known += (known.empty() ? "" : ", ") + n;
      for (const auto &item : Utilities::split_string_list(text, ';'))
        {
          const auto parts = Utilities::split_string_list(item, ':');
          MESHTIE_REQUIRE(parts.size() == 2,
                          where + ": 'Grading' entry '" + item +
                            "' is not 'face: ratio' (for "
                            "example '" +
                            (names[0].empty() ? names[4] : names[0]) +
                            ": 0.1').");
          const auto it = parts[0].empty() ?
                            names.end() :
                            std::find(names.begin(), names.end(), parts[0]);
          MESHTIE_REQUIRE(it != names.end(),
                          where + ": 'Grading' names the face '" + parts[0] +
                            "'; " + shape + " can be graded toward " + known +
                            ".");
          const unsigned int f = it - names.begin();
          MESHTIE_REQUIRE(ratio[f] == 0,
                          where + ": 'Grading' names the face " + parts[0] +
                            " twice; give each face once.");
          double r = 0;
          try
            {
              std::size_t end = 0;
              r               = std::stod(parts[1], &end);
              if (end != parts[1].size())
                r = -1;
            }
          catch (const std::exception &)
            {
              r = -1;
            }
          MESHTIE_REQUIRE(
            r > 0 && r <= 1 && std::isfinite(r),
            where + ": 'Grading' gives the face " + parts[0] + " the ratio '" +
              parts[1] +
              "'; the ratio is the size of the cell at the face over the "
              "size of the cell farthest from it, a number in (0, 1] "
              "(a ratio above 1 is the opposite face graded by its "
              "inverse).");
          ratio[f] = r;
        }
      return ratio;
    }

    /** Cells along an axis graded toward one face need 2, toward both 4. */
    void
    check_graded_cells(const std::array<double, 6> &ratio,
                       const unsigned int           d,
                       const unsigned int           n,
                       const std::string           &what,
                       const std::string           &where)
    {
      const unsigned int graded = (ratio[2 * d] > 0) + (ratio[2 * d + 1] > 0);
      const unsigned int need   = graded == 2 ? 4 : graded == 1 ? 2 : 1;
      MESHTIE_REQUIRE(n >= need,
                      where + ": 'Grading' shrinks the cells along " +
                        std::string(1, "xyz"[d]) + " toward " +
                        (graded == 2 ? "both faces" : "a face") +
                        ", which needs at least " + std::to_string(need) +
                        " cells along it; " + what + " gives " +
                        std::to_string(n) + ".");
    }

    const std::array<std::string, 6> box_faces = {
      {"x0", "x1", "y0", "y1", "z0", "z1"}};
    const std::array<std::string, 6> cylinder_faces = {
      {"x0", "x1", "", "", "", ""}};
    const std::array<std::string, 6> tube_faces = {
      {"", "", "", "", "bottom", "top"}};

    std::array<double, 6>
    parse_box_grading(const std::string                 &text,
                      const std::array<unsigned int, 3> &subdivisions,
                      const std::string                 &where)
    {
      const auto ratio = parse_grading(text, box_faces, "a box", where);
      for (unsigned int d = 0; d < 3; ++d)
        check_graded_cells(ratio, d, subdivisions[d], "'Subdivisions'", where);
      return ratio;
    }

    /** @p n sizes that shrink geometrically by the factor @p ratio from the
     * last to the first. */
    std::vector<double>
    geometric_sizes(const unsigned int n, const double ratio)
    {
      std::vector<double> h(n, 1.);
      if (n > 1)
        for (unsigned int i = 0; i < n; ++i)
          h[i] = std::pow(ratio, double(n - 1 - i) / (n - 1));
      return h;
    }

    /**
     * @p n cell sizes summing to @p length, shrinking toward face 0 by @p r0
     * and toward face 1 by @p r1 (0: that face not graded; both: each half
     * toward its face).
     */
    std::vector<double>
    graded_sizes(const unsigned int n,
                 const double       r0,
                 const double       r1,
                 const double       length)
    {
      std::vector<double> h;
      if (r0 > 0 && r1 > 0)
        {
          h          = geometric_sizes((n + 1) / 2, r0);
          auto right = geometric_sizes(n / 2, r1);
          h.insert(h.end(), right.rbegin(), right.rend());
        }
      else if (r0 > 0)
        h = geometric_sizes(n, r0);
      else if (r1 > 0)
        {
          h = geometric_sizes(n, r1);
          std::reverse(h.begin(), h.end());
        }
      else
        h.assign(n, 1.);
      double sum = 0;
      for (const double x : h)
        sum += x;
      for (auto &x : h)
        x *= length / sum;
      return h;
    }
  } // namespace

  std::vector<double>
  MeshParameters::axial_positions(const double       first,
                                  const double       last,
                                  const unsigned int n) const
  {
    const auto ratio =
      parse_grading(grading,
                    source == Source::cylinder ? cylinder_faces : tube_faces,
                    source == Source::cylinder ? "a cylinder" : "a tube",
                    "subsection Mesh");
    const unsigned int d = source == Source::cylinder ? 0 : 2;
    check_graded_cells(
      ratio, d, n, "the mesh (see 'Axial cells')", "subsection Mesh");
    const auto h =
      graded_sizes(n, ratio[2 * d], ratio[2 * d + 1], last - first);
    std::vector<double> x = {first};
    for (const double s : h)
      x.push_back(x.back() + s);
    x.back() = last;
    return x;
  }

  std::array<double, 6>
  MeshParameters::box_grading() const
  {
    return parse_box_grading(grading, subdivisions, "subsection Mesh");
  }

  std::string
  MeshParameters::box_grading_text(const std::array<double, 6> &ratio)
  {
    std::ostringstream text;
    text << std::setprecision(17);
    for (unsigned int f = 0; f < 6; ++f)
      if (ratio[f] > 0)
        text << (text.tellp() > 0 ? "; " : "") << box_faces[f] << ": "
             << ratio[f];
    return text.str();
  }

  std::vector<std::vector<double>>
  MeshParameters::box_step_sizes() const
  {
    const std::array<double, 6>      ratio = box_grading();
    std::vector<std::vector<double>> steps(3);
    for (unsigned int d = 0; d < 3; ++d)
      steps[d] = graded_sizes(subdivisions[d],
                              ratio[2 * d],
                              ratio[2 * d + 1],
                              upper_corner[d] - lower_corner[d]);
    return steps;
  }

  std::vector<std::pair<types::boundary_id, unsigned int>>
  MeshParameters::refinement_toward() const
  {
    std::vector<std::pair<types::boundary_id, unsigned int>> result;
    if (local_refinement.empty())
      return result;
    const auto  names = boundary_names();
    std::string known;
    for (const auto &n : names)
      known += (known.empty() ? "" : ", ") + n.first;
    for (const auto &item : Utilities::split_string_list(local_refinement, ';'))
      {
        const auto parts = Utilities::split_string_list(item, ':');
        MESHTIE_REQUIRE(parts.size() == 2,
                        "'Local refinement' entry '" + item +
                          "' is not 'boundary: levels' "
                          "(for example 'x0: 2').");
        types::boundary_id id    = numbers::invalid_boundary_id;
        const auto         named = names.find(parts[0]);
        if (named != names.end())
          id = named->second;
        else
          {
            try
              {
                std::size_t end = 0;
                const int   i   = std::stoi(parts[0], &end);
                if (end == parts[0].size() && i >= 0 && i < 255)
                  id = static_cast<types::boundary_id>(i);
              }
            catch (const std::exception &)
              {}
          }
        MESHTIE_REQUIRE(id != numbers::invalid_boundary_id,
                        "'Local refinement' names the boundary '" + parts[0] +
                          "', which is neither a boundary name of this mesh (" +
                          (known.empty() ? std::string("it has none") : known) +
                          ") nor a boundary id (0 to 254).");
        int levels = -1;
        try
          {
            std::size_t end = 0;
            levels          = std::stoi(parts[1], &end);
            if (end != parts[1].size())
              levels = -1;
          }
        catch (const std::exception &)
          {}
        MESHTIE_REQUIRE(
          levels >= 1 && levels <= 8,
          "'Local refinement' gives the boundary '" + parts[0] + "' " +
            parts[1] +
            " levels; give a whole number from 1 to 8 (each level splits the "
            "cells at the boundary into 8).");
        for (const auto &r : result)
          MESHTIE_REQUIRE(r.first != id,
                          "'Local refinement' names the boundary '" + parts[0] +
                            "' twice; give each boundary once.");
        result.emplace_back(id, static_cast<unsigned int>(levels));
      }
    return result;
  }

  void
  MeshParameters::check(const std::string &body) const
  {
    const std::string where = "Body '" + body + "', subsection Mesh";
    try
      {
        refinement_toward();
      }
    catch (const InputError &e)
      {
        throw InputError(where + ": " + e.what());
      }
    MESHTIE_REQUIRE(
      source != Source::gmsh || grading.empty(),
      where + ": 'Grading' is for generated meshes (box, cylinder, tube); "
              "grade a gmsh mesh in gmsh (Transfinite Line ... Using "
              "Progression) and remove 'Grading'.");
    if (source == Source::cylinder)
      parse_grading(grading, cylinder_faces, "a cylinder", where);
    if (source == Source::tube)
      parse_grading(grading, tube_faces, "a tube", where);
    // a generated body whose smallest dimension is below 1e-8 of its largest
    // cannot be represented (its coordinates' round-off is of the size of the
    // small one): a cylinder of length 1e12 and radius 1 ended in deal.II's
    // "Matrix of normal equations not positive definite" (a fuzz finding)
    const auto proportionate =
      [&](const double small, const double large, const std::string &what) {
        MESHTIE_REQUIRE(
          !(small < 1e-8 * large) && std::isfinite(large),
          where + ": " + what + " is " + num(small / large, 3) +
            " of the body's largest dimension (" + num(large, 3) +
            "); a generated body needs its dimensions within a factor 1e8 of "
            "each other (double precision). Check the units of the entries.");
      };
    switch (source)
      {
        case Source::box:
          for (unsigned int d = 0; d < 3; ++d)
            MESHTIE_REQUIRE(upper_corner[d] > lower_corner[d],
                            where +
                              ": 'Upper corner' must exceed 'Lower corner' in "
                              "every coordinate; coordinate " +
                              std::to_string(d) + " does not.");
          {
            const Tensor<1, 3> e = upper_corner - lower_corner;
            proportionate(std::min({e[0], e[1], e[2]}),
                          std::max({e[0], e[1], e[2]}),
                          "the box's smallest edge");
          }
          parse_box_grading(grading, subdivisions, where);
          break;
        case Source::cylinder:
          MESHTIE_REQUIRE(radius > 0 && length > 0,
                          where + ": 'Radius' and 'Length' must be positive.");
          proportionate(std::min(radius, length),
                        std::max(radius, length),
                        std::string(radius < length ? "'Radius'" : "'Length'"));
          break;
        case Source::tube:
          MESHTIE_REQUIRE(inner_radius > 0 && outer_radius > inner_radius &&
                            length > 0,
                          where + ": a tube needs 0 < 'Inner radius' < 'Outer "
                                  "radius' and a positive 'Length'.");
          proportionate(std::min(outer_radius - inner_radius, length),
                        std::max(outer_radius, length),
                        "the tube's wall or length");
          MESHTIE_REQUIRE(
            sector_angle > 0 && sector_angle <= 360,
            where + ": 'Sector angle' is " + std::to_string(sector_angle) +
              ", expected a positive angle of at most 360 degrees.");
          break;
        case Source::gmsh:
          {
            MESHTIE_REQUIRE(!file_name.empty(),
                            where +
                              ": 'Source' is gmsh but 'File name' is empty. "
                              "Set 'File name' to the path of a .msh file.");
            std::ifstream in(file_name);
            MESHTIE_REQUIRE(in.good(),
                            where + ": cannot open the mesh file '" +
                              file_name +
                              "' given as 'File name'. Check the path "
                              "(a relative one starts at the working "
                              "directory, then at the parameter file's "
                              "folder) and the permissions.");
            physical_volume_tag(body);
            break;
          }
      }
    MESHTIE_REQUIRE(
      source == Source::gmsh || physical_volume.empty(),
      where + ": 'Physical volume' is set ('" + physical_volume +
        "') but 'Source' is not gmsh; remove it or read the body from a "
        ".msh file.");
  }
} // namespace meshtie
