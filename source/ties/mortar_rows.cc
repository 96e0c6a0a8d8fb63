/**
 * The dual mortar equations of the tied slave DoFs: every slave face this
 * rank owns integrated against the master faces it meets (build_mortar_rows),
 * then the rows summed on their owners and turned into constraint lines
 * (finish_mortar_lines), with the integration-error estimate of curved faces.
 */
#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi.templates.h>

#include <deal.II/fe/fe_values.h>

#include <deal.II/lac/la_parallel_vector.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/ties/mortar.h>
#include <meshtie/ties/ties.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace meshtie
{
  namespace
  {
    /**
     * The change of the coefficients c_ij = M_ij / D_i of every row of one
     * face between two integrations of the face, sum_j |c_ij - c'_ij| (the
     * coefficients of a row sum to one, so this is relative), times D_i,
     * into the rows of @p a.
     */
    void
    coefficient_change(std::map<types::global_dof_index, MortarRow> &a,
                       std::map<types::global_dof_index, MortarRow> &b)
    {
      for (auto &ra : a)
        {
          auto       it = b.find(ra.first);
          MortarRow  empty;
          MortarRow &rb = (it == b.end() ? empty : it->second);
          ra.second.compress();
          rb.compress();
          const double da = ra.second.d, db = rb.d;
          if (!(da > 0) || !(db > 0))
            {
              ra.second.change = std::abs(da);
              continue;
            }
          double sum = 0;
          auto   ea = ra.second.entries.begin(), eb = rb.entries.begin();
          while (ea != ra.second.entries.end() || eb != rb.entries.end())
            if (eb == rb.entries.end() ||
                (ea != ra.second.entries.end() && ea->first < eb->first))
              sum += std::abs((ea++)->second / da);
            else if (ea == ra.second.entries.end() || eb->first < ea->first)
              sum += std::abs((eb++)->second / db);
            else
              {
                sum += std::abs(ea->second / da - eb->second / db);
                ++ea;
                ++eb;
              }
          ra.second.change = std::abs(da) * sum;
        }
    }

    /** Sum @p b into @p a. */
    void
    add_row(MortarRow &a, const MortarRow &b)
    {
      a.d += b.d;
      a.d_full += b.d_full;
      a.moment += b.moment;
      a.change += b.change;
      a.entries.insert(a.entries.end(), b.entries.begin(), b.entries.end());
    }

    /** Rows of DoFs owned elsewhere go to their owners, summed there. */
    void
    send_rows_to_owners(const GlobalDoFMap                           &dof_map,
                        const MPI_Comm                                comm,
                        std::map<types::global_dof_index, MortarRow> &rows)
    {
      const unsigned int my_rank = Utilities::MPI::this_mpi_process(comm);
      std::map<unsigned int,
               std::vector<std::pair<types::global_dof_index, MortarRow>>>
        send;
      for (auto it = rows.begin(); it != rows.end();)
        {
          const unsigned int owner = dof_map.owner(it->first);
          if (owner != my_rank)
            {
              it->second.compress();
              send[owner].emplace_back(it->first, std::move(it->second));
              it = rows.erase(it);
            }
          else
            ++it;
        }
      if (Utilities::MPI::n_mpi_processes(comm) > 1)
        for (const auto &from : Utilities::MPI::some_to_some(comm, send))
          for (const auto &r : from.second)
            add_row(rows[r.first], r.second);
    }

    /**
     * The rigid-rotation correction of the row of component @p c of slave
     * node @p node (master face @p mf): + W_m(x_p) R_i, the coefficient of
     * u_{k,e} is 1/2 (delta_ce grad phi_k . R - d_c phi_k R_e).
     */
    void
    add_rigid_correction(const SlaveNode   &node,
                         const unsigned int c,
                         const MasterFace  &mf,
                         MortarRow         &row)
    {
      const unsigned int  nsm = node.projection.values.size();
      const Tensor<1, 3> &R   = row.moment;
      for (unsigned int k = 0; k < nsm; ++k)
        {
          const Tensor<1, 3> &g = node.projection.gradients[k];
          for (unsigned int e = 0; e < 3; ++e)
            {
              const double w = 0.5 * ((c == e ? g * R : 0.) - g[c] * R[e]);
              if (w != 0)
                row.entries.emplace_back(mf.dofs[e * nsm + k], w);
            }
        }
    }
  } // namespace

  void
  Ties::build_mortar_rows(
    const unsigned int                                  s,
    const std::vector<unsigned int>                    &pair_ids,
    const std::function<bool(types::global_dof_index)> &is_constrained,
    std::map<types::global_dof_index, MortarRow>       &rows)
  {
    const Body &body = *bodies[s];
    // which nodes are tied (decided by their owners), known on every face here
    LinearAlgebra::distributed::Vector<double> tied_flag(
      body.locally_owned_dofs, body.locally_relevant_dofs, comm);
    for (const auto &node : nodes)
      if (node.body == s && node.tied && is_mortar(node))
        tied_flag(dof_map.owned_to_local(s, node.dofs[0])) = 1.;
    tied_flag.update_ghost_values();

    const double cos_angle =
      std::cos(parameters.normal_angle * numbers::PI / 180.);
    const auto make_integrator = [&](const unsigned int pieces,
                                     const bool         element_based) {
      return std::make_unique<MortarIntegrator>(surface,
                                                parameters.rigid_correction,
                                                pieces,
                                                element_based,
                                                cos_angle,
                                                [this](const double diameter) {
                                                  return 3 * gap_length(
                                                               diameter) +
                                                         1e-12 * diameter;
                                                });
    };
    const auto integrator_ptr =
      make_integrator(parameters.mortar_edge_subdivisions,
                      parameters.mortar_element_based);
    const MortarIntegrator &integrator = *integrator_ptr;
    // the same integration with half the pieces per master edge, on the faces
    // that are not integrated exactly: an estimate of the integration error
    const unsigned int                half_pieces = integrator.pieces() / 2;
    std::unique_ptr<MortarIntegrator> half;
    if (parameters.mortar_error_estimate && !parameters.mortar_element_based &&
        half_pieces >= 1)
      half = make_integrator(half_pieces, false);
    mortar_pieces = integrator.pieces();

    const unsigned int                   ns = body.scalar_fe.n_dofs_per_cell();
    FEValues<3>                          fv(body.mapping(),
                   body.scalar_fe,
                   Quadrature<3>(body.scalar_fe.get_unit_support_points()),
                   update_quadrature_points);
    std::vector<types::global_dof_index> local(body.fe.n_dofs_per_cell());
    for (const auto &cell : body.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned() && cell->at_boundary())
        {
          bool       evaluated = false;
          MasterFace sf;
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                on_surface(s, cell->face(f)->boundary_id()))
              {
                const auto &fn =
                  integrator.face_nodes(body.parameters.fe_degree, f);
                cell->get_dof_indices(local);
                const std::vector<bool> tied = tied_face_components(
                  s,
                  fn,
                  local,
                  [&](const types::global_dof_index i) {
                    return tied_flag(i) > 0.5;
                  },
                  is_constrained);
                const bool any =
                  std::find(tied.begin(), tied.end(), true) != tied.end();
                if (!any)
                  continue;
                if (!evaluated)
                  {
                    fv.reinit(typename Triangulation<3>::cell_iterator(cell));
                    sf.points = fv.get_quadrature_points();
                    sf.dofs.resize(3 * ns);
                    for (unsigned int c = 0; c < 3; ++c)
                      for (unsigned int k = 0; k < ns; ++k)
                        sf.dofs[c * ns + k] = dof_map.to_global(
                          s, local[body.fe.component_to_system_index(c, k)]);
                    sf.body   = s;
                    sf.degree = body.parameters.fe_degree;
                    evaluated = true;
                  }
                sf.face_no  = f;
                sf.center   = cell->face(f)->center(true);
                sf.diameter = cell->face(f)->diameter();
                integrate_slave_face(
                  sf, fn, ns, tied, pair_ids, integrator, half.get(), rows);
              }
        }
  }

  std::vector<bool>
  Ties::tied_face_components(
    const unsigned int                                  s,
    const std::vector<unsigned int>                    &fn,
    const std::vector<types::global_dof_index>         &local,
    const std::function<bool(types::global_dof_index)> &is_tied,
    const std::function<bool(types::global_dof_index)> &is_constrained) const
  {
    const Body       &body = *bodies[s];
    std::vector<bool> tied(3 * fn.size(), false);
    for (unsigned int j = 0; j < fn.size(); ++j)
      {
        const auto x_local = local[body.fe.component_to_system_index(0, fn[j])];
        if (!is_tied(x_local))
          continue;
        // a node with every component given (a clamp) has no dual
        // function: it is given to its neighbours, whose equations
        // take its values. A node with some components free (a
        // roller, in any orientation) keeps its dual functions, the
        // equations of its constrained components are dropped for
        // the roller's (Dirichlet wins): giving them away would
        // make the neighbours' equations refer to components that a
        // roller normal to a face not aligned with the axes couples
        // to the node's tied ones, a cycle of constraints, and
        // would make the answer depend on the orientation of the
        // scene
        bool all_constrained = true;
        for (unsigned int c = 0; c < 3; ++c)
          all_constrained =
            all_constrained &&
            is_constrained(dof_map.to_global(
              s, local[body.fe.component_to_system_index(c, fn[j])]));
        // a hanging node keeps its dual function: the face's dual
        // basis stays biorthogonal to all its shape functions, and
        // the node's equation goes to its coarse edge's DoFs
        // (distribute_hanging_rows)
        if (hanging(dof_map.to_global(
              s, local[body.fe.component_to_system_index(0, fn[j])])))
          all_constrained = false;
        for (unsigned int c = 0; c < 3; ++c)
          tied[c * fn.size() + j] = !all_constrained;
      }
    return tied;
  }

  void
  Ties::integrate_slave_face(const MasterFace                &sf,
                             const std::vector<unsigned int> &fn,
                             const unsigned int               ns,
                             const std::vector<bool>         &tied,
                             const std::vector<unsigned int> &pair_ids,
                             const MortarIntegrator          &integrator,
                             const MortarIntegrator          *half,
                             std::map<types::global_dof_index, MortarRow> &rows)
  {
    std::map<types::global_dof_index, MortarRow> face_rows, half_rows;
    std::vector<unsigned int>                    candidates;
    for (const unsigned int pi : pair_ids)
      {
        const unsigned int m = pairs[pi].master;
        const auto         c =
          surface.candidates(sf.center,
                             0.5 * sf.diameter +
                               3 * gap_length(max_face_diameter[m]) +
                               1e-12 * sf.diameter,
                             m);
        candidates.insert(candidates.end(), c.begin(), c.end());
      }
    const MortarFaceResult r =
      integrator.integrate(sf, candidates, tied, face_rows);
    give_hanging_rows(sf.dofs, fn, ns, face_rows);
    if (!r.exact && half)
      {
        half_rows.clear();
        half->integrate(sf, candidates, tied, half_rows);
        give_hanging_rows(sf.dofs, fn, ns, half_rows);
        coefficient_change(face_rows, half_rows);
        ++mortar_curved_faces;
      }
    for (const auto &fr : face_rows)
      add_row(rows[fr.first], fr.second);
    for (const unsigned int pi : pair_ids)
      {
        const auto it = r.covered_area.find(pairs[pi].master);
        if (it != r.covered_area.end())
          {
            pairs[pi].mortar_area += it->second;
            pairs[pi].mortar_faces += 1;
          }
      }
    mortar_dropped_segments += r.dropped_segments;
    mortar_unstable += r.unstable_nodes;
  }

  void
  Ties::finish_mortar_lines(
    std::map<types::global_dof_index, MortarRow>       &rows,
    const std::function<bool(types::global_dof_index)> &is_constrained)
  {
    send_rows_to_owners(dof_map, comm, rows);
    // the owned tied nodes by the global index of each of their DoFs
    std::map<types::global_dof_index,
             std::pair<const SlaveNode *, unsigned int>>
      node_of;
    for (const auto &node : nodes)
      if (node.tied && is_mortar(node))
        for (unsigned int c = 0; c < 3; ++c)
          node_of[node.dofs[c]] = {&node, c};
    // the slave faces that overlap each pair's master, over all ranks
    std::vector<unsigned long long> overlapping(pairs.size());
    for (unsigned int pi = 0; pi < pairs.size(); ++pi)
      overlapping[pi] = Utilities::MPI::sum(pairs[pi].mortar_faces, comm);
    // a tied node none of whose free DoFs has a row: no face around it
    // overlaps the master (it meets the master along an edge or at a point,
    // within the tolerances): there is no area to tie, so it is not tied.
    // A node whose own master overlaps no slave face at all but whose DoFs
    // are tied through the faces of other masters (a panel's edge on a
    // plate's rim, its faces on the rails) is tied, but not to that master.
    for (auto &node : nodes)
      if (node.tied && is_mortar(node))
        {
          const unsigned int pi = pair_index(node.body, node.master);
          if (overlapping[pi] == 0)
            {
              bool with_row = false;
              for (unsigned int c = 0; c < 3; ++c)
                with_row = with_row || rows.count(node.dofs[c]) > 0;
              if (with_row)
                {
                  node.edge_only = true;
                  pairs[pi].tied -= 1;
                  pairs[pi].edge_only += 1;
                  continue;
                }
            }
          unsigned int free = 0, with_row = 0;
          for (unsigned int c = 0; c < 3; ++c)
            if (!is_constrained(node.dofs[c]))
              {
                ++free;
                with_row += rows.count(node.dofs[c]);
              }
          if (free > 0 && with_row == 0)
            {
              node.tied             = false;
              node.edge_only        = true;
              TiePairStatistics &st = pairs[pair_index(node.body, node.master)];
              st.tied -= 1;
              st.edge_only += 1;
              for (unsigned int c = 0; c < 3; ++c)
                node_of.erase(node.dofs[c]);
            }
        }
    // a tied DoF without a row: every face around it lost its overlap
    for (const auto &n : node_of)
      if (!is_constrained(n.first) && rows.find(n.first) == rows.end())
        ++mortar_weak_nodes;
    for (auto &r : rows)
      {
        if (is_constrained(r.first))
          // a roller's component (see build_mortar_rows): the roller wins
          continue;
        MortarRow &row = r.second;
        if (parameters.rigid_correction && row.moment.norm() > 0)
          {
            const auto it = node_of.find(r.first);
            AssertThrow(it != node_of.end(), ExcInternalError());
            add_rigid_correction(*it->second.first,
                                 it->second.second,
                                 surface.faces[it->second.first->face],
                                 row);
          }
        if (!(row.d > 1e-2 * row.d_full))
          {
            // the node's tied faces are barely covered: a constraint would be
            // ill-conditioned, so the node stays free (reported)
            ++mortar_weak_nodes;
            continue;
          }
        row.compress();
        mortar_integration_change =
          std::max(mortar_integration_change, row.change / row.d);
        TieLine line;
        line.row   = r.first;
        line.area  = row.d;
        double big = 0;
        for (const auto &e : row.entries)
          big = std::max(big, std::abs(e.second));
        for (const auto &e : row.entries)
          if (std::abs(e.second) > 1e-14 * big && e.first != r.first)
            line.entries.emplace_back(e.first, e.second / row.d);
        lines.push_back(std::move(line));
      }
    mortar_weak_nodes = Utilities::MPI::sum(mortar_weak_nodes, comm);
    mortar_hanging_unshared =
      Utilities::MPI::sum(mortar_hanging_unshared, comm);
    mortar_dropped_segments =
      Utilities::MPI::sum(mortar_dropped_segments, comm);
    mortar_unstable     = Utilities::MPI::sum(mortar_unstable, comm);
    mortar_curved_faces = Utilities::MPI::sum(mortar_curved_faces, comm);
    mortar_integration_change =
      Utilities::MPI::max(mortar_integration_change, comm);
    for (unsigned int pi = 0; pi < pairs.size(); ++pi)
      {
        pairs[pi].mortar_area =
          Utilities::MPI::sum(pairs[pi].mortar_area, comm);
        pairs[pi].mortar_faces = overlapping[pi];
      }
  }
} // namespace meshtie
