#include <deal.II/base/mpi.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/output/field_output.h>

#include <algorithm>
#include <cctype>
#include <iomanip>
#include <sstream>

#include "graphics_files.h"

namespace meshtie
{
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
