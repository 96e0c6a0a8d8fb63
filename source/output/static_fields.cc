#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/numerics/data_out.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/output/field_output.h>

#include <cmath>
#include <limits>

#include "graphics_files.h"

// The graphics of a static solution (or a mode), body by body: the
// displacement, the recovered stress tensor and von Mises stress, the
// contact status of the slave nodes, the interface traction, the body and
// rank of each cell and the error indicator.
namespace meshtie
{
  namespace
  {
    /** Nodal averages of the six stress components and von Mises, on the scalar
     * FE. */
    void
    recover_stress(
      const ElasticSystem                                     &system,
      const Body                                              &body,
      const LinearAlgebra::distributed::Vector<double>        &u,
      const DoFHandler<3>                                     &sdh,
      std::vector<LinearAlgebra::distributed::Vector<double>> &fields,
      const MPI_Comm                                           comm)
    {
      IndexSet relevant;
      DoFTools::extract_locally_relevant_dofs(sdh, relevant);
      fields.resize(7);
      LinearAlgebra::distributed::Vector<double> count(sdh.locally_owned_dofs(),
                                                       relevant,
                                                       comm);
      for (auto &f : fields)
        f.reinit(sdh.locally_owned_dofs(), relevant, comm);

      FEValues<3>               fv(body.mapping(),
                     body.fe,
                     Quadrature<3>(body.scalar_fe.get_unit_support_points()),
                     update_gradients);
      const unsigned int        ns = body.scalar_fe.n_dofs_per_cell();
      std::vector<Tensor<2, 3>> grads(ns);
      std::vector<types::global_dof_index> sidx(ns);
      const double   lambda = body.material.lambda(), mu = body.material.mu();
      const bool     mixed = system.mixed(body.index);
      Vector<double> local(body.fe.n_dofs_per_cell()), dilatation;
      static const unsigned int ij[6][2] = {
        {0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {0, 2}};
      for (const auto &cell : body.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fv.reinit(cell);
            fv[FEValuesExtractors::Vector(0)].get_function_gradients(u, grads);
            if (mixed)
              {
                cell->get_dof_values(u, local);
                system.cell_dilatation(body, cell, local, dilatation);
              }
            const typename DoFHandler<3>::active_cell_iterator scell(
              &body.dof_handler.get_triangulation(),
              cell->level(),
              cell->index(),
              &sdh);
            scell->get_dof_indices(sidx);
            for (unsigned int k = 0; k < ns; ++k)
              {
                const SymmetricTensor<2, 3> eps = symmetrize(grads[k]);
                // the projected dilatation with the mixed formulation
                const double theta =
                  mixed ?
                    system.dilatation_value(body,
                                            dilatation,
                                            fv.get_quadrature().point(k)) :
                    trace(eps);
                const SymmetricTensor<2, 3> sigma =
                  lambda * theta * unit_symmetric_tensor<3>() + 2 * mu * eps;
                for (unsigned int c = 0; c < 6; ++c)
                  fields[c](sidx[k]) += sigma[ij[c][0]][ij[c][1]];
                count(sidx[k]) += 1;
              }
          }
      count.compress(VectorOperation::add);
      for (unsigned int c = 0; c < 6; ++c)
        fields[c].compress(VectorOperation::add);
      for (const auto i : sdh.locally_owned_dofs())
        {
          for (unsigned int c = 0; c < 6; ++c)
            fields[c](i) /= count(i);
          SymmetricTensor<2, 3> s;
          for (unsigned int c = 0; c < 6; ++c)
            s[ij[c][0]][ij[c][1]] = fields[c](i);
          const SymmetricTensor<2, 3> dev = deviator(s);
          fields[6](i)                    = std::sqrt(1.5 * (dev * dev));
        }
      for (auto &f : fields)
        f.update_ghost_values();
    }
  } // namespace

  namespace
  {
    using LAVector = LinearAlgebra::distributed::Vector<double>;

