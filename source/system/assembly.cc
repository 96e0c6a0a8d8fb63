#include <deal.II/base/quadrature_lib.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_dgp.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <deal.II/numerics/vector_tools.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/expressions.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/matrix_free_operator.h>
#include <meshtie/system/pressure_blocks.h>

#include <sstream>

#include "assembly_scratch.h"

// The cell kernels and the assemblies of the elastic system: stiffness and
// loads (with the mixed formulation's pressure blocks), the loads of the
// matrix-free operator, the mass matrix.
namespace meshtie
{
  void
  ElasticSystem::cell_matrix_and_rhs(
    const Body                                &body,
    const DoFHandler<3>::active_cell_iterator &cell,
    FullMatrix<double>                        &k,
    Vector<double>                            &f,
    const bool                                 want_matrix,
    CellDilatation                            *split) const
  {
    AssemblyScratch &s = *scratch[body.index];

    const BodyLoads   &l  = loads[body.index];
    const unsigned int n  = body.fe.n_dofs_per_cell();
    const unsigned int ns = body.scalar_fe.n_dofs_per_cell();
    FEValues<3>       &fv = s.fe_values;
    fv.reinit(typename Triangulation<3>::cell_iterator(cell));
    const unsigned int nq = fv.n_quadrature_points;

    f.reinit(n);
    if (want_matrix)
      {
        k.reinit(n, n);
        // G = D^T D with D(q, a*ns + k) = dN_k/dx_a (q) sqrt(JxW_q)
        s.d.reinit(nq, 3 * ns);
        for (unsigned int q = 0; q < nq; ++q)
          {
            const double w = std::sqrt(fv.JxW(q));
            for (unsigned int kk = 0; kk < ns; ++kk)
              {
                const Tensor<1, 3> &g = fv.shape_grad(kk, q);
                for (unsigned int a = 0; a < 3; ++a)
                  s.d(q, a * ns + kk) = g[a] * w;
              }
          }
        s.g.reinit(3 * ns, 3 * ns);
        s.d.Tmmult(s.g, s.d);
        // the mixed formulation: lambda acts on the projected dilatation only
        const bool   mixed  = s.pressure_fe != nullptr;
        const double lambda = mixed ? 0. : body.material.lambda(),
                     mu     = body.material.mu();
        for (unsigned int i = 0; i < n; ++i)
          {
            const unsigned int ci = s.component[i], ki = s.base[i];
            for (unsigned int j = 0; j < n; ++j)
              {
                const unsigned int cj = s.component[j], kj = s.base[j];
                double v = lambda * s.g(ci * ns + ki, cj * ns + kj) +
                           mu * s.g(cj * ns + ki, ci * ns + kj);
                if (ci == cj)
                  v += mu * (s.g(ki, kj) + s.g(ns + ki, ns + kj) +
                             s.g(2 * ns + ki, 2 * ns + kj));
                k(i, j) = v;
              }
          }
        if (mixed)
          {
            CellDilatation &blocks = split ? *split : s.blocks;
            s.dilatation_blocks(blocks);
            if (!split)
              {
                // Kbar = A + lambda B^T M^-1 B
                s.inverse_mass.reinit(blocks.m.m(), blocks.m.n());
                s.inverse_mass.invert(blocks.m);
                s.mb.reinit(blocks.m.m(), n);
                s.inverse_mass.mmult(s.mb, blocks.b);
                s.mb *= body.material.lambda();
                blocks.b.Tmmult(k, s.mb, true);
              }
          }
      }

    // volume loads
    const bool has_gravity = l.gravity_force.norm() > 0;
    if (l.body_force || has_gravity)
      {
        s.load_values.resize(nq, Vector<double>(3));
        if (l.body_force)
          l.body_force->vector_value_list(fv.get_quadrature_points(),
                                          s.load_values);
        else
          for (auto &v : s.load_values)
            v = 0;
        for (unsigned int q = 0; q < nq; ++q)
          for (unsigned int i = 0; i < n; ++i)
            f(i) += fv.shape_value(s.base[i], q) *
                    (s.load_values[q][s.component[i]] +
                     l.gravity_force[s.component[i]]) *
                    fv.JxW(q);
      }

    // surface loads
    if (!l.traction.empty() || !l.pressure.empty())
      for (const auto face : cell->face_indices())
        if (cell->face(face)->at_boundary())
          {
            const auto id = cell->face(face)->boundary_id();
            const auto t  = l.traction.find(id);
            const auto p  = l.pressure.find(id);
            if (t == l.traction.end() && p == l.pressure.end())
              continue;
            FEFaceValues<3> &ffv = s.fe_face_values;
            ffv.reinit(typename Triangulation<3>::cell_iterator(cell), face);
            const unsigned int nfq = ffv.n_quadrature_points;
            for (unsigned int q = 0; q < nfq; ++q)
              {
                Tensor<1, 3> load;
                if (t != l.traction.end())
                  for (unsigned int c = 0; c < 3; ++c)
                    load[c] = t->second->value(ffv.quadrature_point(q), c);
                else
                  load = -p->second->value(ffv.quadrature_point(q)) *
                         ffv.normal_vector(q);
                for (unsigned int i = 0; i < n; ++i)
                  f(i) += ffv.shape_value(s.base[i], q) * load[s.component[i]] *
                          ffv.JxW(q);
              }
          }

    // point forces: N_i(x) F
    if (!l.point_forces.empty())
      {
        const auto it = l.point_forces.find(cell->id());
        if (it != l.point_forces.end())
          for (const auto &pf : it->second)
            for (unsigned int i = 0; i < n; ++i)
              f(i) += body.scalar_fe.shape_value(s.base[i], pf.first) *
                      pf.second[s.component[i]];
      }
  }

