#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_values.h>

#include <meshtie/output/tie_diagnostics.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "tie_fields.h"

// The interface traction of the ties (the tie forces over their areas)
// against the stresses on both sides of the joint, per slave node, and per
// pair its range, misfits and where the largest misfits are.
namespace meshtie
{
  using namespace tie_fields;

  namespace
  {
    using Vec = LinearAlgebra::distributed::Vector<double>;

    /**
     * On the slave side, summed over the cells around each node: the lumped
     * areas (integral of the slave shape function over the slave faces whose
     * nodes are all tied or constrained), the nodal stresses, and the count
     * of cells; component c of node k goes to its DoF c (areas, counts and
     * the rim: DoF 0). A node of a boundary face beside the joint is on its
     * rim.
     */
    struct SlaveNodalFields
    {
      SlaveNodalFields(const ElasticSystem &system)
        : area(system.dof_map.locally_owned, system.relevant_dofs, system.comm)
        , count(area)
        , normal_stress(area)
        , shear_stress(area)
        , rim(area)
      {}
      Vec area, count, normal_stress, shear_stress, rim;
    };

    /** Whether every node of face @p f is tied or constrained, and whether
     * any is tied (their DoF 0 in @p tied_dof0). */
    std::pair<bool, bool>
    face_on_joint(const ElasticSystem                        &system,
                  const Body                                 &body,
                  const unsigned int                          s,
                  const std::vector<types::global_dof_index> &indices,
                  const unsigned int                          f,
                  const std::set<types::global_dof_index>    &tied_dof0)
    {
      const unsigned int ns       = body.scalar_fe.n_dofs_per_cell();
      bool               all_tied = true, any_tied = false;
      for (unsigned int k = 0; k < ns && all_tied; ++k)
        if (body.scalar_fe.has_support_on_face(k, f))
          {
            const auto g = system.dof_map.to_global(
              s, indices[body.fe.component_to_system_index(0, k)]);
            const bool owned = system.dof_map.locally_owned.is_element(g);
            const bool tied  = tied_dof0.count(g) > 0;
            any_tied         = any_tied || tied;
            all_tied = owned ? tied || system.constraints.is_constrained(g) :
                               system.constraints.is_constrained(g);
          }
      return {all_tied, any_tied};
    }

    /** The nodal fields of slave body @p s added to @p fields. */
    void
    add_slave_body_fields(const ElasticSystem                     &system,
                          const unsigned int                       s,
                          const Vec                               &u,
                          const std::set<types::global_dof_index> &tied_dof0,
                          SlaveNodalFields                        &fields)
    {
      const Body               &body = *system.bodies[s];
      const unsigned int        ns   = body.scalar_fe.n_dofs_per_cell();
      FEFaceValues<3>           fface(body.mapping(),
                            body.fe,
                            QGauss<2>(body.parameters.fe_degree + 1),
                            update_values | update_JxW_values);
      FEValues<3>               fnodes(body.mapping(),
                         body.fe,
                         Quadrature<3>(
                           body.scalar_fe.get_unit_support_points()),
                         update_gradients);
      std::vector<Tensor<2, 3>> grads(ns);
      std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
      const bool                           mixed = system.mixed(s);
      Vector<double> local(body.fe.n_dofs_per_cell()), dilatation;
      const auto     global = [&](const unsigned int c, const unsigned int k) {
        return system.dof_map.to_global(
          s, indices[body.fe.component_to_system_index(c, k)]);
      };
      for (const auto &cell : body.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned() && cell->at_boundary())
          {
            bool gradients_done = false;
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  cell->get_dof_indices(indices);
                  const auto [all_tied, any_tied] =
                    face_on_joint(system, body, s, indices, f, tied_dof0);
                  if (!all_tied || !any_tied)
                    {
                      // a boundary face beside the joint: its nodes on the
                      // joint are its rim
                      for (unsigned int k = 0; k < ns; ++k)
                        if (body.scalar_fe.has_support_on_face(k, f))
                          fields.rim(global(0, k)) += 1;
                      continue;
                    }
                  fface.reinit(cell, f);
                  if (!gradients_done)
                    {
                      fnodes.reinit(cell);
                      fnodes[FEValuesExtractors::Vector(0)]
                        .get_function_gradients(u, grads);
                      if (mixed)
                        {
                          cell->get_dof_values(u, local);
                          system.cell_dilatation(body, cell, local, dilatation);
                        }
                      gradients_done = true;
                    }
                  for (unsigned int k = 0; k < ns; ++k)
                    if (body.scalar_fe.has_support_on_face(k, f))
                      {
                        const unsigned int i0 =
                          body.fe.component_to_system_index(0, k);
                        double a = 0;
                        for (unsigned int q = 0; q < fface.n_quadrature_points;
                             ++q)
                          a += fface.shape_value(i0, q) * fface.JxW(q);
                        std::array<types::global_dof_index, 3> g;
                        for (unsigned int c = 0; c < 3; ++c)
                          g[c] = global(c, k);
                        fields.area(g[0]) += a;
                        fields.count(g[0]) += 1;
                        const SymmetricTensor<2, 3> sigma =
                          stress(grads[k],
                                 body.material,
                                 mixed ?
                                   system.dilatation_value(
                                     body,
                                     dilatation,
                                     fnodes.get_quadrature().point(k)) :
                                   std::numeric_limits<double>::quiet_NaN());
                        for (unsigned int c = 0; c < 3; ++c)
                          {
                            fields.normal_stress(g[c]) += sigma[c][c];
                            fields.shear_stress(g[c]) += sigma[c][(c + 1) % 3];
                          }
                      }
                }
          }
    }