    /** One body's graphics and the fields it shows, kept alive while
     * DataOut writes them. */
    struct BodyGraphics
    {
      BodyGraphics(const Body &body)
        : sdh(*body.triangulation)
        , tensor_fe(body.scalar_fe, 9)
        , tdh(*body.triangulation)
      {}
      /** The scalar FE's DoFs and the recovered stresses on them. */
      DoFHandler<3>         sdh;
      std::vector<LAVector> stress;
      /** The stress as one symmetric tensor (ParaView's 9-component tensor,
       * row by row), on the scalar FE repeated nine times. */
      FESystem<3>   tensor_fe;
      DoFHandler<3> tdh;
      LAVector      stress_tensor, contact, lambda, parts;
      Vector<float> cell_status, cell_gap, cell_master, body_id, rank;
      /** (Last: released before the fields it points to.) */
      DataOut<3> data_out;
    };

    const std::vector<DataComponentInterpretation::DataComponentInterpretation>
      vector_kind(3, DataComponentInterpretation::component_is_part_of_vector);

    /** The stress tensor and the von Mises stress of body @p b. */
    void
    add_stress(BodyGraphics        &g,
               const ElasticSystem &system,
               const unsigned int   b)
    {
      const Body    &body = *system.bodies[b];
      const MPI_Comm comm = system.comm;
      g.tdh.distribute_dofs(g.tensor_fe);
      IndexSet relevant;
      DoFTools::extract_locally_relevant_dofs(g.tdh, relevant);
      g.stress_tensor.reinit(g.tdh.locally_owned_dofs(), relevant, comm);
      // component (row, column) of the tensor -> field of recover_stress
      static const unsigned int field_of[9] = {0, 3, 5, 3, 1, 4, 5, 4, 2};
      const unsigned int        ns          = body.scalar_fe.n_dofs_per_cell();
      std::vector<types::global_dof_index> sidx(ns), tidx(9 * ns);
      for (const auto &cell : g.sdh.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            cell->get_dof_indices(sidx);
            const DoFHandler<3>::active_cell_iterator tcell(
              &g.sdh.get_triangulation(), cell->level(), cell->index(), &g.tdh);
            tcell->get_dof_indices(tidx);
            for (unsigned int c = 0; c < 9; ++c)
              for (unsigned int k = 0; k < ns; ++k)
                g.stress_tensor(
                  tidx[g.tensor_fe.component_to_system_index(c, k)]) =
                  g.stress[field_of[c]](sidx[k]);
          }
      g.stress_tensor.compress(VectorOperation::insert);
      g.stress_tensor.update_ghost_values();
      g.data_out.add_data_vector(
        g.tdh,
        g.stress_tensor,
        std::vector<std::string>(9, "stress"),
        std::vector<DataComponentInterpretation::DataComponentInterpretation>(
          9, DataComponentInterpretation::component_is_part_of_tensor));
      g.data_out.add_data_vector(g.sdh, g.stress[6], "von_mises");
    }

