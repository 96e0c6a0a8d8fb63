#include <deal.II/base/mpi.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/memory_estimate.h>

#include <fstream>
#include <sstream>
#include <string>

namespace meshtie
{
  using namespace dealii;

  double
  estimated_static_bytes(const double cells, const unsigned int degree)
  {
    // vector FE_Q(p): about 3 p^3 DoFs per cell; matrix, AMG hierarchy and
    // vectors about (3 + 2.8 p) KB per DoF (measured 4.9 / 11.5 / 16 KB at
    // p = 1 / 3 / 4); the mesh about 1.5 KB per cell
    const double p = degree;
    return cells * (1500. + 3 * p * p * p * (3000. + 2800. * p));
  }

  namespace
  {
    /** MemAvailable of this node, in bytes (0 if unknown). */
    double
    node_available()
    {
      double        available = 0;
      std::ifstream meminfo("/proc/meminfo");
      std::string   key;
      double        value;
      std::string   unit;
      while (meminfo >> key >> value >> unit)
        if (key == "MemAvailable:")
          available = value * 1024.;
      // a container's limit (cgroup v2, then v1)
      for (const char *file : {"/sys/fs/cgroup/memory.max",
                               "/sys/fs/cgroup/memory/memory.limit_in_bytes"})
        {
          std::ifstream in(file);
          double        limit = 0;
          if (in >> limit && limit > 0 && (available == 0 || limit < available))
            available = limit;
        }
      return available;
    }
  } // namespace

  double
  available_bytes(const MPI_Comm comm)
  {
    MPI_Comm node;
    MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    const bool leader = Utilities::MPI::this_mpi_process(node) == 0;
    MPI_Comm_free(&node);
    return Utilities::MPI::sum(leader ? node_available() : 0., comm);
  }

  void
  require_memory(const std::string & name,
                 const double        cells,
                 const unsigned int  degree,
                 const MemoryBudget &budget)
  {
    const double available = budget.available;
    const double need = estimated_static_bytes(cells, degree);
    if (available > 0 && need > available)
      {
        std::ostringstream o;
        o << "Body '" << name << "': " << num(cells, 3) << " cells of degree " << degree
          << " need about " << num(need / 1e9, 3)
          << " GB (an estimate: about 3 p^3 DoFs per cell, " << num((3 + 2.8 * degree), 2)
          << " KB per DoF), more than the ranks of this run have";
        if (!budget.quiet)
          o << " (" << num(available / 1e9, 3) << " GB available)";
        o << ". Use fewer 'Global refinements' or 'Subdivisions', a lower "
             "'Polynomial degree', or more memory (more nodes).";
        throw InputError(o.str());
      }
  }
} // namespace meshtie
