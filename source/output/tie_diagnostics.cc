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
    /**
     * The stress of the displacement gradient @p grad; with the mixed
     * formulation the dilatation @p theta is the projected one of the cell
     * (NaN: trace of the strain).
     */
    SymmetricTensor<2, 3>
    stress(const Tensor<2, 3>       &grad,
           const MaterialParameters &m,
           const double theta = std::numeric_limits<double>::quiet_NaN())
    {
      const SymmetricTensor<2, 3> eps = symmetrize(grad);
      return m.lambda() * (std::isnan(theta) ? trace(eps) : theta) *
               unit_symmetric_tensor<3>() +
             2 * m.mu() * eps;
    }

    /**
     * The projected dilatation Pi(div u) in the cells of master faces of
     * mixed bodies, at a point of the cell's reference coordinates. The cell
     * is known by its face only (support points and DoFs, possibly of another
     * rank), so its geometry is the isoparametric one of the support points,
     * as in the projections onto it; M and B on p + 1 Gauss points per
     * direction as in the assembly.
     */
    class MasterDilatation
    {
    public:
      MasterDilatation(const ElasticSystem                 &system,
                       const TrilinosWrappers::MPI::Vector &ghosted)
        : system(system)
        , ghosted(ghosted)
      {}

      /** NaN if the face's body does not have the mixed formulation. */
      double
      value(const unsigned int face_index,
            const MasterFace  &face,
            const Point<3>    &unit)
      {
        if (!system.mixed(face.body))
          return std::numeric_limits<double>::quiet_NaN();
        const Degree &d  = degree(face.degree);
        auto          it = coefficients.find(face_index);
        if (it == coefficients.end())
          it = coefficients.emplace(face_index, project(d, face)).first;
        double v = 0;
        for (unsigned int a = 0; a < it->second.size(); ++a)
          v += it->second[a] * d.pressure.shape_value(a, unit);
        return v;
      }

    private:
      struct Degree
      {
        Degree(const unsigned int p)
          : shapes(p)
          , pressure(p - 1)
          , quadrature(p + 1)
        {
          values.resize(quadrature.size());
          gradients.resize(quadrature.size());
          pressure_values.reinit(pressure.n_dofs_per_cell(), quadrature.size());
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              shapes.evaluate(quadrature.point(q), values[q], &gradients[q]);
              for (unsigned int a = 0; a < pressure.n_dofs_per_cell(); ++a)
                pressure_values(a, q) =
                  pressure.shape_value(a, quadrature.point(q));
            }
        }
        ShapeEvaluator                         shapes;
        FE_DGP<3>                              pressure;
        QGauss<3>                              quadrature;
        std::vector<std::vector<double>>       values;
        std::vector<std::vector<Tensor<1, 3>>> gradients;
        FullMatrix<double>                     pressure_values;
      };

      const Degree &
      degree(const unsigned int p)
      {
        auto &d = degrees[p];
        if (!d)
          d = std::make_unique<Degree>(p);
        return *d;
      }

      Vector<double>
      project(const Degree &d, const MasterFace &face) const
      {
        const unsigned int n  = face.points.size(),
                           np = d.pressure.n_dofs_per_cell();
        FullMatrix<double> m(np, np);
        Vector<double>     b(np), c(np);
        for (unsigned int q = 0; q < d.quadrature.size(); ++q)
          {
            Tensor<2, 3> jacobian;
            for (unsigned int k = 0; k < n; ++k)
              for (unsigned int i = 0; i < 3; ++i)
                jacobian[i] += face.points[k][i] * d.gradients[q][k];
            const double jxw = determinant(jacobian) * d.quadrature.weight(q);
            const Tensor<2, 3> inverse_transpose = transpose(invert(jacobian));
            double             div               = 0;
            for (unsigned int k = 0; k < n; ++k)
              {
                const Tensor<1, 3> g = inverse_transpose * d.gradients[q][k];
                for (unsigned int i = 0; i < 3; ++i)
                  div += ghosted(face.dofs[i * n + k]) * g[i];
              }
            for (unsigned int a = 0; a < np; ++a)
              {
                const double qa = d.pressure_values(a, q) * jxw;
                b[a] += qa * div;
                for (unsigned int e = 0; e < np; ++e)
                  m(a, e) += qa * d.pressure_values(e, q);
              }
          }
        FullMatrix<double> inverse(np, np);
        inverse.invert(m);
        inverse.vmult(c, b);
        return c;
      }

      const ElasticSystem                            &system;
      const TrilinosWrappers::MPI::Vector            &ghosted;
      std::map<unsigned int, std::unique_ptr<Degree>> degrees;
      std::map<unsigned int, Vector<double>>          coefficients;
    };
  } // namespace

  std::vector<TieJumps>
  evaluate_tie_jumps(
    const ElasticSystem                                           &system,
    const Ties                                                    &ties,
    const TrilinosWrappers::MPI::Vector                           &ghosted,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const bool rigid_correction)
  {
    std::vector<TieJumps> jumps(ties.pairs.size());
    MasterDilatation      master_dilatation(system, ghosted);
    const auto            value = [&ghosted](const types::global_dof_index i) {
      return ghosted(i);
    };
    const NodeToFaceRule rule(rigid_correction);

    // at the slave nodes
    std::set<types::global_dof_index> tied_nodes;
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
        const unsigned int ns    = body.scalar_fe.n_dofs_per_cell();
        const bool         mixed = system.mixed(s);
        Vector<double>     local(body.fe.n_dofs_per_cell()), dilatation;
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
                        const auto local =
                          indices[body.fe.component_to_system_index(0, k)];
                        const auto g = system.dof_map.to_global(s, local);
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
                      const Point<3> &x    = fv.quadrature_point(q);
                      double          best = std::numeric_limits<double>::max();
                      Projection      bp;
                      unsigned int    bf = 0;
                      for (const auto &p : ties.pairs)
                        if (p.slave == s)
                          for (const unsigned int fi : ties.surface.candidates(
                                 x, 0.1 * cell->face(f)->diameter(), p.master))
                            {
                              const Projection proj =
                                ties.surface.project(ties.surface.faces[fi],
                                                     x,
                                                     1e-6);
                              if (proj.converged && proj.inside &&
                                  proj.distance < best)
                                {
                                  best = proj.distance;
                                  bp   = proj;
                                  bf   = fi;
                                }
                            }
                      if (best == std::numeric_limits<double>::max())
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

    for (auto &j : jumps)
      {
        j.max_node_jump = Utilities::MPI::max(j.max_node_jump, system.comm);
        j.max_node_jump_plain =
          Utilities::MPI::max(j.max_node_jump_plain, system.comm);
        j.max_between_jump =
          Utilities::MPI::max(j.max_between_jump, system.comm);
        j.max_traction_jump =
          Utilities::MPI::max(j.max_traction_jump, system.comm);
        j.max_traction = Utilities::MPI::max(j.max_traction, system.comm);
        j.rms_traction_jump =
          Utilities::MPI::sum(j.rms_traction_jump, system.comm);
        j.n_points = Utilities::MPI::sum(j.n_points, system.comm);
        j.rms_traction_jump =
          j.n_points > 0 ? std::sqrt(j.rms_traction_jump / j.n_points) : 0.;
      }
    return jumps;
  }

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
    MasterDilatation master_dilatation(system, ghosted);
    const MPI_Comm   comm = system.comm;

    // lumped areas (integral of the slave shape function over the slave
    // faces whose nodes are all tied or constrained) and nodal stresses on
    // the slave side, summed over the cells around each node: component c of
    // node k goes to its DoF c (areas and counts: DoF 0 of two vectors)
    using Vec = LinearAlgebra::distributed::Vector<double>;
    Vec area(system.dof_map.locally_owned, system.relevant_dofs, comm);
    Vec count(area), normal_stress(area), shear_stress(area), rim(area);
    std::set<types::global_dof_index> tied_dof0;
    for (const auto &node : ties.nodes)
      if (node.tied)
        tied_dof0.insert(node.dofs[0]);
    for (unsigned int s = 0; s < system.bodies.size(); ++s)
      {
        if (!ties.is_slave(s))
          continue;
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
                            s,
                            indices[body.fe.component_to_system_index(0, k)]);
                          const bool owned =
                            system.dof_map.locally_owned.is_element(g);
                          const bool tied = tied_dof0.count(g) > 0;
                          any_tied        = any_tied || tied;
                          all_tied =
                            owned ?
                              tied || system.constraints.is_constrained(g) :
                              system.constraints.is_constrained(g);
                        }
                    if (!all_tied || !any_tied)
                      {
                        // a boundary face beside the joint: its nodes on
                        // the joint are its rim
                        for (unsigned int k = 0; k < ns; ++k)
                          if (body.scalar_fe.has_support_on_face(k, f))
                            rim(system.dof_map.to_global(
                              s,
                              indices[body.fe.component_to_system_index(0,
                                                                        k)])) +=
                              1;
                        continue;
                      }
                    fface.reinit(cell, f);
                    if (!gradients_done)
                      {
                        fnodes.reinit(cell);
                        fnodes[FEValuesExtractors::Vector(0)]
                          .get_function_gradients(u[s], grads);
                        if (mixed)
                          {
                            cell->get_dof_values(u[s], local);
                            system.cell_dilatation(body,
                                                   cell,
                                                   local,
                                                   dilatation);
                          }
                        gradients_done = true;
                      }
                    for (unsigned int k = 0; k < ns; ++k)
                      if (body.scalar_fe.has_support_on_face(k, f))
                        {
                          const unsigned int i0 =
                            body.fe.component_to_system_index(0, k);
                          double a = 0;
                          for (unsigned int q = 0;
                               q < fface.n_quadrature_points;
                               ++q)
                            a += fface.shape_value(i0, q) * fface.JxW(q);
                          std::array<types::global_dof_index, 3> g;
                          for (unsigned int c = 0; c < 3; ++c)
                            g[c] = system.dof_map.to_global(
                              s,
                              indices[body.fe.component_to_system_index(c, k)]);
                          area(g[0]) += a;
                          count(g[0]) += 1;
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
                              normal_stress(g[c]) += sigma[c][c];
                              shear_stress(g[c]) += sigma[c][(c + 1) % 3];
                            }
                        }
                  }
            }
      }
    for (Vec *v : {&area, &count, &normal_stress, &shear_stress, &rim})
      v->compress(VectorOperation::add);

    // a hanging node on the tied face passes its lumped area to the DoFs of
    // its coarse face with the weights of its line, as it passes its force
    Vec hanging_area(area);
    hanging_area = 0;
    for (const auto &h : system.hanging_lines)
      if (system.dof_map.locally_owned.is_element(h.first) &&
          tied_dof0.count(h.first) > 0)
        for (const auto &e : h.second)
          hanging_area(e.first) += e.second * area(h.first);
    hanging_area.compress(VectorOperation::add);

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
        // the interface force sums every tied component; a component held by
        // a support (a slave node on a clamped or roller edge) has no tie
        // line, its residual is the support's reaction: the node's traction
        // is then not measured, its tied components' forces still count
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
        tn.area =
          (la != line_area.end() && la->second > 0 ? la->second :
                                                     area(node.dofs[0])) +
          hanging_area(node.dofs[0]);
        if (!complete || !(tn.area > 0) || !(count(node.dofs[0]) > 0))
          continue;
        tn.index                 = n;
        tn.pair                  = pair;
        tn.rim                   = rim(node.dofs[0]) > 0;
        tn.lambda                = r / tn.area;
        tn.normal                = -node.projection.normal;
        const double          nc = count(node.dofs[0]);
        SymmetricTensor<2, 3> sigma;
        for (unsigned int c = 0; c < 3; ++c)
          {
            sigma[c][c]           = normal_stress(node.dofs[c]) / nc;
            sigma[c][(c + 1) % 3] = shear_stress(node.dofs[c]) / nc;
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
    // where the largest misfits are, the same on any number of ranks and
    // processors: among the nodes within 1e-3 of the largest value (equal
    // up to round-off in a symmetric scene), the one first in x, y, z
    const auto first = [](const Point<3> &a, const Point<3> &b) {
      return std::lexicographical_compare(&a[0], &a[0] + 3, &b[0], &b[0] + 3);
    };
    const auto locate = [&](const unsigned int pair,
                            const bool         master,
                            Point<3>          &at,
                            bool              &on_rim) {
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
    };
    for (unsigned int i = 0; i < result.pairs.size(); ++i)
      {
        auto &p = result.pairs[i];
        locate(i, false, p.max_slave_misfit_at, p.max_slave_misfit_on_rim);
        locate(i, true, p.max_master_misfit_at, p.max_master_misfit_on_rim);
      }
    return result;
  }
} // namespace meshtie