    /**
     * The contact status of body @p b's slave nodes (a nodal field: status,
     * gap, master) and as cell data (an interpolated nodal field overshoots
     * between nodes at high order): a cell with contact nodes is tied (1) if
     * none of them is untied, else -1; its gap is the tied nodes' largest in
     * size, its master the body of its tied nodes (-1: none). Whether the body
     * has slave nodes on any rank (collective).
     */
    bool
    add_contact(BodyGraphics        &g,
                const ElasticSystem &system,
                const Ties          &ties,
                const unsigned int   b)
    {
      const Body &body       = *system.bodies[b];
      bool        has_slaves = false;
      for (const auto &node : ties.nodes)
        has_slaves = has_slaves || node.body == b;
      has_slaves = Utilities::MPI::max(static_cast<unsigned int>(has_slaves),
                                       system.comm) > 0;
      if (!has_slaves)
        return false;
      g.contact.reinit(body.locally_owned_dofs,
                       body.locally_relevant_dofs,
                       system.comm);
      for (const auto &node : ties.nodes)
        if (node.body == b)
          {
            // an edge contact has no area to tie: not a failure
            g.contact(system.dof_map.owned_to_local(b, node.dofs[0])) =
              node.tied      ? 1. :
              node.edge_only ? 0. :
                               -1.;
            g.contact(system.dof_map.owned_to_local(b, node.dofs[1])) =
              node.tied ? node.signed_gap : 0.;
            g.contact(system.dof_map.owned_to_local(b, node.dofs[2])) =
              node.tied ? node.master : -1.;
          }
      g.contact.update_ghost_values();
      const unsigned int n = body.triangulation->n_active_cells();
      g.cell_status.reinit(n);
      g.cell_gap.reinit(n);
      g.cell_master.reinit(n);
      std::vector<types::global_dof_index> idx(body.fe.n_dofs_per_cell());
      for (const auto &cell : body.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            cell->get_dof_indices(idx);
            bool   tied = false, untied = false;
            double gap = 0, master = -1;
            for (unsigned int k = 0; k < body.scalar_fe.n_dofs_per_cell(); ++k)
              {
                const auto   i0 = idx[body.fe.component_to_system_index(0, k)];
                const double status = g.contact(i0);
                if (status > 0.5)
                  {
                    tied = true;
                    const double d =
                      g.contact(idx[body.fe.component_to_system_index(1, k)]);
                    if (std::abs(d) > std::abs(gap))
                      gap = d;
                    master =
                      g.contact(idx[body.fe.component_to_system_index(2, k)]);
                  }
                else if (status < -0.5)
                  untied = true;
              }
            const auto c     = cell->active_cell_index();
            g.cell_status(c) = untied ? -1 : tied ? 1 : 0;
            g.cell_gap(c)    = gap;
            g.cell_master(c) = master;
          }
      g.data_out.add_data_vector(g.cell_status, "contact_status");
      g.data_out.add_data_vector(g.cell_gap, "contact_gap");
      g.data_out.add_data_vector(g.cell_master, "contact_master");
      return true;
    }

    /** The interface traction (vector) and its normal and shear parts and
     * its misfit to the slave stresses (scalars), at body @p b's tied slave
     * nodes. */
    void
    add_traction(BodyGraphics            &g,
                 const ElasticSystem     &system,
                 const Ties              &ties,
                 const InterfaceTraction &traction,
                 const unsigned int       b)
    {
      const Body &body = *system.bodies[b];
      g.lambda.reinit(body.locally_owned_dofs,
                      body.locally_relevant_dofs,
                      system.comm);
      g.parts.reinit(body.locally_owned_dofs,
                     body.locally_relevant_dofs,
                     system.comm);
      for (const auto &tn : traction.nodes)
        {
          const SlaveNode &node = ties.nodes[tn.index];
          if (node.body != b)
            continue;
          const double ln        = tn.lambda * tn.normal;
          const double values[3] = {ln,
                                    (tn.lambda - ln * tn.normal).norm(),
                                    (tn.lambda - tn.slave).norm()};
          for (unsigned int c = 0; c < 3; ++c)
            {
              const auto i = system.dof_map.owned_to_local(b, node.dofs[c]);
              g.lambda(i)  = tn.lambda[c];
              g.parts(i)   = values[c];
            }
        }
      g.lambda.update_ghost_values();
      g.parts.update_ghost_values();
      g.data_out.add_data_vector(g.lambda,
                                 std::vector<std::string>(3,
                                                          "interface_traction"),
                                 DataOut<3>::type_dof_data,
                                 vector_kind);
      g.data_out.add_data_vector(
        g.parts,
        std::vector<std::string>{"interface_normal_traction",
                                 "interface_shear_traction",
                                 "interface_traction_misfit"},
        DataOut<3>::type_dof_data);
    }

