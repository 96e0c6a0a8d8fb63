#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/expressions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/body_parameters.h>

#include <algorithm>
#include <set>

namespace meshtie
{
  // ------------------------------------------------------------ Boundary
  // condition
  void
  BoundaryConditionParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.declare_entry(
      "Type",
      "fixed",
      Patterns::Selection(
        "fixed|displacement|traction|force|pressure|normal displacement"),
      "'fixed': all displacement components zero. 'displacement': the "
      "components named in 'Components' follow 'Displacement'. 'traction': "
      "surface force per area 'Traction'. 'force': the total force 'Force' "
      "spread uniformly over the condition's faces (a traction of Force "
      "divided by their area, computed on the body's geometry). 'pressure': normal pressure "
      "'Pressure' (positive pushes into the body). 'normal displacement': "
      "u . n = 0 with n the face normal, tangential motion free (a symmetry "
      "plane or a roller on a face in any orientation); where such faces meet "
      "at an edge every normal there is held.");
    prm.declare_entry(
      "Boundary ids",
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
    prm.declare_entry(
      "Force",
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
    type                = (t == "fixed"        ? Type::fixed :
                           t == "displacement" ? Type::displacement :
                           t == "traction"     ? Type::traction :
                           t == "force"        ? Type::force :
                           t == "pressure"     ? Type::pressure :
                                                 Type::normal_displacement);
    boundary_ids.clear();
    boundary_names.clear();
    for (const auto &item :
         Utilities::split_string_list(prm.get("Boundary ids")))
      {
        const bool number =
          !item.empty() &&
          item.find_first_not_of("0123456789") == std::string::npos;
        if (!number)
          {
            boundary_names.push_back(item);
            continue;
          }
        const int id = Utilities::string_to_int(item);
        MESHTIE_REQUIRE(id >= 0 && id <= 254,
                        "Subsection 'Boundary condition " + name +
                          "', entry 'Boundary ids': " + item +
                          " is outside 0..254.");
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
      const auto f  = Utilities::split_string_list(prm.get("Force"), ',');
      bool       ok = f.size() == 3;
      for (unsigned int d = 0; d < 3 && ok; ++d)
        {
          char *end = nullptr;
          force[d]  = std::strtod(f[d].c_str(), &end);
          ok = end != f[d].c_str() && *end == '\0' && std::isfinite(force[d]);
        }
      MESHTIE_REQUIRE(
        type != Type::force || ok,
        "Subsection 'Boundary condition " + name + "', entry 'Force': '" +
          prm.get("Force") +
          "' is not three finite numbers separated by commas (the total "
          "force, for example '0, 0, -1000').");
    }
    pressure = prm.get("Pressure");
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
  BodyParameters::declare_parameters(ParameterHandler               &prm,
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
    for (const auto &bc :
         Utilities::split_string_list(prm.get("Boundary conditions")))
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
    const auto names = any_name ? mesh.boundary_names() :
                                  std::map<std::string, types::boundary_id>();
    for (auto &bc : boundary_conditions)
      for (const auto &n : bc.boundary_names)
        {
          const auto it = names.find(n);
          if (it == names.end())
            {
              std::string have;
              for (const auto &k : names)
                have += (have.empty() ? "" : ", ") + k.first + " (" +
                        std::to_string(k.second) + ")";
              throw InputError(
                "Body '" + name + "', subsection 'Boundary condition " +
                bc.name +
                "', entry 'Boundary ids': the mesh has no boundary named '" +
                n + "'; its names are " +
                (have.empty() ? std::string("none") : have) +
                ". Use one of them or a numeric id.");
            }
          bc.boundary_ids.push_back(it->second);
        }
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
              if (&other != &bc && std::find(other.boundary_ids.begin(),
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
} // namespace meshtie
