/**
 * Subsection `Body <name>` and its `Boundary condition <name>` subsections:
 * a body's material, order, mapping, body force, mesh, placement and
 * supports and loads.
 */
#ifndef meshtie_scene_body_parameters_h
#define meshtie_scene_body_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/tensor.h>
#include <deal.II/base/types.h>

#include <meshtie/scene/mesh_parameters.h>
#include <meshtie/scene/transform.h>

#include <array>
#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Body <name>/Boundary condition <name>`. */
  struct BoundaryConditionParameters
  {
    enum class Type
    {
      fixed,
      displacement,
      traction,
      force,
      pressure,
      normal_displacement
    };
    std::string                     name;
    Type                            type = Type::fixed;
    std::vector<types::boundary_id> boundary_ids;
    /** Names given in 'Boundary ids' (resolved into boundary_ids by the body).
     */
    std::vector<std::string> boundary_names;
    /** Which displacement components a `displacement` condition prescribes. */
    std::array<bool, 3> components{{true, true, true}};
    /** Three expressions in x, y, z (and t = 0) separated by semicolons. */
    std::string displacement;
    std::string traction;
    /** For `force`: the total force, spread over the faces as a uniform
     * traction. */
    Tensor<1, 3> force;
    /** Scalar pressure expression; positive pressure pushes into the body. */
    std::string pressure;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
    void
    check(const std::string &body) const;

    bool
    is_dirichlet() const
    {
      return type == Type::fixed || type == Type::displacement ||
             type == Type::normal_displacement;
    }
  };

  /** Subsection `Body <name>`. */
  struct BodyParameters
  {
    std::string                              name;
    std::string                              material;
    unsigned int                             fe_degree      = 1;
    unsigned int                             mapping_degree = 0;
    std::string                              body_force;
    MeshParameters                           mesh;
    TransformParameters                      transform;
    std::vector<BoundaryConditionParameters> boundary_conditions;

    static void
    declare_parameters(ParameterHandler               &prm,
                       const std::vector<std::string> &bc_names);
    void
    parse_parameters(ParameterHandler &prm);
    void
    check() const;

    /** The geometry mapping degree actually used (isoparametric if 0). */
    unsigned int
    effective_mapping_degree() const
    {
      return mapping_degree == 0 ? fe_degree : mapping_degree;
    }
  };
} // namespace meshtie

#endif