    /** Body @p body's graphics written as the output parameters ask (VTU,
     * HDF5/XDMF); their file names appended to @p files. Collective. */
    void
    write_body_graphics(BodyGraphics             &g,
                        const Body               &body,
                        const OutputParameters   &prm,
                        const std::string        &name,
                        const std::string        &file_name,
                        const unsigned int        cycle,
                        const double              time,
                        const MPI_Comm            comm,
                        std::vector<std::string> &files)
    {
      DataOut<3>       &data_out = g.data_out;
      const std::string base     = name + "-" + file_name;
      if (prm.write_vtu)
        {
          DataOutBase::VtkFlags flags;
          flags.write_higher_order_cells = true;
          if (time != std::numeric_limits<double>::lowest())
            {
              flags.time  = time;
              flags.cycle = cycle;
            }
          data_out.set_flags(flags);
          data_out.build_patches(body.mapping(),
                                 body.parameters.fe_degree,
                                 DataOut<3>::curved_inner_cells);
          const std::string file =
            graphics_file_name(name, file_name, cycle, prm, comm);
          if (file.size() > 5 && file.compare(file.size() - 5, 5, ".pvtu") == 0)
            checked_write(prm.directory + "/" + file, comm, [&]() {
              files.push_back(data_out.write_vtu_with_pvtu_record(
                prm.directory + "/", base, cycle, comm, 2, prm.n_groups));
            });
          else
            {
              // one file of all ranks' cells (MPI-IO), no .pvtu record
              checked_write(prm.directory + "/" + file, comm, [&]() {
                data_out.write_vtu_in_parallel(prm.directory + "/" + file,
                                               comm);
              });
              files.push_back(file);
            }
        }
      if (prm.write_hdf5)
        {
          DataOutBase::VtkFlags flags;
          flags.write_higher_order_cells = false;
          data_out.set_flags(flags);
          data_out.build_patches(body.mapping(),
                                 body.parameters.fe_degree,
                                 DataOut<3>::curved_inner_cells);
          DataOutBase::DataOutFilter filter(
            DataOutBase::DataOutFilterFlags(true, true));
          data_out.write_filtered_data(filter);
          const std::string stem = hdf5_stem(name, file_name, cycle);
          const std::string h5   = stem + ".h5";
          checked_write(prm.directory + "/" + h5, comm, [&]() {
            data_out.write_hdf5_parallel(filter,
                                         prm.directory + "/" + h5,
                                         comm);
          });
          const std::vector<XDMFEntry> entries = {
            data_out.create_xdmf_entry(filter, h5, cycle, comm)};
          const std::string xdmf = stem + ".xdmf";
          checked_write(prm.directory + "/" + xdmf, comm, [&]() {
            data_out.write_xdmf_file(entries, prm.directory + "/" + xdmf, comm);
          });
          files.push_back(xdmf);
        }
    }
  } // namespace

  std::vector<std::string>
  write_static_fields(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const Ties                                                    &ties,
    const InterfaceTraction                                       &traction,
    const OutputParameters                                        &prm,
    const unsigned int                                             cycle,
    const std::string                                             &name,
    const double                                                   time,
    const std::vector<Vector<float>> &error_indicator)
  {
    std::vector<std::string> files;
    const MPI_Comm           comm       = system.comm;
    const auto               file_names = body_file_names(system);
    // a mode has no interface traction: no empty fields for it
    const bool has_traction =
      Utilities::MPI::max(static_cast<unsigned int>(!traction.nodes.empty()),
                          comm) > 0;
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body  &body = *system.bodies[b];
        BodyGraphics g(body);
        if (prm.stress)
          {
            g.sdh.distribute_dofs(body.scalar_fe);
            recover_stress(system, body, u[b], g.sdh, g.stress, comm);
          }
        g.data_out.attach_dof_handler(body.dof_handler);
        g.data_out.add_data_vector(u[b],
                                   std::vector<std::string>(3, "displacement"),
                                   DataOut<3>::type_dof_data,
                                   vector_kind);
        if (prm.stress)
          add_stress(g, system, b);
        const bool has_slaves = add_contact(g, system, ties, b);
        if (has_slaves && has_traction)
          add_traction(g, system, ties, traction, b);
        g.body_id.reinit(body.triangulation->n_active_cells());
        g.rank.reinit(body.triangulation->n_active_cells());
        g.body_id = b;
        g.rank    = body.triangulation->locally_owned_subdomain();
        g.data_out.add_data_vector(g.body_id, "body");
        g.data_out.add_data_vector(g.rank, "rank");
        if (b < error_indicator.size())
          g.data_out.add_data_vector(error_indicator[b], "error_indicator");
        write_body_graphics(
          g, body, prm, name, file_names[b], cycle, time, comm, files);
      }
    return files;
  }
} // namespace meshtie