    /**
     * The traction of every owned tied slave node whose components are all
     * tied (a component held by a support has no tie line, its residual is
     * the support's reaction: the node's traction is then not measured),
     * with the slave and master stresses there; every tied component's
     * force summed into its pair's interface force.
     */
    void
    nodal_tractions(const ElasticSystem                             &system,
                    const Ties                                      &ties,
                    const TrilinosWrappers::MPI::Vector             &ghosted,
                    const std::map<types::global_dof_index, double> &tie_forces,
                    const SlaveNodalFields                          &fields,
                    const Vec         &hanging_area,
                    InterfaceTraction &result)
    {
      MasterDilatation master_dilatation(system, ghosted);
      std::map<types::global_dof_index, double> line_area;
      for (const auto &l : ties.lines)
        line_area[l.row] = l.area;
      for (unsigned int n = 0; n < ties.nodes.size(); ++n)
        {
          const SlaveNode &node = ties.nodes[n];
          if (!node.tied ||
              !system.dof_map.locally_owned.is_element(node.dofs[0]))
            continue;
          InterfaceTraction::Node tn;
          bool                    complete = true;
          Tensor<1, 3>            r;
          const unsigned int pair = ties.pair_index(node.body, node.master);
          for (unsigned int c = 0; c < 3; ++c)
            {
              const auto it = tie_forces.find(node.dofs[c]);
              if (it == tie_forces.end())
                complete = false;
              else
                {
                  r[c] = it->second;
                  result.pairs[pair].force[c] += it->second;
                }
            }
          // a mortar D_i where the rule computed it, else the lumped area
          const auto la = line_area.find(node.dofs[0]);
          tn.area       = (la != line_area.end() && la->second > 0 ?
                             la->second :
                             fields.area(node.dofs[0])) +
                    hanging_area(node.dofs[0]);
          if (!complete || !(tn.area > 0) || !(fields.count(node.dofs[0]) > 0))
            continue;
          tn.index                 = n;
          tn.pair                  = pair;
          tn.rim                   = fields.rim(node.dofs[0]) > 0;
          tn.lambda                = r / tn.area;
          tn.normal                = -node.projection.normal;
          const double          nc = fields.count(node.dofs[0]);
          SymmetricTensor<2, 3> sigma;
          for (unsigned int c = 0; c < 3; ++c)
            {
              sigma[c][c]           = fields.normal_stress(node.dofs[c]) / nc;
              sigma[c][(c + 1) % 3] = fields.shear_stress(node.dofs[c]) / nc;
            }
          tn.slave = sigma * tn.normal;
          // the master side at the projection
          const auto        &face = ties.surface.faces[node.face];
          const unsigned int nm   = node.projection.gradients.size();
          Tensor<2, 3>       gm;
          for (unsigned int c = 0; c < 3; ++c)
            for (unsigned int k = 0; k < nm; ++k)
              gm[c] +=
                ghosted(face.dofs[c * nm + k]) * node.projection.gradients[k];
          tn.master = stress(gm,
                             system.bodies[face.body]->material,
                             master_dilatation.value(node.face,
                                                     face,
                                                     node.projection.unit)) *
                      tn.normal;
          result.nodes.push_back(tn);
        }
    }