  void
  ElasticSystem::reset_scratch()
  {
    // FEValues with the bodies' final geometry (after any node adjustment)
    scratch.clear();
    for (const auto &body : bodies)
      scratch.push_back(std::make_unique<AssemblyScratch>(*body));
    // the point forces, on the cells that hold their points now
    for (auto &l : loads)
      l.point_forces.clear();
    point_force_bodies.clear();
    for (unsigned int k = 0; k < point_forces.size(); ++k)
      {
        const PointForce   &pf = point_forces[k];
        const PointLocation at = locate_point(bodies, pf.point, comm);
        if (!at.found)
          {
            std::ostringstream o;
            o << "Subsection Loads, entry 'Point forces': the point ("
              << pf.point[0] << ", " << pf.point[1] << ", " << pf.point[2]
              << ") of force " << k + 1 << " lies in no body (the nearest, '"
              << bodies[at.nearest_body]->parameters.name << "', is "
              << at.distance
              << " away). A point force acts on the body that holds its "
                 "point: give a point inside a body or on its surface.";
            throw InputError(o.str());
          }
        point_force_bodies.push_back(at.body);
        if (at.mine)
          loads[at.body].point_forces[at.cell->id()].emplace_back(at.unit,
                                                                  pf.force);
      }
  }

  void
  ElasticSystem::assemble(const bool pressure_blocks)
  {
    reset_scratch();
    matrix = 0;
    rhs    = 0;
    pressure.reset();
    if (pressure_blocks && any_mixed())
      pressure = std::make_unique<PressureBlocks>(*this);
    FullMatrix<double>                   k;
    Vector<double>                       f, prescribed, c, share;
    CellDilatation                       blocks;
    std::vector<types::global_dof_index> indices;
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const Body        &body  = *bodies[b];
        const bool         split = pressure && mixed(b);
        const unsigned int n     = body.fe.n_dofs_per_cell();
        indices.resize(n);
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell_matrix_and_rhs(
                body, cell, k, f, true, split ? &blocks : nullptr);
              cell->get_dof_indices(indices);
              dof_map.to_global(b, indices);
              if (split)
                {
                  // the prescribed displacements' share through the pressure:
                  // f -= lambda B^T M^-1 B u_0 (A's share is taken below)
                  prescribed.reinit(n);
                  bool any = false;
                  for (unsigned int i = 0; i < n; ++i)
                    if (constraints.is_inhomogeneously_constrained(indices[i]))
                      {
                        prescribed[i] =
                          constraints.get_inhomogeneity(indices[i]);
                        any = true;
                      }
                  if (any)
                    {
                      scratch[b]->project_dilatation(blocks, prescribed, c);
                      share.reinit(n);
                      blocks.b.Tvmult(share, c);
                      f.add(-body.material.lambda(), share);
                    }
                  pressure->add_cell(
                    b, cell->active_cell_index(), blocks.m, blocks.b, indices);
                }
              constraints.distribute_local_to_global(
                k, f, indices, matrix, rhs);
            }
      }
    matrix.compress(VectorOperation::add);
    rhs.compress(VectorOperation::add);
    if (pressure)
      pressure->compress();
  }

  void
  ElasticSystem::cell_dilatation(
    const Body                                &body,
    const DoFHandler<3>::active_cell_iterator &cell,
    const Vector<double>                      &u_local,
    Vector<double>                            &c) const
  {
    AssemblyScratch &s = *scratch[body.index];
    Assert(s.pressure_fe, ExcInternalError());
    s.fe_values.reinit(typename Triangulation<3>::cell_iterator(cell));
    s.dilatation_blocks(s.blocks);
    s.project_dilatation(s.blocks, u_local, c);
  }

  double
  ElasticSystem::dilatation_value(const Body           &body,
                                  const Vector<double> &c,
                                  const Point<3>       &unit) const
  {
    const AssemblyScratch &s = *scratch[body.index];
    double                 v = 0;
    for (unsigned int a = 0; a < c.size(); ++a)
      v += c[a] * s.pressure_fe->shape_value(a, unit);
    return v;
  }

  void
  ElasticSystem::assemble_matrix_free()
  {
    reset_scratch();
    matrix.clear();
    rhs.reinit(dof_map.locally_owned, comm);
    FullMatrix<double>                   k;
    Vector<double>                       f;
    std::vector<types::global_dof_index> indices;
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const Body &body = *bodies[b];
        indices.resize(body.fe.n_dofs_per_cell());
        // only cells with loads contribute (no FEValues for the others)
        const BodyLoads &l      = loads[b];
        const bool volume_loads = l.body_force || l.gravity_force.norm() > 0;
        const auto loaded =
          [&](const DoFHandler<3>::active_cell_iterator &cell) {
            if (volume_loads || l.point_forces.count(cell->id()) > 0)
              return true;
            for (const auto face : cell->face_indices())
              if (cell->face(face)->at_boundary() &&
                  (l.traction.count(cell->face(face)->boundary_id()) > 0 ||
                   l.pressure.count(cell->face(face)->boundary_id()) > 0))
                return true;
            return false;
          };
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned() && loaded(cell))
            {
              cell_matrix_and_rhs(body, cell, k, f, false);
              cell->get_dof_indices(indices);
              dof_map.to_global(b, indices);
              constraints.distribute_local_to_global(f, indices, rhs);
            }
      }
    rhs.compress(VectorOperation::add);
    matrix_free = std::make_unique<MatrixFreeElasticOperator>(*this);
    matrix_free->condensed_rhs(rhs);
  }

  void
  ElasticSystem::assemble_mass(const bool                      lumped,
                               TrilinosWrappers::SparseMatrix &mass) const
  {
    mass.reinit(matrix);
    mass = 0;
    FullMatrix<double>                   m, scalar;
    std::vector<types::global_dof_index> indices;
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const Body         &body = *bodies[b];
        const unsigned int  p    = body.parameters.fe_degree;
        const Quadrature<3> q    = mass_quadrature(p, lumped);
        FEValues<3>         fv(body.mapping(),
                       body.scalar_fe,
                       q,
                       update_values | update_JxW_values);
        const unsigned int  n   = body.fe.n_dofs_per_cell();
        const unsigned int  ns  = body.scalar_fe.n_dofs_per_cell();
        const double        rho = body.material.density;
        m.reinit(n, n);
        scalar.reinit(ns, ns);
        indices.resize(n);
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fv.reinit(typename Triangulation<3>::cell_iterator(cell));
              scalar = 0;
              for (unsigned int qp = 0; qp < fv.n_quadrature_points; ++qp)
                for (unsigned int k = 0; k < ns; ++k)
                  {
                    const double v = rho * fv.shape_value(k, qp) * fv.JxW(qp);
                    if (v == 0)
                      continue;
                    for (unsigned int l = 0; l < ns; ++l)
                      scalar(k, l) += v * fv.shape_value(l, qp);
                  }
              for (unsigned int i = 0; i < n; ++i)
                for (unsigned int j = 0; j < n; ++j)
                  m(i, j) =
                    body.fe.system_to_component_index(i).first ==
                        body.fe.system_to_component_index(j).first ?
                      scalar(body.fe.system_to_component_index(i).second,
                             body.fe.system_to_component_index(j).second) :
                      0.;
              cell->get_dof_indices(indices);
              dof_map.to_global(b, indices);
              constraints.distribute_local_to_global(m, indices, mass);
            }
      }
    mass.compress(VectorOperation::add);
    for (const auto i : dof_map.locally_owned)
      if (constraints.is_constrained(i))
        mass.set(i, i, 0.);
    mass.compress(VectorOperation::insert);
  }
} // namespace meshtie
