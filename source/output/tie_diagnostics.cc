#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_dgp.h>
#include <deal.II/fe/fe_values.h>

#include <meshtie/output/tie_diagnostics.h>
#include <meshtie/ties/shape_evaluator.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <tuple>

#include "tie_fields.h"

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

  using namespace tie_fields;

  namespace
  {
    /** Per pair, the largest constraint residual and the plain jump
     * |u_s - u_m(x_p)| at the tied slave nodes; their x DoFs into
     * @p tied_nodes. */
    void
    node_jumps(const Ties                          &ties,
               const TrilinosWrappers::MPI::Vector &ghosted,
               const NodeToFaceRule                &rule,
               std::vector<TieJumps>               &jumps,
               std::set<types::global_dof_index>   &tied_nodes)
    {
      const auto value = [&ghosted](const types::global_dof_index i) {
        return ghosted(i);
      };
      for (const auto &node : ties.nodes)
        {
          if (!node.tied)
            continue;
          tied_nodes.insert(node.dofs[0]);
          TieJumps   &j    = jumps[ties.pair_index(node.body, node.master)];
          const auto &face = ties.surface.faces[node.face];
          const auto  three =
            rule.lines(node.dofs, node.position, face, node.projection);
          const Tensor<1, 3> um =
            ties.surface.displacement(face, node.projection, value);
          Tensor<1, 3> us, residual;
          for (unsigned int c = 0; c < 3; ++c)
            {
              us[c]       = ghosted(node.dofs[c]);
              double tied = 0;
              for (const auto &e : three[c].entries)
                tied += e.second * ghosted(e.first);
              residual[c] = us[c] - tied;
            }
          j.max_node_jump = std::max(j.max_node_jump, residual.norm());
          j.max_node_jump_plain =
            std::max(j.max_node_jump_plain, (us - um).norm());
        }
    }

    /** Whether every node of face @p f of slave body @p s is tied (owned) or
     * constrained (others'), with at least one owned node. */
    bool
    fully_tied_face(const ElasticSystem                        &system,
                    const Body                                 &body,
                    const unsigned int                          s,
                    const std::vector<types::global_dof_index> &indices,
                    const unsigned int                          f,
                    const std::set<types::global_dof_index>    &tied_nodes)
    {
      const unsigned int ns       = body.scalar_fe.n_dofs_per_cell();
      bool               all_tied = true, any_owned_node = false;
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
      return all_tied && any_owned_node;
    }

    /** The closest converged projection of @p x inside a master face of a
     * pair of slave body @p s, searched within @p radius; false if none. */
    bool
    closest_master_point(const Ties        &ties,
                         const unsigned int s,
                         const Point<3>    &x,
                         const double       radius,
                         Projection        &bp,
                         unsigned int      &bf)
    {
      double best = std::numeric_limits<double>::max();
      for (const auto &p : ties.pairs)
        if (p.slave == s)
          for (const unsigned int fi :
               ties.surface.candidates(x, radius, p.master))
            {
              const Projection proj =
                ties.surface.project(ties.surface.faces[fi], x, 1e-6);
              if (proj.converged && proj.inside && proj.distance < best)
                {
                  best = proj.distance;
                  bp   = proj;
                  bf   = fi;
                }
            }
      return best != std::numeric_limits<double>::max();
    }

    /** The jumps over all ranks, the rms traction jump from its sum. */
    void
    reduce_jumps(std::vector<TieJumps> &jumps, const MPI_Comm comm)
    {
      for (auto &j : jumps)
        {
          j.max_node_jump = Utilities::MPI::max(j.max_node_jump, comm);
          j.max_node_jump_plain =
            Utilities::MPI::max(j.max_node_jump_plain, comm);
          j.max_between_jump  = Utilities::MPI::max(j.max_between_jump, comm);
          j.max_traction_jump = Utilities::MPI::max(j.max_traction_jump, comm);
          j.max_traction      = Utilities::MPI::max(j.max_traction, comm);
          j.rms_traction_jump = Utilities::MPI::sum(j.rms_traction_jump, comm);
          j.n_points          = Utilities::MPI::sum(j.n_points, comm);
          j.rms_traction_jump =
            j.n_points > 0 ? std::sqrt(j.rms_traction_jump / j.n_points) : 0.;
        }
    }
  } // namespace

  std::vector<TieJumps>
  evaluate_tie_jumps(
    const ElasticSystem                                           &system,
    const Ties                                                    &ties,
    const TrilinosWrappers::MPI::Vector                           &ghosted,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const bool rigid_correction)
  {
    std::vector<TieJumps>             jumps(ties.pairs.size());
    MasterDilatation                  master_dilatation(system, ghosted);
    const NodeToFaceRule              rule(rigid_correction);
    std::set<types::global_dof_index> tied_nodes;
    node_jumps(ties, ghosted, rule, jumps, tied_nodes);

    // between the nodes: Gauss points of fully tied slave faces
    for (unsigned int s = 0; s < system.bodies.size(); ++s)
      {
        if (!ties.is_slave(s))
          continue;
        const Body                          &body = *system.bodies[s];
        FEFaceValues<3>                      fv(body.mapping(),
                           body.fe,
                           QGauss<2>(body.parameters.fe_degree + 1),
                           update_values | update_gradients |
                             update_quadrature_points | update_normal_vectors);
        std::vector<Tensor<1, 3>>            vals(fv.n_quadrature_points);
        std::vector<Tensor<2, 3>>            grads(fv.n_quadrature_points);
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        const bool                           mixed = system.mixed(s);
        Vector<double> local(body.fe.n_dofs_per_cell()), dilatation;
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned() && cell->at_boundary())
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                {
                  cell->get_dof_indices(indices);
                  if (!fully_tied_face(system, body, s, indices, f, tied_nodes))
                    continue;
                  fv.reinit(cell, f);
                  fv[FEValuesExtractors::Vector(0)].get_function_values(u[s],
                                                                        vals);
                  fv[FEValuesExtractors::Vector(0)].get_function_gradients(
                    u[s], grads);
                  if (mixed)
                    {
                      cell->get_dof_values(u[s], local);
                      system.cell_dilatation(body, cell, local, dilatation);
                    }
                  for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
                    {
                      const Point<3> &x = fv.quadrature_point(q);
                      Projection      bp;
                      unsigned int    bf = 0;
                      if (!closest_master_point(ties,
                                                s,
                                                x,
                                                0.1 * cell->face(f)->diameter(),
                                                bp,
                                                bf))
                        continue;
                      const MasterFace  &face = ties.surface.faces[bf];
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
                      j.max_between_jump =
                        std::max(j.max_between_jump, (vals[q] - um).norm());
                      const double theta =
                        mixed ?
                          system.dilatation_value(
                            body,
                            dilatation,
                            body.mapping().transform_real_to_unit_cell(cell,
                                                                       x)) :
                          std::numeric_limits<double>::quiet_NaN();
                      const Tensor<1, 3> ts =
                        stress(grads[q], body.material, theta) *
                        fv.normal_vector(q);
                      const Tensor<1, 3> tm =
                        stress(gm,
                               system.bodies[face.body]->material,
                               master_dilatation.value(bf, face, bp.unit)) *
                        fv.normal_vector(q);
                      j.max_traction = std::max(j.max_traction, ts.norm());
                      j.max_traction_jump =
                        std::max(j.max_traction_jump, (ts - tm).norm());
                      j.rms_traction_jump += (ts - tm).norm_square();
                      j.n_points += 1;
                    }
                }
      }
    reduce_jumps(jumps, system.comm);
    return jumps;
  }
} // namespace meshtie