    /** Per pair: the range of the traction and its misfits, over all ranks. */
    void
    pair_statistics(InterfaceTraction &result, const MPI_Comm comm)
    {
      for (const auto &tn : result.nodes)
        {
          auto        &p  = result.pairs[tn.pair];
          const double ln = tn.lambda * tn.normal;
          p.max_lambda    = std::max(p.max_lambda, tn.lambda.norm());
          p.min_normal    = std::min(p.min_normal, ln);
          p.max_normal    = std::max(p.max_normal, ln);
          p.max_shear =
            std::max(p.max_shear, (tn.lambda - ln * tn.normal).norm());
          p.max_slave_misfit =
            std::max(p.max_slave_misfit, (tn.lambda - tn.slave).norm());
          p.max_master_misfit =
            std::max(p.max_master_misfit, (tn.lambda - tn.master).norm());
          p.rms_slave_misfit += (tn.lambda - tn.slave).norm_square();
          p.rms_master_misfit += (tn.lambda - tn.master).norm_square();
          p.n_nodes += 1;
        }
      for (auto &p : result.pairs)
        {
          for (unsigned int d = 0; d < 3; ++d)
            p.force[d] = Utilities::MPI::sum(p.force[d], comm);
          p.max_lambda        = Utilities::MPI::max(p.max_lambda, comm);
          p.min_normal        = Utilities::MPI::min(p.min_normal, comm);
          p.max_normal        = Utilities::MPI::max(p.max_normal, comm);
          p.max_shear         = Utilities::MPI::max(p.max_shear, comm);
          p.max_slave_misfit  = Utilities::MPI::max(p.max_slave_misfit, comm);
          p.max_master_misfit = Utilities::MPI::max(p.max_master_misfit, comm);
          p.rms_slave_misfit  = Utilities::MPI::sum(p.rms_slave_misfit, comm);
          p.rms_master_misfit = Utilities::MPI::sum(p.rms_master_misfit, comm);
          p.n_nodes           = Utilities::MPI::sum(p.n_nodes, comm);
          if (p.n_nodes > 0)
            {
              p.rms_slave_misfit  = std::sqrt(p.rms_slave_misfit / p.n_nodes);
              p.rms_master_misfit = std::sqrt(p.rms_master_misfit / p.n_nodes);
            }
        }
    }

    /**
     * Where the largest misfit of @p pair is (master or slave side), the same
     * on any number of ranks and processors: among the nodes within 1e-3 of
     * the largest value (equal up to round-off in a symmetric scene), the one
     * first in x, y, z.
     */
    void
    locate_largest_misfit(const InterfaceTraction &result,
                          const Ties              &ties,
                          const unsigned int       pair,
                          const bool               master,
                          const MPI_Comm           comm,
                          Point<3>                &at,
                          bool                    &on_rim)
    {
      const auto first = [](const Point<3> &a, const Point<3> &b) {
        return std::lexicographical_compare(&a[0], &a[0] + 3, &b[0], &b[0] + 3);
      };
      const double largest = master ? result.pairs[pair].max_master_misfit :
                                      result.pairs[pair].max_slave_misfit;
      bool         have    = false;
      Point<3>     mine;
      bool         mine_rim = false;
      for (const auto &tn : result.nodes)
        if (tn.pair == pair)
          {
            const double m =
              (tn.lambda - (master ? tn.master : tn.slave)).norm();
            const Point<3> &x = ties.nodes[tn.index].position;
            if (m >= (1 - 1e-3) * largest && (!have || first(x, mine)))
              {
                mine     = x;
                mine_rim = tn.rim;
                have     = true;
              }
          }
      bool found = false;
      for (const auto &c :
           Utilities::MPI::all_gather(comm,
                                      std::make_tuple(have, mine, mine_rim)))
        if (std::get<0>(c) && (!found || first(std::get<1>(c), at)))
          {
            at     = std::get<1>(c);
            on_rim = std::get<2>(c);
            found  = true;
          }
    }
  } // namespace

  InterfaceTraction
  evaluate_interface_traction(
    const ElasticSystem                                           &system,
    const Ties                                                    &ties,
    const TrilinosWrappers::MPI::Vector                           &ghosted,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const std::map<types::global_dof_index, double>               &tie_forces)
  {
    InterfaceTraction result;
    result.pairs.resize(ties.pairs.size());
    std::set<types::global_dof_index> tied_dof0;
    for (const auto &node : ties.nodes)
      if (node.tied)
        tied_dof0.insert(node.dofs[0]);
    SlaveNodalFields fields(system);
    for (unsigned int s = 0; s < system.bodies.size(); ++s)
      if (ties.is_slave(s))
        add_slave_body_fields(system, s, u[s], tied_dof0, fields);
    for (Vec *v : {&fields.area,
                   &fields.count,
                   &fields.normal_stress,
                   &fields.shear_stress,
                   &fields.rim})
      v->compress(VectorOperation::add);

    // a hanging node on the tied face passes its lumped area to the DoFs of
    // its coarse face with the weights of its line, as it passes its force
    Vec hanging_area(fields.area);
    hanging_area = 0;
    for (const auto &h : system.hanging_lines)
      if (system.dof_map.locally_owned.is_element(h.first) &&
          tied_dof0.count(h.first) > 0)
        for (const auto &e : h.second)
          hanging_area(e.first) += e.second * fields.area(h.first);
    hanging_area.compress(VectorOperation::add);

    nodal_tractions(
      system, ties, ghosted, tie_forces, fields, hanging_area, result);
    pair_statistics(result, system.comm);
    for (unsigned int i = 0; i < result.pairs.size(); ++i)
      {
        auto &p = result.pairs[i];
        locate_largest_misfit(result,
                              ties,
                              i,
                              false,
                              system.comm,
                              p.max_slave_misfit_at,
                              p.max_slave_misfit_on_rim);
        locate_largest_misfit(result,
                              ties,
                              i,
                              true,
                              system.comm,
                              p.max_master_misfit_at,
                              p.max_master_misfit_on_rim);
      }
    return result;
  }
} // namespace meshtie
