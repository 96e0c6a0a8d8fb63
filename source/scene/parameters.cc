#include <deal.II/base/function_parser.h>
#include <deal.II/base/utilities.h>
#include <deal.II/lac/vector.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/parameters.h>

#include <cctype>
#include <cstdlib>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace meshtie
{
  namespace
  {
    Point<3>
    parse_point(const std::string &s)
    {
      const auto v = Utilities::string_to_double(Utilities::split_string_list(s));
      return Point<3>(v[0], v[1], v[2]);
    }

    Tensor<1, 3>
    parse_tensor(const std::string &s)
    {
      return parse_point(s);
    }

    const char *vector_pattern_doc = " Three comma-separated numbers.";

    /** Check that @p expr is a valid FunctionParser expression list. */
    void
    check_expressions(const std::string &expr,
                      const unsigned int n_components,
                      const std::string &where)
    {
      const auto parts = Utilities::split_string_list(expr, ';');
      MESHTIE_REQUIRE(parts.size() == n_components,
                      where + ": found " + std::to_string(parts.size()) +
                        " expression(s) in '" + expr + "', expected " +
                        std::to_string(n_components) +
                        (n_components > 1 ?
                           " separated by semicolons, for example '0; 0; -1'." :
                           "."));
      // the parser prints its own diagnostics; keep them out of the output
      std::ostringstream parser_output;
      std::streambuf *   cerr_buffer = std::cerr.rdbuf(parser_output.rdbuf());
      std::streambuf *   cout_buffer = std::cout.rdbuf(parser_output.rdbuf());
      try
        {
          FunctionParser<3> f(n_components);
          f.initialize("x,y,z", expr, {{"pi", numbers::PI}});
          Vector<double> v(n_components);
          f.vector_value(Point<3>(0.1, 0.2, 0.3), v);
          std::cerr.rdbuf(cerr_buffer);
          std::cout.rdbuf(cout_buffer);
        }
      catch (const ExceptionBase &e)
        {
          std::cerr.rdbuf(cerr_buffer);
          std::cout.rdbuf(cout_buffer);
          std::ostringstream o;
          e.print_info(o);
          throw InputError(where + ": cannot parse the expression '" + expr +
                           "' (variables are x, y, z; the constant pi is "
                           "known). The parser said: " +
                           Utilities::trim(o.str()));
        }
    }
  } // namespace

  std::unique_ptr<FunctionParser<3>>
  make_function(const std::string &expression, const unsigned int n_components, const double h)
  {
    auto f = std::make_unique<FunctionParser<3>>(n_components, 0., h);
    f->initialize("x,y,z", expression, {{"pi", numbers::PI}});
    f->set_formula(AutoDerivativeFunction<3>::FourthOrder);
    return f;
  }

  // ------------------------------------------------------------ Material
  void
  MaterialParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.declare_entry("Young's modulus",
                      "-1",
                      Patterns::Double(),
                      "Young's modulus E of the material, in units of stress "
                      "consistent with lengths and loads (for example Pa with "
                      "m and N, or MPa with mm and N). Required: must be "
                      "positive.");
    prm.declare_entry("Poisson's ratio",
                      "0.3",
                      Patterns::Double(-1, 0.5),
                      "Poisson's ratio nu, dimensionless, -1 < nu < 0.5. "
                      "Values close to 0.5 (nearly incompressible) make the "
                      "displacement formulation lock at low order and its "
                      "stiffness matrix ill-conditioned: see 'Formulation'.");
    prm.declare_entry("Density",
                      "0",
                      Patterns::Double(0),
                      "Mass density, in mass per volume of the consistent "
                      "unit system. Multiplies the gravity acceleration of "
                      "subsection Loads.");
    prm.declare_entry("Formulation",
                      "automatic",
                      Patterns::Selection("automatic|displacement|mixed"),
                      "'displacement': the displacement-only formulation. 'mixed': "
                      "the mixed u-p formulation, with the dilatation of every cell "
                      "projected on polynomials of degree p - 1 (discontinuous "
                      "pressure): free of volumetric locking as nu approaches 0.5. "
                      "The direct solver and the modal analysis eliminate the "
                      "pressure cell by cell; AMG-CG becomes GMRES on the saddle "
                      "point (block triangular: ML on the shear part, the pressure "
                      "mass for the Schur complement), whose iterations do not "
                      "grow with lambda / mu. "
                      "Not available with 'Type = matrix-free'. 'automatic': mixed "
                      "for nu > 0.49, displacement otherwise.");
  }

  void
  MaterialParameters::parse_parameters(ParameterHandler &prm)
  {
    youngs_modulus = prm.get_double("Young's modulus");
    poissons_ratio = prm.get_double("Poisson's ratio");
    density        = prm.get_double("Density");
    const std::string f = prm.get("Formulation");
    formulation = f == "mixed"        ? Formulation::mixed :
                  f == "displacement" ? Formulation::displacement :
                                        Formulation::automatic;
  }

  void
  MaterialParameters::check() const
  {
    MESHTIE_REQUIRE(youngs_modulus > 0,
                    "Material '" + name +
                      "': 'Young's modulus' is " +
                      (youngs_modulus == -1 ? std::string("not set") :
                                              std::to_string(youngs_modulus)) +
                      ", expected a positive number. Set it in subsection "
                      "'Material " +
                      name + "'.");
    MESHTIE_REQUIRE(poissons_ratio < 0.5 && poissons_ratio > -1,
                    "Material '" + name + "': 'Poisson's ratio' is " +
                      std::to_string(poissons_ratio) +
                      ", expected -1 < nu < 0.5 (0.5 is incompressible, "
                      "which a displacement formulation cannot represent).");
  }

  double
  MaterialParameters::lambda() const
  {
    return youngs_modulus * poissons_ratio /
           ((1 + poissons_ratio) * (1 - 2 * poissons_ratio));
  }

  double
  MaterialParameters::mu() const
  {
    return youngs_modulus / (2 * (1 + poissons_ratio));
  }

  bool
  MaterialParameters::mixed() const
  {
    return formulation == Formulation::mixed ||
           (formulation == Formulation::automatic && poissons_ratio > 0.49);
  }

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
    prm.declare_entry("Grading",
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
    prm.declare_entry("Sector angle",
                      "360",
                      Patterns::Double(0, 360),
                      "Tube only: the angle in degrees that the tube spans, from "
                      "the x axis counter-clockwise about z; 360 is the whole tube. "
                      "A sector (with symmetry conditions on its cuts) models a "
                      "part of a symmetric tube.");
    prm.declare_entry("File name",
                      "",
                      Patterns::Anything(),
                      "Gmsh only: path of the .msh file (format 2 or 4), "
                      "relative to the working directory. All cells must be "
                      "hexahedra.");
    prm.declare_entry("Physical volume",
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
    prm.declare_entry("Local refinement",
                      "",
                      Patterns::Anything(),
                      "Cells that touch named boundaries split into 8, 'boundary: "
                      "levels' separated by ';' (a boundary name such as x0 of a box "
                      "or a physical surface of a gmsh file, or a boundary id): "
                      "'x0: 2' refines the cells at x0 twice, after 'Global "
                      "refinements'; neighbours differ by at most one level, with "
                      "the hanging nodes constrained in the one AffineConstraints "
                      "object. Levels 1 to 8.");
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
    source = (s == "box"      ? Source::box :
              s == "cylinder" ? Source::cylinder :
              s == "tube"     ? Source::tube :
                                Source::gmsh);
    lower_corner = parse_point(prm.get("Lower corner"));
    upper_corner = parse_point(prm.get("Upper corner"));
    const auto sub =
      Utilities::string_to_int(Utilities::split_string_list(prm.get("Subdivisions")));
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
    parse_grading(const std::string &               text,
                  const std::array<std::string, 6> &names,
                  const std::string &               shape,
                  const std::string &               where)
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
                          where + ": 'Grading' entry '" + item + "' is not 'face: ratio' (for "
                            "example '" + (names[0].empty() ? names[4] : names[0]) + ": 0.1').");
          const auto it = parts[0].empty() ? names.end() :
                                             std::find(names.begin(), names.end(), parts[0]);
          MESHTIE_REQUIRE(it != names.end(),
                          where + ": 'Grading' names the face '" + parts[0] + "'; " + shape +
                            " can be graded toward " + known + ".");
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
          MESHTIE_REQUIRE(r > 0 && r <= 1 && std::isfinite(r),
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
                       const std::string &          what,
                       const std::string &          where)
    {
      const unsigned int graded = (ratio[2 * d] > 0) + (ratio[2 * d + 1] > 0);
      const unsigned int need   = graded == 2 ? 4 : graded == 1 ? 2 : 1;
      MESHTIE_REQUIRE(n >= need,
                      where + ": 'Grading' shrinks the cells along " + std::string(1, "xyz"[d]) +
                        " toward " + (graded == 2 ? "both faces" : "a face") +
                        ", which needs at least " + std::to_string(need) + " cells along it; " +
                        what + " gives " + std::to_string(n) + ".");
    }

    const std::array<std::string, 6> box_faces = {{"x0", "x1", "y0", "y1", "z0", "z1"}};
    const std::array<std::string, 6> cylinder_faces = {{"x0", "x1", "", "", "", ""}};
    const std::array<std::string, 6> tube_faces = {{"", "", "", "", "bottom", "top"}};

    std::array<double, 6>
    parse_box_grading(const std::string &                text,
                      const std::array<unsigned int, 3> &subdivisions,
                      const std::string &                where)
    {
      const auto ratio = parse_grading(text, box_faces, "a box", where);
      for (unsigned int d = 0; d < 3; ++d)
        check_graded_cells(ratio, d, subdivisions[d], "'Subdivisions'", where);
      return ratio;
    }

    /** @p n sizes that shrink geometrically by the factor @p ratio from the last to the first. */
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
    graded_sizes(const unsigned int n, const double r0, const double r1, const double length)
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
  MeshParameters::axial_positions(const double first, const double last, const unsigned int n) const
  {
    const auto ratio = parse_grading(grading,
                                     source == Source::cylinder ? cylinder_faces : tube_faces,
                                     source == Source::cylinder ? "a cylinder" : "a tube",
                                     "subsection Mesh");
    const unsigned int d = source == Source::cylinder ? 0 : 2;
    check_graded_cells(ratio, d, n, "the mesh (see 'Axial cells')", "subsection Mesh");
    const auto          h = graded_sizes(n, ratio[2 * d], ratio[2 * d + 1], last - first);
    std::vector<double> x = {first};
    for (const double s : h)
      x.push_back(x.back() + s);
    x.back() = last;
    return x;
  }

  std::vector<std::vector<double>>
  MeshParameters::box_step_sizes() const
  {
    const std::array<double, 6> ratio = parse_box_grading(grading, subdivisions, "subsection Mesh");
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
    const auto names = boundary_names();
    std::string known;
    for (const auto &n : names)
      known += (known.empty() ? "" : ", ") + n.first;
    for (const auto &item : Utilities::split_string_list(local_refinement, ';'))
      {
        const auto parts = Utilities::split_string_list(item, ':');
        MESHTIE_REQUIRE(parts.size() == 2,
                        "'Local refinement' entry '" + item + "' is not 'boundary: levels' "
                        "(for example 'x0: 2').");
        types::boundary_id id = numbers::invalid_boundary_id;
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
        MESHTIE_REQUIRE(levels >= 1 && levels <= 8,
                        "'Local refinement' gives the boundary '" + parts[0] + "' " + parts[1] +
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
    MESHTIE_REQUIRE(source != Source::gmsh || grading.empty(),
                    where + ": 'Grading' is for generated meshes (box, cylinder, tube); "
                            "grade a gmsh mesh in gmsh (Transfinite Line ... Using "
                            "Progression) and remove 'Grading'.");
    if (source == Source::cylinder)
      parse_grading(grading, cylinder_faces, "a cylinder", where);
    if (source == Source::tube)
      parse_grading(grading, tube_faces, "a tube", where);
    switch (source)
      {
        case Source::box:
          for (unsigned int d = 0; d < 3; ++d)
            MESHTIE_REQUIRE(upper_corner[d] > lower_corner[d],
                            where +
                              ": 'Upper corner' must exceed 'Lower corner' in "
                              "every coordinate; coordinate " +
                              std::to_string(d) + " does not.");
          parse_box_grading(grading, subdivisions, where);
          break;
        case Source::cylinder:
          MESHTIE_REQUIRE(radius > 0 && length > 0,
                          where + ": 'Radius' and 'Length' must be positive.");
          break;
        case Source::tube:
          MESHTIE_REQUIRE(inner_radius > 0 && outer_radius > inner_radius &&
                            length > 0,
                          where +
                            ": a tube needs 0 < 'Inner radius' < 'Outer "
                            "radius' and a positive 'Length'.");
          MESHTIE_REQUIRE(sector_angle > 0 && sector_angle <= 360,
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
                              "(relative paths start at the working "
                              "directory) and the permissions.");
            physical_volume_tag(body);
            break;
          }
      }
    MESHTIE_REQUIRE(source == Source::gmsh || physical_volume.empty(),
                    where + ": 'Physical volume' is set ('" + physical_volume +
                      "') but 'Source' is not gmsh; remove it or read the body from a "
                      ".msh file.");
  }

  int
  MeshParameters::physical_volume_tag(const std::string &body) const
  {
    if (source != Source::gmsh || physical_volume.empty())
      return -1;
    const auto names = gmsh_physical_names(3);
    const auto it    = names.find(physical_volume);
    if (it != names.end())
      return it->second;
    const bool numeric = physical_volume.find_first_not_of("0123456789") == std::string::npos;
    if (numeric && physical_volume.size() < 10)
      return std::stoi(physical_volume);
    std::string have;
    for (const auto &k : names)
      have += (have.empty() ? "" : ", ") + k.first + " (" + std::to_string(k.second) + ")";
    throw InputError("Body '" + body + "', subsection Mesh, entry 'Physical volume': the gmsh "
                     "file '" + file_name + "' has no physical volume named '" +
                     physical_volume + "'; its physical volumes are " +
                     (have.empty() ? std::string("not named (give a numeric tag)") : have) +
                     ".");
  }

  // ------------------------------------------------------------ Boundary condition
  void
  BoundaryConditionParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.declare_entry(
      "Type",
      "fixed",
      Patterns::Selection("fixed|displacement|traction|force|pressure|normal displacement"),
      "'fixed': all displacement components zero. 'displacement': the "
      "components named in 'Components' follow 'Displacement'. 'traction': "
      "surface force per area 'Traction'. 'force': the total force 'Force' "
      "spread uniformly over the condition's faces (a traction of Force "
      "divided by their area, computed on the body's geometry). 'pressure': normal pressure "
      "'Pressure' (positive pushes into the body). 'normal displacement': "
      "u . n = 0 with n the face normal, tangential motion free (a symmetry "
      "plane or a roller on a face in any orientation); where such faces meet "
      "at an edge every normal there is held.");
    prm.declare_entry("Boundary ids",
                      "",
                      Patterns::Anything(),
                      "Boundary ids (0..254) or boundary names of this body that "
                      "the condition applies to: x0, x1, y0, y1, z0, z1 of a box, "
                      "hull, x0, x1 of a cylinder, inner, outer, bottom, top, "
                      "cut0, cut1 of a tube, the physical surface names of a gmsh "
                      "file (see 'Source' in subsection Mesh). Required.");
    prm.declare_entry("Components",
                      "x, y, z",
                      Patterns::MultipleSelection("x|y|z"),
                      "For 'displacement': which components are prescribed; "
                      "the others stay free (a roller, for example, is "
                      "'displacement' with one component set to 0).");
    prm.declare_entry("Displacement",
                      "0; 0; 0",
                      Patterns::Anything(),
                      "For 'displacement': the three components as "
                      "expressions in x, y, z separated by semicolons, in "
                      "units of length.");
    prm.declare_entry("Traction",
                      "0; 0; 0",
                      Patterns::Anything(),
                      "For 'traction': the surface force per area, three "
                      "expressions in x, y, z separated by semicolons.");
    prm.declare_entry("Force",
                      "0, 0, 0",
                      Patterns::Anything(),
                      "For 'force': the total force on the condition's faces, three "
                      "numbers (units of force).");
    prm.declare_entry("Pressure",
                      "0",
                      Patterns::Anything(),
                      "For 'pressure': an expression in x, y, z, force per "
                      "area acting against the outward normal.");
  }

  void
  BoundaryConditionParameters::parse_parameters(ParameterHandler &prm)
  {
    const std::string t = prm.get("Type");
    type = (t == "fixed"        ? Type::fixed :
            t == "displacement" ? Type::displacement :
            t == "traction"     ? Type::traction :
            t == "force"        ? Type::force :
            t == "pressure"     ? Type::pressure :
                                  Type::normal_displacement);
    boundary_ids.clear();
    boundary_names.clear();
    for (const auto &item : Utilities::split_string_list(prm.get("Boundary ids")))
      {
        const bool number = !item.empty() && item.find_first_not_of("0123456789") == std::string::npos;
        if (!number)
          {
            boundary_names.push_back(item);
            continue;
          }
        const int id = Utilities::string_to_int(item);
        MESHTIE_REQUIRE(id >= 0 && id <= 254,
                        "Subsection 'Boundary condition " + name + "', entry 'Boundary ids': " +
                          item + " is outside 0..254.");
        boundary_ids.push_back(static_cast<types::boundary_id>(id));
      }
    const auto comps = Utilities::split_string_list(prm.get("Components"));
    components       = {{false, false, false}};
    for (const auto &c : comps)
      components[c[0] - 'x'] = true;
    if (type == Type::fixed)
      components = {{true, true, true}};
    displacement = prm.get("Displacement");
    traction     = prm.get("Traction");
    {
      const auto f = Utilities::split_string_list(prm.get("Force"), ',');
      bool       ok = f.size() == 3;
      for (unsigned int d = 0; d < 3 && ok; ++d)
        {
          char *end = nullptr;
          force[d]  = std::strtod(f[d].c_str(), &end);
          ok        = end != f[d].c_str() && *end == '\0' && std::isfinite(force[d]);
        }
      MESHTIE_REQUIRE(type != Type::force || ok,
                      "Subsection 'Boundary condition " + name + "', entry 'Force': '" +
                        prm.get("Force") +
                        "' is not three finite numbers separated by commas (the total "
                        "force, for example '0, 0, -1000').");
    }
    pressure     = prm.get("Pressure");
  }

  void
  BoundaryConditionParameters::check(const std::string &body) const
  {
    const std::string where =
      "Body '" + body + "', subsection 'Boundary condition " + name + "'";
    MESHTIE_REQUIRE(!boundary_ids.empty(),
                    where +
                      ": 'Boundary ids' is empty. Name the boundary ids this "
                      "condition applies to.");
    if (type == Type::displacement)
      {
        MESHTIE_REQUIRE(components[0] || components[1] || components[2],
                        where + ": 'Components' names no component.");
        check_expressions(displacement, 3, where + ", entry 'Displacement'");
      }
    if (type == Type::traction)
      check_expressions(traction, 3, where + ", entry 'Traction'");
    if (type == Type::pressure)
      check_expressions(pressure, 1, where + ", entry 'Pressure'");
  }

  // ------------------------------------------------------------ Body
  void
  BodyParameters::declare_parameters(ParameterHandler &              prm,
                                     const std::vector<std::string> &bc_names)
  {
    prm.declare_entry("Material",
                      "",
                      Patterns::Anything(),
                      "Name of the material of this body, one of the names "
                      "in the top-level list 'Materials'. Required.");
    prm.declare_entry("Polynomial degree",
                      "2",
                      Patterns::Integer(1, 8),
                      "Spectral element order p: FE_Q on Gauss-Lobatto "
                      "points, with (p+1)^3 nodes per cell. Stiffness "
                      "integration uses p+1 Gauss points per direction.");
    prm.declare_entry("Mapping degree",
                      "0",
                      Patterns::Integer(0, 8),
                      "Polynomial degree of the geometry mapping (MappingQ); "
                      "curved boundaries are followed at this order. 0 means "
                      "isoparametric (the polynomial degree).");
    prm.declare_entry("Boundary conditions",
                      "",
                      Patterns::List(Patterns::Anything()),
                      "Names of this body's boundary conditions; each name "
                      "gets a subsection 'Boundary condition <name>'. Faces "
                      "not named are traction free.");
    prm.declare_entry("Body force",
                      "0; 0; 0",
                      Patterns::Anything(),
                      "Force per volume acting on this body, three "
                      "expressions in x, y, z separated by semicolons (in "
                      "addition to density times gravity).");
    MeshParameters::declare_parameters(prm);
    TransformParameters::declare_parameters(prm);
    for (const auto &bc : bc_names)
      {
        prm.enter_subsection("Boundary condition " + bc);
        BoundaryConditionParameters::declare_parameters(prm);
        prm.leave_subsection();
      }
  }

  void
  BodyParameters::parse_parameters(ParameterHandler &prm)
  {
    material       = prm.get("Material");
    fe_degree      = prm.get_integer("Polynomial degree");
    mapping_degree = prm.get_integer("Mapping degree");
    body_force     = prm.get("Body force");
    mesh.parse_parameters(prm);
    transform.parse_parameters(prm);
    boundary_conditions.clear();
    for (const auto &bc : Utilities::split_string_list(prm.get("Boundary conditions")))
      {
        BoundaryConditionParameters p;
        p.name = bc;
        prm.enter_subsection("Boundary condition " + bc);
        p.parse_parameters(prm);
        prm.leave_subsection();
        boundary_conditions.push_back(p);
      }
    // boundary names: resolved against the mesh's names here, so that
    // --validate checks them too
    bool any_name = false;
    for (const auto &bc : boundary_conditions)
      any_name = any_name || !bc.boundary_names.empty();
    // (a gmsh file's names are read from its header only when asked for)
    const auto names = any_name ? mesh.boundary_names() : std::map<std::string, types::boundary_id>();
    for (auto &bc : boundary_conditions)
      for (const auto &n : bc.boundary_names)
        {
          const auto it = names.find(n);
          if (it == names.end())
            {
              std::string have;
              for (const auto &k : names)
                have += (have.empty() ? "" : ", ") + k.first + " (" + std::to_string(k.second) + ")";
              throw InputError("Body '" + name + "', subsection 'Boundary condition " + bc.name +
                               "', entry 'Boundary ids': the mesh has no boundary named '" + n +
                               "'; its names are " + (have.empty() ? std::string("none") : have) +
                               ". Use one of them or a numeric id.");
            }
          bc.boundary_ids.push_back(it->second);
        }
  }

  std::map<std::string, types::boundary_id>
  MeshParameters::boundary_names() const
  {
    switch (source)
      {
        case Source::box:
          return {{"x0", 0}, {"x1", 1}, {"y0", 2}, {"y1", 3}, {"z0", 4}, {"z1", 5}};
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
    // $PhysicalNames (formats 2.2 and 4.1): "dim tag \"name\"" per line, before $Nodes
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
              const auto a = line.find('"'), b = line.rfind('"');
              if (dim == wanted_dim && a != std::string::npos && b > a)
                n[line.substr(a + 1, b - a - 1)] = tag;
            }
          break;
        }
      else if (Utilities::trim(line) == "$Nodes")
        break;
    return n;
  }

  void
  BodyParameters::check() const
  {
    mesh.check(name);
    transform.check(name);
    check_expressions(body_force, 3, "Body '" + name + "', entry 'Body force'");
    std::set<types::boundary_id> seen;
    for (const auto &bc : boundary_conditions)
      {
        bc.check(name);
        for (const auto id : bc.boundary_ids)
          {
            for (const auto &other : boundary_conditions)
              if (&other != &bc &&
                  std::find(other.boundary_ids.begin(),
                            other.boundary_ids.end(),
                            id) != other.boundary_ids.end())
                throw InputError(
                  "Body '" + name + "': boundary id " + std::to_string(id) +
                  " has two conditions, '" + bc.name + "' and '" + other.name +
                  "'. Every boundary id may carry one condition only; to "
                  "combine a prescribed component with a load, split the "
                  "boundary into two ids.");
            MESHTIE_REQUIRE(seen.insert(id).second,
                            "Body '" + name + "', condition '" + bc.name +
                              "': boundary id " + std::to_string(id) +
                              " is listed twice in 'Boundary ids'.");
          }
      }
  }

  // ------------------------------------------------------------ Verification
  void
  VerificationParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Verification");
    prm.declare_entry("Exact displacement",
                      "",
                      Patterns::Anything(),
                      "The exact displacement field if it is known (patch "
                      "tests, manufactured solutions): three expressions in "
                      "x, y, z separated by semicolons. The run then reports "
                      "relative L2, energy-norm and stress errors. Empty: no "
                      "exact answer.");
    prm.declare_entry("Frame",
                      "",
                      Patterns::Anything(),
                      "Empty: 'Exact displacement', the 'Probe points' of subsection "
                      "Output and 'Reference probe displacements' are in scene "
                      "coordinates. A body's name: they are written in the frame of "
                      "that body's mesh as generated or read, before its Transform; "
                      "meshtie moves the points and turns (and scales) the vectors "
                      "with that Transform, so one exact answer serves a scene "
                      "wherever it sits.");
    prm.declare_entry("Maximum relative stress error",
                      "0",
                      Patterns::Double(0),
                      "If positive, the run fails when the relative L2 error of the "
                      "stress (against the exact displacement's gradient) of the "
                      "last cycle exceeds it.");
    prm.declare_entry("Maximum relative L2 error",
                      "0",
                      Patterns::Double(0),
                      "If positive, the run fails (non-zero exit) when the "
                      "relative L2 displacement error of the last cycle "
                      "exceeds it.");
    prm.declare_entry("Maximum relative energy error",
                      "0",
                      Patterns::Double(0),
                      "If positive, the run fails when the relative "
                      "energy-norm error of the last cycle exceeds it.");
    prm.declare_entry("Refinement cycles",
                      "1",
                      Patterns::Integer(1, 8),
                      "Solve the scene this many times, each time with one "
                      "more global refinement of every body, and print a "
                      "convergence table (errors and rates).");
    prm.declare_entry("Expected L2 rate",
                      "0",
                      Patterns::Double(0),
                      "If positive, the run fails when an observed L2 "
                      "convergence rate between the last two cycles is "
                      "further than 'Rate tolerance' from it.");
    prm.declare_entry("Expected energy rate",
                      "0",
                      Patterns::Double(0),
                      "As 'Expected L2 rate', for the energy norm.");
    prm.declare_entry("Rate tolerance",
                      "0.2",
                      Patterns::Double(0),
                      "Accepted deviation of the observed from the expected "
                      "rates.");
    prm.declare_entry("Reference probe displacements",
                      "",
                      Patterns::Anything(),
                      "Known displacements at the 'Probe points' of subsection "
                      "Output (for example from beam theory), one vector of "
                      "three comma-separated numbers per probe, separated by "
                      "semicolons. The run fails when the computed "
                      "displacement of the last cycle differs from it by more "
                      "than 'Reference tolerance' times its length.");
    prm.declare_entry("Reference tolerance",
                      "0.01",
                      Patterns::Double(0),
                      "Relative tolerance of the probe reference check.");
    prm.declare_entry("Reference frequencies",
                      "",
                      Patterns::List(Patterns::Double(0)),
                      "Modal analysis: known frequencies in Hz of modes 1, 2, ... (beam "
                      "theory, a conformal single-body model); 0 marks a rigid-body mode. "
                      "The run fails when a computed frequency deviates by more than "
                      "'Frequency tolerance' (relative), or a mode marked 0 is not a "
                      "rigid-body mode.");
    prm.declare_entry("Frequency tolerance",
                      "0.005",
                      Patterns::Double(0),
                      "Relative tolerance of the reference frequency check.");
    prm.declare_entry("Exact volume",
                      "0",
                      Patterns::Double(0),
                      "If positive, the volume of the assembly (the sum over the "
                      "bodies, on their geometry mappings) is compared with it and "
                      "the run fails when the relative deviation of the last cycle "
                      "exceeds 'Volume tolerance': a check of curved geometry "
                      "(second-order gmsh meshes, manifolds, mapping degree).");
    prm.declare_entry("Volume tolerance",
                      "1e-6",
                      Patterns::Double(0),
                      "Largest relative deviation of the volume from 'Exact volume'.");
    prm.declare_entry("Maximum solver iterations",
                      "0",
                      Patterns::Integer(0),
                      "Static analysis with an iterative solver: the run fails when "
                      "the solver needs more iterations than this (a bound, not a "
                      "count: iteration counts change with the processor and the "
                      "BLAS kernel). In test mode the solver line then says "
                      "'iterations within N' instead of the count. 0: no bound.");
    prm.declare_entry("Compare matrix-free operator",
                      "false",
                      Patterns::Bool(),
                      "With the assembled stiffness matrix: also set up the "
                      "matrix-free operator and compare K v of both for a fixed "
                      "vector v (constraints eliminated); the run fails when they "
                      "differ by more than 1e-12 relative.");
    prm.leave_subsection();
  }

  void
  VerificationParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Verification");
    exact_displacement   = prm.get("Exact displacement");
    frame                = Utilities::trim(prm.get("Frame"));
    max_stress_error     = prm.get_double("Maximum relative stress error");
    max_l2_error         = prm.get_double("Maximum relative L2 error");
    max_energy_error     = prm.get_double("Maximum relative energy error");
    refinement_cycles    = prm.get_integer("Refinement cycles");
    expected_l2_rate     = prm.get_double("Expected L2 rate");
    expected_energy_rate = prm.get_double("Expected energy rate");
    rate_tolerance       = prm.get_double("Rate tolerance");
    probe_tolerance      = prm.get_double("Reference tolerance");
    reference_frequencies =
      Utilities::string_to_double(Utilities::split_string_list(prm.get("Reference frequencies")));
    frequency_tolerance = prm.get_double("Frequency tolerance");
    max_solver_iterations = prm.get_integer("Maximum solver iterations");
    compare_matrix_free   = prm.get_bool("Compare matrix-free operator");
    exact_volume          = prm.get_double("Exact volume");
    volume_tolerance      = prm.get_double("Volume tolerance");
    probe_references.clear();
    for (const auto &p :
         Utilities::split_string_list(prm.get("Reference probe displacements"), ';'))
      {
        const auto c = Utilities::split_string_list(p);
        MESHTIE_REQUIRE(c.size() == 3,
                        "Subsection Verification, entry 'Reference probe "
                        "displacements': '" + p + "' is not three comma-separated "
                        "numbers.");
        const auto v = Utilities::string_to_double(c);
        probe_references.push_back(Point<3>(v[0], v[1], v[2]));
      }
    prm.leave_subsection();
  }

  void
  VerificationParameters::check() const
  {
    if (!exact_displacement.empty())
      check_expressions(exact_displacement,
                        3,
                        "Subsection Verification, entry 'Exact displacement'");
    MESHTIE_REQUIRE((max_l2_error == 0 && max_energy_error == 0 && max_stress_error == 0 &&
                     expected_l2_rate == 0 && expected_energy_rate == 0) ||
                      !exact_displacement.empty(),
                    "Subsection Verification: error limits or expected rates "
                    "are set but 'Exact displacement' is empty; give the "
                    "exact field or remove the limits.");
    MESHTIE_REQUIRE((expected_l2_rate == 0 && expected_energy_rate == 0) ||
                      refinement_cycles >= 2,
                    "Subsection Verification: expected rates need "
                    "'Refinement cycles' of at least 2.");
  }

  // ------------------------------------------------------------ Parameters
  namespace
  {
    /**
     * What ParameterHandler lets pass silently: an entry set twice in the same
     * subsection (the last one wins), a subsection opened twice at the same
     * place, an include that includes itself, a byte-order mark. Follows
     * 'include' lines (relative to the working directory, then to the
     * including file's folder).
     */
    void
    check_file_structure(const std::string &                                    filename,
                         std::vector<std::string> &                             stack,
                         std::vector<std::string> &                             path,
                         std::map<std::string, std::string> &                   entries,
                         std::map<std::string, std::string> &                   subsections)
    {
      std::ifstream in(filename);
      MESHTIE_REQUIRE(in.good(), "cannot open the parameter file '" + filename +
                                   "'. Check its path and permissions.");
      stack.push_back(filename);
      std::string  line, logical;
      unsigned int number = 0, start = 0;
      while (std::getline(in, line))
        {
          ++number;
          if (number == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
            throw InputError("'" + filename +
                             "' starts with a UTF-8 byte-order mark, which the parameter "
                             "reader does not accept. Save the file as UTF-8 without BOM.");
          if (logical.empty())
            start = number;
          // comments end a line; a trailing backslash continues it
          const auto hash = line.find('#');
          if (hash != std::string::npos)
            line.erase(hash);
          std::string t = Utilities::trim(line);
          if (!t.empty() && t.back() == '\\')
            {
              logical += t.substr(0, t.size() - 1) + " ";
              continue;
            }
          t       = Utilities::trim(logical + t);
          logical = "";
          if (t.empty())
            continue;
          const std::string where = "'" + filename + "' line " + std::to_string(start);
          std::string       joined;
          for (const auto &p : path)
            joined += "/" + p;
          auto word_is = [&t](const std::string &w) {
            return t.compare(0, w.size(), w) == 0 &&
                   (t.size() == w.size() || std::isspace(static_cast<unsigned char>(t[w.size()])));
          };
          if (word_is("subsection"))
            {
              const std::string name = Utilities::trim(t.substr(10));
              const std::string key  = joined + "/" + name;
              const auto        seen = subsections.find(key);
              if (seen != subsections.end())
                throw InputError(where + ": subsection '" + name + "' is opened a second time "
                                 "at the same place (first at " + seen->second +
                                 "); give each subsection once, with all its entries.");
              subsections[key] = where;
              path.push_back(name);
            }
          else if (t == "end")
            {
              if (!path.empty())
                path.pop_back();
            }
          else if (word_is("set"))
            {
              const auto        eq   = t.find('=');
              const std::string name = Utilities::trim(t.substr(3, eq == std::string::npos ? std::string::npos : eq - 3));
              std::string       norm;
              for (const char c : name)
                if (!std::isspace(static_cast<unsigned char>(c)) || (!norm.empty() && norm.back() != ' '))
                  norm += std::isspace(static_cast<unsigned char>(c)) ? ' ' : c;
              const std::string key  = joined + "/" + norm;
              const auto        seen = entries.find(key);
              if (seen != entries.end())
                throw InputError(where + ": entry '" + norm + "'" +
                                 (joined.empty() ? std::string(" (top level)") :
                                                   " of subsection '" + joined.substr(1) + "'") +
                                 " is set a second time (first at " + seen->second +
                                 "); only the last would count. Remove one of them.");
              entries[key] = where;
            }
          else if (word_is("include"))
            {
              std::string target = Utilities::trim(t.substr(7));
              if (!std::ifstream(target).good())
                {
                  const auto slash = filename.find_last_of('/');
                  if (slash != std::string::npos)
                    target = filename.substr(0, slash + 1) + target;
                }
              for (const auto &f : stack)
                if (f == target)
                  {
                    std::string chain;
                    for (const auto &g : stack)
                      chain += g + " -> ";
                    throw InputError(where + ": 'include " + target +
                                     "' closes a cycle of includes (" + chain + target +
                                     "). Remove the include that leads back.");
                  }
              MESHTIE_REQUIRE(stack.size() < 32,
                              where + ": includes nested more than 32 deep.");
              check_file_structure(target, stack, path, entries, subsections);
            }
        }
      stack.pop_back();
    }
  } // namespace

  void
  Parameters::declare_parameters(ParameterHandler &                           prm,
                                 const std::vector<std::string> &             materials,
                                 const std::vector<std::string> &             bodies,
                                 const std::vector<std::vector<std::string>> &bcs)
  {
    prm.declare_entry("Bodies",
                      "",
                      Patterns::List(Patterns::Anything()),
                      "Names of the bodies (parts) of the assembly; each gets "
                      "a subsection 'Body <name>' with its own mesh, order "
                      "and material. Required.");
    prm.declare_entry("Bodies from file",
                      "",
                      Patterns::Anything(),
                      "A gmsh file of an assembly: every named physical volume "
                      "becomes a body of that name (after those of 'Bodies'), "
                      "reading its own volume of the file ('Source = gmsh', "
                      "'Physical volume = <name>'); 'Body defaults' gives their "
                      "material and order, a 'subsection Body <name>' anything "
                      "else (boundary conditions, Transform).");
    prm.enter_subsection("Body defaults");
    prm.declare_entry("Material",
                      "",
                      Patterns::Anything(),
                      "The material of every body that does not name one (empty: "
                      "the only material if 'Materials' lists one).");
    prm.declare_entry("Polynomial degree",
                      "",
                      Patterns::Anything(),
                      "The polynomial degree of every body that does not set one "
                      "(empty: the bodies' default, 2).");
    prm.leave_subsection();
    prm.declare_entry("Materials",
                      "",
                      Patterns::List(Patterns::Anything()),
                      "Names of the materials; each gets a subsection "
                      "'Material <name>'.");
    prm.declare_entry("Analysis",
                      "static",
                      Patterns::MultipleSelection("static|modal"),
                      "'static': displacements under the loads. 'modal': natural "
                      "frequencies and mode shapes (loads are ignored; prescribed "
                      "displacements act as supports, with zero value). "
                      "'static, modal': both in one run, sharing the meshes, the "
                      "ties, the constraints and the stiffness matrix (the static "
                      "analysis first; the supports must then hold every body). Only "
                      "a modal analysis assembles a mass matrix.");
    prm.declare_entry("Test mode",
                      "false",
                      Patterns::Bool(),
                      "For regression tests: no banner, timings, memory "
                      "figures or graphics; no solver iteration counts or "
                      "residuals (they change with the processor and the BLAS "
                      "kernel: the run checks them against the tolerance and "
                      "'Maximum solver iterations' and prints a fixed word); "
                      "round-off-level figures printed as bounds.");
    for (const auto &m : materials)
      {
        prm.enter_subsection("Material " + m);
        MaterialParameters::declare_parameters(prm);
        prm.leave_subsection();
      }
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        prm.enter_subsection("Body " + bodies[b]);
        BodyParameters::declare_parameters(prm, bcs[b]);
        prm.leave_subsection();
      }
    prm.enter_subsection("Loads");
    prm.declare_entry("Gravity",
                      "0, 0, 0",
                      Patterns::List(Patterns::Double(), 3, 3),
                      "Acceleration of gravity, in length per time squared; "
                      "each body feels density times this vector per "
                      "volume.");
    prm.leave_subsection();
    ContactParameters::declare_parameters(prm);
    ModalParameters::declare_parameters(prm);
    SolverParameters::declare_parameters(prm);
    OutputParameters::declare_parameters(prm);
    VerificationParameters::declare_parameters(prm);
  }

  namespace
  {
    std::vector<std::string>
    names_of(const std::string &list, const std::string &entry)
    {
      auto names = Utilities::split_string_list(list);
      std::set<std::string> seen;
      for (const auto &n : names)
        {
          MESHTIE_REQUIRE(!n.empty(), "Entry '" + entry + "' has an empty name.");
          MESHTIE_REQUIRE(seen.insert(n).second,
                          "Entry '" + entry + "' lists the name '" + n +
                            "' twice; names must be unique.");
        }
      return names;
    }

    /** Turn a deal.II exception into the text of its message only. */
    std::string
    message_of(const ExceptionBase &e)
    {
      std::ostringstream o;
      e.print_info(o);
      std::string s = o.str();
      while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
        s.pop_back();
      while (!s.empty() && (s.front() == '\n' || s.front() == ' '))
        s.erase(s.begin());
      return s;
    }
  } // namespace

  void
  Parameters::read(const std::string &filename, ParameterHandler &prm)
  {
    input_file = filename;
    try
      {
        {
          std::ifstream in(filename);
          MESHTIE_REQUIRE(in.good(),
                          "cannot open the parameter file '" + filename +
                            "'. Check its path and permissions.");
          std::vector<std::string>           stack, path;
          std::map<std::string, std::string> entries, subsections;
          check_file_structure(filename, stack, path, entries, subsections);
        }
        // Pre-scan 1: the names of materials and bodies.
        std::vector<std::string> material_names, body_names;
        std::string              assembly_file, default_material, default_degree;
        {
          ParameterHandler scan;
          scan.declare_entry("Bodies", "", Patterns::Anything());
          scan.declare_entry("Bodies from file", "", Patterns::Anything());
          scan.declare_entry("Materials", "", Patterns::Anything());
          scan.enter_subsection("Body defaults");
          scan.declare_entry("Material", "", Patterns::Anything());
          scan.declare_entry("Polynomial degree", "", Patterns::Anything());
          scan.leave_subsection();
          scan.parse_input(filename, "", true);
          body_names     = names_of(scan.get("Bodies"), "Bodies");
          material_names = names_of(scan.get("Materials"), "Materials");
          assembly_file  = Utilities::trim(scan.get("Bodies from file"));
          scan.enter_subsection("Body defaults");
          default_material = Utilities::trim(scan.get("Material"));
          default_degree   = Utilities::trim(scan.get("Polynomial degree"));
          scan.leave_subsection();
          if (default_material.empty() && material_names.size() == 1)
            default_material = material_names[0];
        }
        // the named physical volumes of 'Bodies from file', in the order of their tags
        std::vector<std::string> file_bodies;
        if (!assembly_file.empty())
          {
            MESHTIE_REQUIRE(std::ifstream(assembly_file).good(),
                            "cannot open the gmsh file '" + assembly_file +
                              "' of the top-level entry 'Bodies from file'. Check the path "
                              "(relative to the directory meshtie runs in).");
            MeshParameters m;
            m.file_name = assembly_file;
            std::vector<std::pair<int, std::string>> by_tag;
            for (const auto &n : m.gmsh_physical_names(3))
              by_tag.emplace_back(n.second, n.first);
            std::sort(by_tag.begin(), by_tag.end());
            MESHTIE_REQUIRE(!by_tag.empty(),
                            "the gmsh file '" + assembly_file + "' of 'Bodies from file' has no "
                            "named physical volumes; name the parts in gmsh "
                            "(Physical Volume(\"bracket\") = {...};) or list the bodies in "
                            "'Bodies' with their own meshes.");
            for (const auto &t : by_tag)
              {
                MESHTIE_REQUIRE(std::find(body_names.begin(), body_names.end(), t.second) ==
                                  body_names.end(),
                                "the body '" + t.second + "' is listed in 'Bodies' and is a "
                                "physical volume of 'Bodies from file' = '" + assembly_file +
                                "'; remove it from 'Bodies' (its subsection 'Body " +
                                t.second + "' still applies).");
                body_names.push_back(t.second);
                file_bodies.push_back(t.second);
              }
          }
        MESHTIE_REQUIRE(!body_names.empty(),
                        "the top-level entry 'Bodies' is empty or missing. "
                        "Name at least one body, e.g. 'set Bodies = beam', "
                        "and describe it in 'subsection Body beam'.");
        // Pre-scan 2: the names of each body's boundary conditions.
        std::vector<std::vector<std::string>> bc_names(body_names.size());
        {
          ParameterHandler scan;
          for (const auto &b : body_names)
            {
              scan.enter_subsection("Body " + b);
              scan.declare_entry("Boundary conditions", "", Patterns::Anything());
              scan.leave_subsection();
            }
          scan.parse_input(filename, "", true);
          for (unsigned int i = 0; i < body_names.size(); ++i)
            {
              scan.enter_subsection("Body " + body_names[i]);
              bc_names[i] = names_of(scan.get("Boundary conditions"),
                                     "Body " + body_names[i] +
                                       "/Boundary conditions");
              scan.leave_subsection();
            }
        }

        declare_parameters(prm, material_names, body_names, bc_names);
        // defaults of the bodies, before the file's own values
        for (const auto &b : body_names)
          {
            prm.enter_subsection("Body " + b);
            if (!default_material.empty())
              prm.set("Material", default_material);
            if (!default_degree.empty())
              {
                MESHTIE_REQUIRE(Patterns::Integer(1, 8).match(default_degree),
                                "Subsection Body defaults, entry 'Polynomial degree': '" +
                                  default_degree + "' is not an integer from 1 to 8.");
                prm.set("Polynomial degree", default_degree);
              }
            if (std::find(file_bodies.begin(), file_bodies.end(), b) != file_bodies.end())
              {
                prm.enter_subsection("Mesh");
                prm.set("Source", "gmsh");
                prm.set("File name", assembly_file);
                prm.set("Physical volume", b);
                prm.leave_subsection();
              }
            prm.leave_subsection();
          }
        prm.parse_input(filename, "", false, true);

        test_mode = prm.get_bool("Test mode");
        materials.clear();
        for (const auto &m : material_names)
          {
            MaterialParameters mp;
            mp.name = m;
            prm.enter_subsection("Material " + m);
            mp.parse_parameters(prm);
            prm.leave_subsection();
            materials.push_back(mp);
          }
        bodies.clear();
        for (const auto &b : body_names)
          {
            BodyParameters bp;
            bp.name = b;
            prm.enter_subsection("Body " + b);
            bp.parse_parameters(prm);
            prm.leave_subsection();
            bodies.push_back(bp);
          }
        prm.enter_subsection("Loads");
        gravity = parse_tensor(prm.get("Gravity"));
        prm.leave_subsection();
        contact.parse_parameters(prm);
        {
          const auto a = Utilities::split_string_list(prm.get("Analysis"));
          statics      = std::count(a.begin(), a.end(), "static") > 0;
          modal        = std::count(a.begin(), a.end(), "modal") > 0;
          MESHTIE_REQUIRE(statics || modal,
                          "Entry 'Analysis' is empty; give 'static', 'modal' or "
                          "'static, modal'.");
        }
        modes.parse_parameters(prm);
        solver.parse_parameters(prm);
        if (test_mode)
          solver.progress_interval = 0; // timing-dependent lines
        output.parse_parameters(prm);
        verification.parse_parameters(prm);
        resolve_names();
        check();
        map_verification_to_scene();
      }
    catch (const InputError &e)
      {
        throw InputError("in parameter file '" + filename + "': " + e.what());
      }
    catch (const ExceptionBase &e)
      {
        throw InputError("in parameter file '" + filename + "': " +
                         message_of(e));
      }
  }

  const MaterialParameters &
  Parameters::material_of(const BodyParameters &body) const
  {
    for (const auto &m : materials)
      if (m.name == body.material)
        return m;
    throw InputError("Body '" + body.name + "' refers to an unknown material.");
  }

  void
  Parameters::resolve_names()
  {
    for (const auto &named : contact.surface_names)
      for (const auto &b : bodies)
        if (b.name == named.first)
          {
            const auto names = b.mesh.boundary_names();
            for (const auto &n : named.second)
              {
                const auto it = names.find(n);
                std::string have;
                for (const auto &k : names)
                  have += (have.empty() ? "" : ", ") + k.first;
                MESHTIE_REQUIRE(it != names.end(),
                                "Subsection Contact, entry 'Contact surfaces': body '" +
                                  b.name + "' has no boundary named '" + n + "'; its names are " +
                                  (have.empty() ? std::string("none") : have) + ".");
                contact.surfaces[b.name].push_back(it->second);
              }
          }
    // a name given for a body that does not exist: check() names it
    for (const auto &named : contact.surface_names)
      contact.surfaces[named.first];
  }

  void
  Parameters::check() const
  {
    for (const auto &m : materials)
      m.check();
    for (const auto &b : bodies)
      {
        std::string known;
        for (const auto &m : materials)
          known += (known.empty() ? "" : ", ") + m.name;
        MESHTIE_REQUIRE(!b.material.empty(),
                        "Body '" + b.name +
                          "' has no material. Set 'Material' in subsection "
                          "'Body " +
                          b.name + "' to one of: " +
                          (known.empty() ? std::string("(none declared; add "
                                                       "'set Materials = "
                                                       "...')") :
                                           known) +
                          ".");
        bool found = false;
        for (const auto &m : materials)
          found = found || (m.name == b.material);
        MESHTIE_REQUIRE(found,
                        "Body '" + b.name + "': 'Material' is '" + b.material +
                          "', which is not in the list 'Materials' (" + known +
                          "). Add it to 'Materials' and describe it in "
                          "subsection 'Material " +
                          b.material + "'.");
        b.check();
      }
    // one gmsh file feeding several bodies: each takes its own physical volume
    for (unsigned int i = 0; i < bodies.size(); ++i)
      for (unsigned int j = i + 1; j < bodies.size(); ++j)
        {
          const MeshParameters &a = bodies[i].mesh, &b = bodies[j].mesh;
          if (a.source != MeshParameters::Source::gmsh || b.source != MeshParameters::Source::gmsh)
            continue;
          std::error_code ec1, ec2;
          const auto      pa = std::filesystem::weakly_canonical(a.file_name, ec1);
          const auto      pb = std::filesystem::weakly_canonical(b.file_name, ec2);
          if (ec1 || ec2 || pa != pb)
            continue;
          MESHTIE_REQUIRE(!a.physical_volume.empty() && !b.physical_volume.empty(),
                          "Bodies '" + bodies[i].name + "' and '" + bodies[j].name +
                            "' are both read from the gmsh file '" + a.file_name +
                            "' and " +
                            (a.physical_volume.empty() && b.physical_volume.empty() ?
                               std::string("neither selects") :
                               "'" + (a.physical_volume.empty() ? bodies[i].name : bodies[j].name) +
                                 "' does not select") +
                            " a 'Physical volume' (subsection Mesh): every cell would be there "
                            "twice. Give each body the physical volume (name or tag) of its part.");
          MESHTIE_REQUIRE(a.physical_volume_tag(bodies[i].name) !=
                            b.physical_volume_tag(bodies[j].name),
                          "Bodies '" + bodies[i].name + "' and '" + bodies[j].name +
                            "' both select the physical volume '" + a.physical_volume +
                            "' of the gmsh file '" + a.file_name +
                            "': every cell of it would be there twice. Give each body its "
                            "own part.");
        }
    verification.check();
    for (const auto &list : {contact.pairs, contact.excluded})
      for (const auto &pair : list)
        for (const auto &name : {pair.first, pair.second})
          {
            bool found = false;
            for (const auto &b : bodies)
              found = found || b.name == name;
            MESHTIE_REQUIRE(found,
                            "Subsection Contact: the pair '" + pair.first + ":" +
                              pair.second + "' names the body '" + name +
                              "', which is not in the list 'Bodies'.");
          }
    for (const auto &pm : contact.pair_methods)
      for (const auto &name : {pm.first.first, pm.first.second})
        {
          bool found = false;
          for (const auto &b : bodies)
            found = found || b.name == name;
          MESHTIE_REQUIRE(found,
                          "Subsection Contact, entry 'Pair tie methods': the pair '" +
                            pm.first.first + ":" + pm.first.second + "' names the body '" +
                            name + "', which is not in the list 'Bodies'.");
        }
    if (gravity.norm() > 0)
      for (const auto &b : bodies)
        MESHTIE_REQUIRE(material_of(b).density > 0,
                        "Subsection Loads: 'Gravity' is set, but material '" + b.material +
                          "' of body '" + b.name +
                          "' has no 'Density' (0), so gravity would load it with nothing. Set "
                          "'Density' in subsection 'Material " + b.material + "'.");
    if (modal)
      for (const auto &m : materials)
        MESHTIE_REQUIRE(m.density > 0,
                        "Material '" + m.name + "': 'Density' is " + std::to_string(m.density) +
                          ", but a modal analysis needs a positive density. Set "
                          "'Density' in subsection 'Material " + m.name + "'.");
    MESHTIE_REQUIRE(solver.type != SolverParameters::Type::matrix_free ||
                      solver.preconditioner != SolverParameters::Preconditioner::stiffness,
                    "Subsection Solver: 'Type = matrix-free' stores no stiffness matrix, "
                    "so ML's AMG cannot be built on it ('Preconditioner = stiffness "
                    "matrix'). Set 'Preconditioner = low-order refined' or 'automatic', "
                    "or 'Type = AMG-CG'.");
    MESHTIE_REQUIRE(solver.preconditioner != SolverParameters::Preconditioner::p_multigrid ||
                      solver.type == SolverParameters::Type::matrix_free ||
                      solver.type == SolverParameters::Type::automatic,
                    "Subsection Solver: 'Preconditioner = p-multigrid' smooths on the "
                    "matrix-free operator, so it needs 'Type = matrix-free' or "
                    "'automatic' (found 'Type = " +
                      std::string(solver.type == SolverParameters::Type::direct ? "direct" :
                                                                                  "AMG-CG") +
                      "'). Use 'Preconditioner = low-order refined' or 'automatic' otherwise.");
    for (const auto &b : bodies)
      if (material_of(b).mixed())
        {
          const std::string what =
            solver.type == SolverParameters::Type::matrix_free ? "'Type = matrix-free'" :
            modal && modes.inner_solver == "matrix-free" ?
                                                                 "'Inner solver = matrix-free' (subsection 'Modal analysis')" :
            solver.preconditioner == SolverParameters::Preconditioner::p_multigrid ?
                                                                 "'Preconditioner = p-multigrid'" :
            verification.compare_matrix_free ?
              "'Compare matrix-free operator' (subsection Verification)" :
              "";
          MESHTIE_REQUIRE(what.empty(),
                          "Material '" + b.material + "' of body '" + b.name +
                            "' uses the mixed u-p formulation (" +
                            (material_of(b).formulation == MaterialParameters::Formulation::mixed ?
                               std::string("'Formulation = mixed'") :
                               "nu = " + num(material_of(b).poissons_ratio) +
                                 " > 0.49 with 'Formulation = automatic'") +
                            "), which the matrix-free operator does not have, and the run "
                            "asks for " + what + ". Set 'Type = automatic' (or AMG-CG, or "
                            "direct) and 'Preconditioner = automatic' in subsection Solver" +
                            (modal ? std::string(", 'Inner solver = auto' (or direct, or "
                                                 "AMG-CG) for the modes,") :
                                     std::string()) +
                            " and leave 'Compare matrix-free operator' off, or set 'Formulation = "
                            "displacement' in subsection 'Material " + b.material +
                            "' (which locks and is badly conditioned as nu approaches 0.5).");
        }
    MESHTIE_REQUIRE(!modal || modes.method != "LOBPCG" || modes.inner_solver != "direct",
                    "Subsection 'Modal analysis': 'Eigen-solver = LOBPCG' iterates with a "
                    "preconditioner of K - sigma M, and 'Inner solver = direct' gives none. "
                    "Set 'Inner solver = matrix-free' or 'AMG-CG' (or 'auto' above 3e5 DoFs), "
                    "or 'Eigen-solver = Krylov-Schur'.");
    MESHTIE_REQUIRE(!modal || verification.refinement_cycles == 1,
                    "Subsection Verification: 'Refinement cycles' above 1 is only "
                    "available for 'Analysis = static' (without 'modal').");
    for (const auto &surface : contact.surfaces)
      {
        bool found = false;
        for (const auto &b : bodies)
          found = found || b.name == surface.first;
        MESHTIE_REQUIRE(found,
                        "Subsection Contact, entry 'Contact surfaces' names the body '" +
                          surface.first + "', which is not in the list 'Bodies'.");
      }
    MESHTIE_REQUIRE(!contact.slave_as_listed || !contact.pairs.empty(),
                    "Subsection Contact: 'Slave side = first listed' needs the "
                    "pairs in 'Tie pairs'.");
    MESHTIE_REQUIRE(verification.probe_references.empty() ||
                      verification.probe_references.size() == output.probe_points.size(),
                    "Subsection Verification: 'Reference probe displacements' has " +
                      std::to_string(verification.probe_references.size()) +
                      " vectors but subsection Output has " +
                      std::to_string(output.probe_points.size()) +
                      " 'Probe points'; give one reference per probe.");
    if (!verification.frame.empty())
      {
        std::string known;
        bool        found = false;
        for (const auto &b : bodies)
          {
            known += (known.empty() ? "" : ", ") + b.name;
            found = found || b.name == verification.frame;
          }
        MESHTIE_REQUIRE(found,
                        "Subsection Verification, entry 'Frame': '" + verification.frame +
                          "' is not a body; expected empty (scene coordinates) or one "
                          "of: " + known + ".");
      }
  }

  const TransformParameters &
  Parameters::verification_frame() const
  {
    static const TransformParameters identity;
    for (const auto &b : bodies)
      if (b.name == verification.frame)
        return b.transform;
    return identity;
  }

  void
  Parameters::map_verification_to_scene()
  {
    const TransformParameters &t = verification_frame();
    for (auto &p : output.probe_points)
      p = t.apply(p);
    for (auto &r : verification.probe_references)
      r = t.scale * t.rotate(r);
  }
} // namespace meshtie
