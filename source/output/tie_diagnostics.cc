#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

#include <meshtie/output/tie_diagnostics.h>

#include <set>

namespace meshtie
{
  IndexSet
  tie_evaluation_dofs(const ElasticSystem &system, const Ties &ties)
  {
    IndexSet                             set = system.relevant_dofs;
    std::vector<types::global_dof_index> idx;
    for (const auto &f : ties.surface.faces)
      idx.insert(idx.end(), f.dofs.begin(), f.dofs.end());
    std::sort(idx.begin(), idx.end());
    idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
    set.add_indices(idx.begin(), idx.end());
    set.compress();
    return set;
  }

  namespace
  {
    SymmetricTensor<2, 3>
    stress(const Tensor<2, 3> &grad, const MaterialParameters &m)
    {
      const SymmetricTensor<2, 3> eps = symmetrize(grad);
      return m.lambda() * trace(eps) * unit_symmetric_tensor<3>() + 2 * m.mu() * eps;
    }
  } // namespace

  std::vector<TieJumps>
  evaluate_tie_jumps(const ElasticSystem &                                           system,
                     const Ties &                                                    ties,
                     const TrilinosWrappers::MPI::Vector &                           ghosted,
                     const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
                     const bool rigid_correction)
  {
    std::vector<TieJumps> jumps(ties.pairs.size());
    const auto            value = [&ghosted](const types::global_dof_index i) { return ghosted(i); };
    const NodeToFaceRule rule(rigid_correction);

    // at the slave nodes
    std::set<types::global_dof_index> tied_nodes;
    for (const auto &node : ties.nodes)
      {
        if (!node.tied)
          continue;
        tied_nodes.insert(node.dofs[0]);
        TieJumps &       j    = jumps[ties.pair_index(node.body, node.master)];
        const auto &     face = ties.surface.faces[node.face];
        const auto       three = rule.lines(node.dofs, node.position, face, node.projection);
        const Tensor<1, 3> um  = ties.surface.displacement(face, node.projection, value);
        Tensor<1, 3>       us, residual;
        for (unsigned int c = 0; c < 3; ++c)
          {
            us[c]       = ghosted(node.dofs[c]);
            double tied = 0;
            for (const auto &e : three[c].entries)
              tied += e.second * ghosted(e.first);
            residual[c] = us[c] - tied;
          }
        j.max_node_jump       = std::max(j.max_node_jump, residual.norm());
        j.max_node_jump_plain = std::max(j.max_node_jump_plain, (us - um).norm());
      }

    // between the nodes: Gauss points of fully tied slave faces
    for (unsigned int s = 0; s < system.bodies.size(); ++s)
      {
        if (!ties.is_slave(s))
          continue;
        const Body &    body = *system.bodies[s];
        FEFaceValues<3> fv(body.mapping(),
                           body.fe,
                           QGauss<2>(body.parameters.fe_degree + 1),
                           update_values | update_gradients | update_quadrature_points |
                             update_normal_vectors);
        std::vector<Tensor<1, 3>>            vals(fv.n_quadrature_points);
        std::vector<Tensor<2, 3>>            grads(fv.n_quadrature_points);
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        const unsigned int                   ns = body.scalar_fe.n_dofs_per_cell();
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned() && cell->at_boundary())
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  cell->get_dof_indices(indices);
                  bool all_tied = true, any_owned_node = false;
                  for (unsigned int k = 0; k < ns && all_tied; ++k)
                    if (body.scalar_fe.has_support_on_face(k, f))
                      {
                        const auto local = indices[body.fe.component_to_system_index(0, k)];
                        const auto g     = system.dof_map.to_global(s, local);
                        if (body.locally_owned_dofs.is_element(local))
                          {
                            any_owned_node = true;
                            all_tied       = tied_nodes.count(g) > 0;
                          }
                        else
                          all_tied = system.constraints.is_constrained(g);
                      }
                  if (!all_tied || !any_owned_node)
                    continue;
                  fv.reinit(cell, f);
                  fv[FEValuesExtractors::Vector(0)].get_function_values(u[s], vals);
                  fv[FEValuesExtractors::Vector(0)].get_function_gradients(u[s], grads);
                  for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
                    {
                      const Point<3> &x    = fv.quadrature_point(q);
                      double          best = std::numeric_limits<double>::max();
                      Projection      bp;
                      unsigned int    bf = 0;
                      for (const auto &p : ties.pairs)
                        if (p.slave == s)
                          for (const unsigned int fi :
                               ties.surface.candidates(x, 0.1 * cell->face(f)->diameter(), p.master))
                            {
                              const Projection proj = ties.surface.project(ties.surface.faces[fi], x, 1e-6);
                              if (proj.converged && proj.inside && proj.distance < best)
                                {
                                  best = proj.distance;
                                  bp   = proj;
                                  bf   = fi;
                                }
                            }
                      if (best == std::numeric_limits<double>::max())
                        continue;
                      const MasterFace & face = ties.surface.faces[bf];
                      const unsigned int nm   = bp.values.size();
                      Tensor<1, 3>       um;
                      Tensor<2, 3>       gm;
                      for (unsigned int c = 0; c < 3; ++c)
                        for (unsigned int k = 0; k < nm; ++k)
                          {
                            const double uk = ghosted(face.dofs[c * nm + k]);
                            um[c] += bp.values[k] * uk;
                            gm[c] += uk * bp.gradients[k];
                          }
                      if (rigid_correction)
                        um += 0.5 * (gm - transpose(gm)) * (x - bp.point);
                      TieJumps &j = jumps[ties.pair_index(s, face.body)];
                      j.max_between_jump = std::max(j.max_between_jump, (vals[q] - um).norm());
                      const Tensor<1, 3> ts = stress(grads[q], body.material) * fv.normal_vector(q);
                      const Tensor<1, 3> tm =
                        stress(gm, system.bodies[face.body]->material) * fv.normal_vector(q);
                      j.max_traction       = std::max(j.max_traction, ts.norm());
                      j.max_traction_jump  = std::max(j.max_traction_jump, (ts - tm).norm());
                      j.rms_traction_jump += (ts - tm).norm_square();
                      j.n_points += 1;
                    }
                }
      }

    for (auto &j : jumps)
      {
        j.max_node_jump       = Utilities::MPI::max(j.max_node_jump, system.comm);
        j.max_node_jump_plain = Utilities::MPI::max(j.max_node_jump_plain, system.comm);
        j.max_between_jump    = Utilities::MPI::max(j.max_between_jump, system.comm);
        j.max_traction_jump   = Utilities::MPI::max(j.max_traction_jump, system.comm);
        j.max_traction        = Utilities::MPI::max(j.max_traction, system.comm);
        j.rms_traction_jump   = Utilities::MPI::sum(j.rms_traction_jump, system.comm);
        j.n_points            = Utilities::MPI::sum(j.n_points, system.comm);
        j.rms_traction_jump   = j.n_points > 0 ? std::sqrt(j.rms_traction_jump / j.n_points) : 0.;
      }
    return jumps;
  }

  InterfaceTraction
  evaluate_interface_traction(const ElasticSystem &                             system,
                              const Ties &                                      ties,
                              const TrilinosWrappers::MPI::Vector &             ghosted,
                              const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
                              const std::map<types::global_dof_index, double> &tie_forces)
  {
    InterfaceTraction result;
    result.pairs.resize(ties.pairs.size());
    const MPI_Comm comm = system.comm;

    // lumped areas (integral of the slave shape function over the slave
    // faces whose nodes are all tied or constrained) and nodal stresses on
    // the slave side, summed over the cells around each node: component c of
    // node k goes to its DoF c (areas and counts: DoF 0 of two vectors)
    using Vec = LinearAlgebra::distributed::Vector<double>;
    Vec area(system.dof_map.locally_owned, system.relevant_dofs, comm);
    Vec count(area), normal_stress(area), shear_stress(area);
    std::set<types::global_dof_index> tied_dof0;
    for (const auto &node : ties.nodes)
      if (node.tied)
        tied_dof0.insert(node.dofs[0]);
    for (unsigned int s = 0; s < system.bodies.size(); ++s)
      {
        if (!ties.is_slave(s))
          continue;
        const Body &       body = *system.bodies[s];
        const unsigned int ns   = body.scalar_fe.n_dofs_per_cell();
        FEFaceValues<3>    fface(body.mapping(),
                              body.fe,
                              QGauss<2>(body.parameters.fe_degree + 1),
                              update_values | update_JxW_values);
        FEValues<3>        fnodes(body.mapping(),
                           body.fe,
                           Quadrature<3>(body.scalar_fe.get_unit_support_points()),
                           update_gradients);
        std::vector<Tensor<2, 3>>            grads(ns);
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned() && cell->at_boundary())
            {
              bool gradients_done = false;
              for (const auto f : cell->face_indices())
                if (cell->face(f)->at_boundary())
                  {
                    cell->get_dof_indices(indices);
                    bool all_tied = true, any_tied = false;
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
                    if (!all_tied || !any_tied)
                      continue;
                    fface.reinit(cell, f);
                    if (!gradients_done)
                      {
                        fnodes.reinit(cell);
                        fnodes[FEValuesExtractors::Vector(0)].get_function_gradients(u[s], grads);
                        gradients_done = true;
                      }
                    for (unsigned int k = 0; k < ns; ++k)
                      if (body.scalar_fe.has_support_on_face(k, f))
                        {
                          const unsigned int i0 = body.fe.component_to_system_index(0, k);
                          double             a  = 0;
                          for (unsigned int q = 0; q < fface.n_quadrature_points; ++q)
                            a += fface.shape_value(i0, q) * fface.JxW(q);
                          std::array<types::global_dof_index, 3> g;
                          for (unsigned int c = 0; c < 3; ++c)
                            g[c] = system.dof_map.to_global(
                              s, indices[body.fe.component_to_system_index(c, k)]);
                          area(g[0]) += a;
                          count(g[0]) += 1;
                          const SymmetricTensor<2, 3> sigma = stress(grads[k], body.material);
                          for (unsigned int c = 0; c < 3; ++c)
                            {
                              normal_stress(g[c]) += sigma[c][c];
                              shear_stress(g[c]) += sigma[c][(c + 1) % 3];
                            }
                        }
                  }
            }
      }
    for (Vec *v : {&area, &count, &normal_stress, &shear_stress})
      v->compress(VectorOperation::add);

    std::map<types::global_dof_index, double> line_area;
    for (const auto &l : ties.lines)
      line_area[l.row] = l.area;
    for (unsigned int n = 0; n < ties.nodes.size(); ++n)
      {
        const SlaveNode &node = ties.nodes[n];
        if (!node.tied || !system.dof_map.locally_owned.is_element(node.dofs[0]))
          continue;
        InterfaceTraction::Node tn;
        bool                    complete = true;
        Tensor<1, 3>            r;
        for (unsigned int c = 0; c < 3; ++c)
          {
            const auto it = tie_forces.find(node.dofs[c]);
            complete      = complete && it != tie_forces.end();
            if (complete)
              r[c] = it->second;
          }
        // a mortar D_i where the rule computed it, else the lumped area
        const auto la = line_area.find(node.dofs[0]);
        tn.area       = la != line_area.end() && la->second > 0 ? la->second : area(node.dofs[0]);
        if (!complete || !(tn.area > 0) || !(count(node.dofs[0]) > 0))
          continue;
        tn.index  = n;
        tn.pair   = ties.pair_index(node.body, node.master);
        tn.lambda = r / tn.area;
        tn.normal = -node.projection.normal;
        const double          nc = count(node.dofs[0]);
        SymmetricTensor<2, 3> sigma;
        for (unsigned int c = 0; c < 3; ++c)
          {
            sigma[c][c]           = normal_stress(node.dofs[c]) / nc;
            sigma[c][(c + 1) % 3] = shear_stress(node.dofs[c]) / nc;
          }
        tn.slave = sigma * tn.normal;
        // the master side at the projection
        const auto &       face = ties.surface.faces[node.face];
        const unsigned int nm   = node.projection.gradients.size();
        Tensor<2, 3>       gm;
        for (unsigned int c = 0; c < 3; ++c)
          for (unsigned int k = 0; k < nm; ++k)
            gm[c] += ghosted(face.dofs[c * nm + k]) * node.projection.gradients[k];
        tn.master = stress(gm, system.bodies[face.body]->material) * tn.normal;
        result.nodes.push_back(tn);
      }

    for (const auto &tn : result.nodes)
      {
        auto &       p  = result.pairs[tn.pair];
        const double ln = tn.lambda * tn.normal;
        p.force += tn.lambda * tn.area;
        p.max_lambda = std::max(p.max_lambda, tn.lambda.norm());
        p.min_normal = std::min(p.min_normal, ln);
        p.max_normal = std::max(p.max_normal, ln);
        p.max_shear  = std::max(p.max_shear, (tn.lambda - ln * tn.normal).norm());
        p.max_slave_misfit  = std::max(p.max_slave_misfit, (tn.lambda - tn.slave).norm());
        p.max_master_misfit = std::max(p.max_master_misfit, (tn.lambda - tn.master).norm());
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
    return result;
  }
} // namespace meshtie
