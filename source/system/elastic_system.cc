#include <deal.II/base/quadrature_lib.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_dgp.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <deal.II/numerics/vector_tools.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/expressions.h>
#include <meshtie/base/format.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/matrix_free_operator.h>
#include <meshtie/system/node_blocks.h>
#include <meshtie/system/pressure_blocks.h>

#include <cmath>
#include <sstream>

#include "assembly_scratch.h"

namespace meshtie
{
  namespace
  {
    bool
    is_zero_expression(const std::string &expr)
    {
      for (const auto &part : Utilities::split_string_list(expr, ';'))
        if (part != "0" && part != "0." && part != "0.0")
          return false;
      return true;
    }
  } // namespace

  Quadrature<3>
  mass_quadrature(const unsigned int degree, const bool lumped)
  {
    return lumped ? Quadrature<3>(QGaussLobatto<3>(degree + 1)) :
                    Quadrature<3>(QGauss<3>(degree + 1));
  }

  ElasticSystem::ElasticSystem(std::vector<std::unique_ptr<Body>> &bodies_,
                               const Tensor<1, 3>                 &gravity_,
                               const MPI_Comm                      comm_,
                               const std::vector<PointForce> &point_forces_)
    : bodies(bodies_)
    , gravity(gravity_)
    , comm(comm_)
    , point_forces(point_forces_)
  {
    loads.resize(bodies.size());
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const BodyParameters &bp = bodies[b]->parameters;
        BodyLoads            &l  = loads[b];
        if (!is_zero_expression(bp.body_force))
          l.body_force = make_function(bp.body_force, 3);
        l.gravity_force = bodies[b]->material.density * gravity;
        for (const auto &bc : bp.boundary_conditions)
          {
            // a total force: the uniform traction F / area of all the
            // condition's faces
            std::string force_traction;
            if (bc.type == BoundaryConditionParameters::Type::force)
              {
                const double area =
                  bodies[b]->boundary_area(bc.boundary_ids, comm);
                MESHTIE_REQUIRE(
                  area > 0,
                  "Body '" + bp.name + "', subsection 'Boundary condition " +
                    bc.name +
                    "': its 'Boundary ids' have no faces on the "
                    "body's boundary, so the total 'Force' cannot be spread "
                    "over them. Check the ids or names.");
                // (a finite force over a small area can exceed the largest
                // double: written as 'inf', the expression would not parse)
                for (unsigned int d = 0; d < 3; ++d)
                  MESHTIE_REQUIRE(
                    std::isfinite(bc.force[d] / area),
                    "Body '" + bp.name + "', subsection 'Boundary condition " +
                      bc.name + "': the total 'Force' spread over the " +
                      num(area, 3) +
                      " of area of its faces is a traction beyond the largest "
                      "double (component " +
                      std::to_string(d + 1) + ": " + num(bc.force[d], 3) +
                      " / " + num(area, 3) +
                      "). Give the force and the lengths in units that keep "
                      "the loads far from 1e308.");
                std::ostringstream t;
                t.precision(17);
                t << bc.force[0] / area << "; " << bc.force[1] / area << "; "
                  << bc.force[2] / area;
                force_traction = t.str();
              }
            for (const auto id : bc.boundary_ids)
              switch (bc.type)
                {
                  case BoundaryConditionParameters::Type::fixed:
                    l.dirichlet[id] = {make_function("0; 0; 0", 3),
                                       ComponentMask(3, true)};
                    break;
                  case BoundaryConditionParameters::Type::displacement:
                    l.dirichlet[id] = {make_function(bc.displacement, 3),
                                       ComponentMask({bc.components[0],
                                                      bc.components[1],
                                                      bc.components[2]})};
                    break;
                  case BoundaryConditionParameters::Type::traction:
                    l.traction[id] = make_function(bc.traction, 3);
                    break;
                  case BoundaryConditionParameters::Type::force:
                    l.traction[id] = make_function(force_traction, 3);
                    break;
                  case BoundaryConditionParameters::Type::pressure:
                    l.pressure[id] = make_function(bc.pressure, 1);
                    break;
                  case BoundaryConditionParameters::Type::normal_displacement:
                    l.normal_displacement.insert(id);
                    break;
                }
          }
      }
  }

  ElasticSystem::~ElasticSystem() = default;

  void
  ElasticSystem::setup_dofs()
  {
    std::vector<const DoFHandler<3> *> dhs;
    std::vector<IndexSet>              relevant;
    for (auto &body : bodies)
      {
        body->distribute_dofs();
        dhs.push_back(&body->dof_handler);
        relevant.push_back(body->locally_relevant_dofs);
      }
    dof_map.initialize(dhs, relevant, comm);
    compute_nodal_data();
  }

  void
  ElasticSystem::compute_nodal_data()
  {
    // support points and components of the owned DoFs
    nodal_data.assign(bodies.size(), NodalData());
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const Body &body = *bodies[b];
        NodalData  &nd   = nodal_data[b];
        const auto  n    = body.locally_owned_dofs.n_elements();
        nd.points.resize(n);
        nd.components.resize(n);
        if (n == 0)
          continue;
        const auto  first = body.locally_owned_dofs.nth_index_in_set(0);
        FEValues<3> fe_values(body.mapping(),
                              body.fe,
                              Quadrature<3>(body.fe.get_unit_support_points()),
                              update_quadrature_points);
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fe_values.reinit(cell);
              cell->get_dof_indices(indices);
              for (unsigned int i = 0; i < indices.size(); ++i)
                if (body.locally_owned_dofs.is_element(indices[i]))
                  {
                    nd.points[indices[i] - first] =
                      fe_values.quadrature_point(i);
                    nd.components[indices[i] - first] =
                      body.fe.system_to_component_index(i).first;
                  }
            }
      }
  }

  void
  ElasticSystem::setup_matrix()
  {
    TrilinosWrappers::SparsityPattern sp(dof_map.locally_owned,
                                         dof_map.locally_owned,
                                         relevant_dofs,
                                         comm);
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const Body                          &body = *bodies[b];
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        std::vector<types::global_dof_index> work;
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell->get_dof_indices(indices);
              dof_map.to_global(b, indices);
              // whole nodes for ML (system/node_blocks.h)
              add_condensed_entries_by_node(constraints, indices, sp, work);
            }
      }
    sp.compress();
    matrix.reinit(sp);
    rhs.reinit(dof_map.locally_owned, comm);
  }

  bool
  ElasticSystem::mixed(const unsigned int b) const
  {
    return bodies[b]->material.mixed();
  }

  bool
  ElasticSystem::any_mixed() const
  {
    for (unsigned int b = 0; b < bodies.size(); ++b)
      if (mixed(b))
        return true;
    return false;
  }

  unsigned int
  ElasticSystem::n_pressure_dofs_per_cell(const unsigned int b) const
  {
    const unsigned int p = bodies[b]->parameters.fe_degree;
    return p * (p + 1) * (p + 2) / 6;
  }

  void
  ElasticSystem::extract_body_vector(
    const TrilinosWrappers::MPI::Vector        &global,
    const unsigned int                          b,
    LinearAlgebra::distributed::Vector<double> &v) const
  {
    const Body &body = *bodies[b];
    v.reinit(body.locally_owned_dofs, body.locally_relevant_dofs, comm);
    const auto   first_global = dof_map.first_owned(b);
    unsigned int j            = 0;
    for (const auto i : body.locally_owned_dofs)
      v(i) = global(first_global + j++);
    v.update_ghost_values();
  }
} // namespace meshtie
