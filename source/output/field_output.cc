#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/numerics/data_out.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/output/field_output.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace meshtie
{
  namespace
  {
    /**
     * A graphics file written by @p write (collective): rank 0 first opens
     * @p path for appending, so that a folder in the way, a read-only file or
     * a full disk is named with its cause before deal.II tries; an error
     * deal.II raises while writing (the disk filling up) is given in
     * meshtie's words with the file, on every rank.
     */
    template <typename Write>
    void
    checked_write(const std::string &path,
                  const MPI_Comm     comm,
                  const Write       &write)
    {
      std::string problem;
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        {
          errno = 0;
          std::ofstream probe(path, std::ios::app);
          if (!probe)
            problem =
              "cannot write the graphics file '" + path +
              "': " + std::strerror(errno != 0 ? errno : EIO) +
              ". Check that the output folder is writable, that the disk has room, "
              "and that no folder or read-only file of that name is in the way.";
        }
      problem = Utilities::MPI::broadcast(comm, problem, 0);
      if (!problem.empty())
        throw InputError(problem);
      try
        {
          write();
        }
      catch (const ExceptionBase &e)
        {
          std::ostringstream o;
          e.print_info(o);
          std::string info = Utilities::trim(o.str());
          info             = info.substr(0, info.find('\n'));
          problem =
            "cannot write the graphics file '" + path + "' (" + info +
            "). Check that the disk has room and the output folder is writable.";
        }
      // the first rank's reason, on every rank
      const auto reasons = Utilities::MPI::all_gather(comm, problem);
      for (const auto &r : reasons)
        if (!r.empty())
          throw InputError(r);
    }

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
    /** @p t as XML attribute text. */
    std::string
    xml_escaped(const std::string &t)
    {
      std::string e;
      for (const char c : t)
        e += c == '&' ? std::string("&amp;") :
             c == '<' ? std::string("&lt;") :
             c == '>' ? std::string("&gt;") :
             c == '"' ? std::string("&quot;") :
                        std::string(1, c);
      return e;
    }

    /** "<analysis>-<body>-<cycle>": the HDF5 data and XDMF file of a body's
     * step. */
    std::string
    hdf5_stem(const std::string &analysis,
              const std::string &body_file_name,
              const unsigned int cycle)
    {
      return analysis + "-" + body_file_name + "-" +
             Utilities::int_to_string(cycle, 2);
    }
  } // namespace

  std::vector<std::string>
  body_file_names(const ElasticSystem &system)
  {
    std::vector<std::string> names;
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        std::string n;
        for (const char c : system.bodies[b]->parameters.name)
          n += (std::isalnum(static_cast<unsigned char>(c)) != 0 &&
                static_cast<unsigned char>(c) < 128) ||
                   c == '.' || c == '-' || c == '_' ?
                 c :
                 '_';
        if (n.empty() || n[0] == '.')
          n = "body" + n;
        // two names made equal (or equal to a name kept as it was): numbered
        while (std::find(names.begin(), names.end(), n) != names.end())
          n += "-" + std::to_string(b + 1);
        names.push_back(n);
      }
    return names;
  }

  std::string
  graphics_file_name(const std::string      &analysis,
                     const std::string      &body_file_name,
                     const unsigned int      cycle,
                     const OutputParameters &prm,
                     const MPI_Comm          comm)
  {
    const bool one_file =
      prm.n_groups == 1 || Utilities::MPI::n_mpi_processes(comm) == 1;
    return analysis + "-" + body_file_name + "_" +
           Utilities::int_to_string(cycle, 2) + (one_file ? ".vtu" : ".pvtu");
  }

  std::vector<std::string>
  static_field_files(const ElasticSystem    &system,
                     const OutputParameters &prm,
                     const unsigned int      cycle,
                     const std::string      &name)
  {
    std::vector<std::string> files;
    for (const auto &file_name : body_file_names(system))
      {
        if (prm.write_vtu)
          files.push_back(
            graphics_file_name(name, file_name, cycle, prm, system.comm));
        if (prm.write_hdf5)
          files.push_back(hdf5_stem(name, file_name, cycle) + ".xdmf");
      }
    return files;
  }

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
        const Body   &body = *system.bodies[b];
        DoFHandler<3> sdh(*body.triangulation);
        std::vector<LinearAlgebra::distributed::Vector<double>> stress;
        if (prm.stress)
          {
            sdh.distribute_dofs(body.scalar_fe);
            recover_stress(system, body, u[b], sdh, stress, comm);
          }

        DataOut<3> data_out;
        data_out.attach_dof_handler(body.dof_handler);
        const std::vector<
          DataComponentInterpretation::DataComponentInterpretation>
          vector_kind(3,
                      DataComponentInterpretation::component_is_part_of_vector);
        data_out.add_data_vector(u[b],
                                 std::vector<std::string>(3, "displacement"),
                                 DataOut<3>::type_dof_data,
                                 vector_kind);
        // the stress as one symmetric tensor (ParaView's 9-component
        // tensor, row by row), on the scalar FE repeated nine times
        FESystem<3>                                tensor_fe(body.scalar_fe, 9);
        DoFHandler<3>                              tdh(*body.triangulation);
        LinearAlgebra::distributed::Vector<double> stress_tensor;
        if (prm.stress)
          {
            tdh.distribute_dofs(tensor_fe);
            IndexSet relevant;
            DoFTools::extract_locally_relevant_dofs(tdh, relevant);
            stress_tensor.reinit(tdh.locally_owned_dofs(), relevant, comm);
            // component (row, column) of the tensor -> field of recover_stress
            static const unsigned int field_of[9] = {0, 3, 5, 3, 1, 4, 5, 4, 2};
            const unsigned int        ns = body.scalar_fe.n_dofs_per_cell();
            std::vector<types::global_dof_index> sidx(ns), tidx(9 * ns);
            for (const auto &cell : sdh.active_cell_iterators())
              if (cell->is_locally_owned())
                {
                  cell->get_dof_indices(sidx);
                  const DoFHandler<3>::active_cell_iterator tcell(
                    &sdh.get_triangulation(),
                    cell->level(),
                    cell->index(),
                    &tdh);
                  tcell->get_dof_indices(tidx);
                  for (unsigned int c = 0; c < 9; ++c)
                    for (unsigned int k = 0; k < ns; ++k)
                      stress_tensor(
                        tidx[tensor_fe.component_to_system_index(c, k)]) =
                        stress[field_of[c]](sidx[k]);
                }
            stress_tensor.compress(VectorOperation::insert);
            stress_tensor.update_ghost_values();
            data_out.add_data_vector(
              tdh,
              stress_tensor,
              std::vector<std::string>(9, "stress"),
              std::vector<
                DataComponentInterpretation::DataComponentInterpretation>(
                9, DataComponentInterpretation::component_is_part_of_tensor));
            data_out.add_data_vector(sdh, stress[6], "von_mises");
          }
        // contact status of the slave nodes, as a three-component nodal field
        LinearAlgebra::distributed::Vector<double> contact;
        bool                                       has_slaves = false;
        for (const auto &node : ties.nodes)
          has_slaves = has_slaves || node.body == b;
        has_slaves =
          Utilities::MPI::max(static_cast<unsigned int>(has_slaves), comm) > 0;
        if (has_slaves)
          {
            contact.reinit(body.locally_owned_dofs,
                           body.locally_relevant_dofs,
                           comm);
            for (const auto &node : ties.nodes)
              if (node.body == b)
                {
                  // an edge contact has no area to tie: not a failure
                  contact(system.dof_map.owned_to_local(b, node.dofs[0])) =
                    node.tied      ? 1. :
                    node.edge_only ? 0. :
                                     -1.;
                  contact(system.dof_map.owned_to_local(b, node.dofs[1])) =
                    node.tied ? node.signed_gap : 0.;
                  contact(system.dof_map.owned_to_local(b, node.dofs[2])) =
                    node.tied ? node.master : -1.;
                }
            contact.update_ghost_values();
          }
        // cell data (an interpolated nodal field overshoots between nodes at
        // high order): a cell with contact nodes is tied (1) if none of them
        // is untied, else -1; its gap is the tied nodes' largest in size, its
        // master the body of its tied nodes (-1: none)
        Vector<float> cell_status, cell_gap, cell_master;
        if (has_slaves)
          {
            const unsigned int n = body.triangulation->n_active_cells();
            cell_status.reinit(n);
            cell_gap.reinit(n);
            cell_master.reinit(n);
            std::vector<types::global_dof_index> idx(body.fe.n_dofs_per_cell());
            for (const auto &cell : body.dof_handler.active_cell_iterators())
              if (cell->is_locally_owned())
                {
                  cell->get_dof_indices(idx);
                  bool   tied = false, untied = false;
                  double gap = 0, master = -1;
                  for (unsigned int k = 0; k < body.scalar_fe.n_dofs_per_cell();
                       ++k)
                    {
                      const auto i0 =
                        idx[body.fe.component_to_system_index(0, k)];
                      const double status = contact(i0);
                      if (status > 0.5)
                        {
                          tied           = true;
                          const double g = contact(
                            idx[body.fe.component_to_system_index(1, k)]);
                          if (std::abs(g) > std::abs(gap))
                            gap = g;
                          master = contact(
                            idx[body.fe.component_to_system_index(2, k)]);
                        }
                      else if (status < -0.5)
                        untied = true;
                    }
                  const auto c   = cell->active_cell_index();
                  cell_status(c) = untied ? -1 : tied ? 1 : 0;
                  cell_gap(c)    = gap;
                  cell_master(c) = master;
                }
            data_out.add_data_vector(cell_status, "contact_status");
            data_out.add_data_vector(cell_gap, "contact_gap");
            data_out.add_data_vector(cell_master, "contact_master");
          }
        // the interface traction (vector) and its normal and shear parts and
        // its misfit to the slave stresses (scalars), at the tied slave nodes
        LinearAlgebra::distributed::Vector<double> lambda, parts;
        if (has_slaves && has_traction)
          {
            lambda.reinit(body.locally_owned_dofs,
                          body.locally_relevant_dofs,
                          comm);
            parts.reinit(body.locally_owned_dofs,
                         body.locally_relevant_dofs,
                         comm);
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
                    const auto i =
                      system.dof_map.owned_to_local(b, node.dofs[c]);
                    lambda(i) = tn.lambda[c];
                    parts(i)  = values[c];
                  }
              }
            lambda.update_ghost_values();
            parts.update_ghost_values();
            data_out.add_data_vector(
              lambda,
              std::vector<std::string>(3, "interface_traction"),
              DataOut<3>::type_dof_data,
              vector_kind);
            data_out.add_data_vector(
              parts,
              std::vector<std::string>{"interface_normal_traction",
                                       "interface_shear_traction",
                                       "interface_traction_misfit"},
              DataOut<3>::type_dof_data);
          }
        Vector<float> body_id(body.triangulation->n_active_cells());
        Vector<float> rank(body.triangulation->n_active_cells());
        body_id = b;
        rank    = body.triangulation->locally_owned_subdomain();
        data_out.add_data_vector(body_id, "body");
        data_out.add_data_vector(rank, "rank");
        if (b < error_indicator.size())
          data_out.add_data_vector(error_indicator[b], "error_indicator");

        const std::string base = name + "-" + file_names[b];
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
              graphics_file_name(name, file_names[b], cycle, prm, comm);
            if (file.size() > 5 &&
                file.compare(file.size() - 5, 5, ".pvtu") == 0)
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
            const std::string stem = hdf5_stem(name, file_names[b], cycle);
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
              data_out.write_xdmf_file(entries,
                                       prm.directory + "/" + xdmf,
                                       comm);
            });
            files.push_back(xdmf);
          }
      }
    return files;
  }

  std::string
  assembly_pvd(
    const std::vector<std::pair<double, std::vector<std::string>>> &steps,
    const std::vector<std::string>                                 &labels)
  {
    std::ostringstream o;
    o.precision(17);
    o << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
    for (unsigned int s = 0; s < steps.size(); ++s)
      {
        const auto &step = steps[s];
        if (s < labels.size())
          o << "    <!-- " << labels[s] << " -->\n";
        for (unsigned int part = 0; part < step.second.size(); ++part)
          o << "    <DataSet timestep=\"" << step.first
            << "\" group=\"\" part=\"" << part << "\" file=\""
            << xml_escaped(step.second[part]) << "\"/>\n";
      }
    o << "  </Collection>\n</VTKFile>\n";
    return o.str();
  }

  std::string
  assembly_vtm(const std::vector<std::string> &files,
               const std::vector<std::string> &block_names)
  {
    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"vtkMultiBlockDataSet\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      << "  <vtkMultiBlockDataSet>\n";
    for (unsigned int i = 0; i < files.size(); ++i)
      o << "    <DataSet index=\"" << i << "\" name=\""
        << xml_escaped(i < block_names.size() ? block_names[i] : files[i])
        << "\" file=\"" << xml_escaped(files[i]) << "\"/>\n";
    o << "  </vtkMultiBlockDataSet>\n</VTKFile>\n";
    return o.str();
  }

  std::string
  interface_traction_csv(const ElasticSystem     &system,
                         const Ties              &ties,
                         const InterfaceTraction &traction)
  {
    std::ostringstream o;
    o << std::setprecision(10);
    for (const auto &tn : traction.nodes)
      {
        const SlaveNode &node = ties.nodes[tn.index];
        o << system.bodies[node.body]->parameters.name << ','
          << system.bodies[node.master]->parameters.name;
        for (const Tensor<1, 3> *v :
             {static_cast<const Tensor<1, 3> *>(&node.position),
              &tn.normal,
              &tn.lambda,
              &tn.slave,
              &tn.master})
          for (unsigned int d = 0; d < 3; ++d)
            o << ',' << (*v)[d];
        o << ',' << tn.area << '\n';
      }
    std::string all;
    for (const auto &part : Utilities::MPI::gather(system.comm, o.str(), 0))
      all += part;
    if (all.empty() || Utilities::MPI::this_mpi_process(system.comm) != 0)
      return "";
    return "slave,master,x,y,z,n_x,n_y,n_z,traction_x,traction_y,traction_z,"
           "slave_sigma_n_x,slave_sigma_n_y,slave_sigma_n_z,master_sigma_n_x,"
           "master_sigma_n_y,master_sigma_n_z,area\n" +
           all;
  }
} // namespace meshtie
