// meshtie: command line only. Parses the arguments, reads and checks the
// parameter file, runs the simulator and reports errors once.
#include <deal.II/base/mpi.h>
#include <deal.II/base/revision.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/log.h>
#include <meshtie/scene/parameters.h>
#include <meshtie/simulator.h>

#include <dlfcn.h>
#include <cstdlib>

#include <iostream>
#include <string>

namespace
{
  void
  print_help(std::ostream &out)
  {
    out << "meshtie " << MESHTIE_VERSION
        << ": linear elastic analysis of assemblies of independently meshed "
           "bodies\n\n"
           "Usage:\n"
           "  meshtie FILE.prm                  run the scene described in FILE.prm\n"
           "  mpirun -np N meshtie FILE.prm     the same on N MPI ranks\n"
           "  meshtie --validate FILE.prm       parse and cross-check FILE.prm, then exit\n"
           "  meshtie --print-parameters [FILE] print every entry with its documentation\n"
           "                                    and default (for the names in FILE, if given)\n"
           "  meshtie --help                    this text\n"
           "  meshtie --version                 version of meshtie and deal.II\n";
  }

  /**
   * One OpenBLAS thread per MPI rank unless OPENBLAS_NUM_THREADS says
   * otherwise (OpenBLAS's own default is one thread per core, which
   * oversubscribes the cores under MPI).
   */
  void
  limit_blas_threads()
  {
    if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr)
      return;
    using setter = void (*)(int);
    if (auto f = reinterpret_cast<setter>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
      f(1);
  }
} // namespace

int
main(int argc, char **argv)
{
  using namespace meshtie;
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const MPI_Comm                   comm    = MPI_COMM_WORLD;
  const bool                       is_root = Utilities::MPI::this_mpi_process(comm) == 0;
  limit_blas_threads();
  // lines reach a redirected stdout as they are printed; the output folder's
  // log.txt gets them all (the root's: only it prints)
  if (is_root)
    start_log();

  const std::vector<std::string> args(argv + 1, argv + argc);
  try
    {
      if (args.empty() || args[0] == "--help" || args[0] == "-h")
        {
          if (is_root)
            print_help(args.empty() ? std::cerr : std::cout);
          return args.empty() ? 2 : 0;
        }
      if (args[0] == "--version")
        {
          if (is_root)
            std::cout << "meshtie " << MESHTIE_VERSION << " (deal.II "
                      << DEAL_II_PACKAGE_VERSION << ", "
#ifdef DEBUG
                      << "Debug"
#else
                      << "Release"
#endif
                      << ")\n";
          return 0;
        }
      if (args[0] == "--print-parameters")
        {
          ParameterHandler prm;
          if (args.size() > 1)
            {
              Parameters p;
              p.read(args[1], prm);
            }
          else
            Parameters::declare_parameters(prm, {"<name>"}, {"<name>"}, {{"<name>"}});
          if (is_root)
            prm.print_parameters(std::cout, ParameterHandler::PRM);
          return 0;
        }
      const bool        validate = args[0] == "--validate";
      const std::string file     = validate ? (args.size() > 1 ? args[1] : "") : args[0];
      if (file.empty() || file[0] == '-' || args.size() > (validate ? 2u : 1u))
        {
          if (is_root)
            {
              std::cerr << "meshtie: error: cannot understand the command line";
              for (const auto &a : args)
                std::cerr << ' ' << a;
              std::cerr << "\n\n";
              print_help(std::cerr);
            }
          return 2;
        }

      ParameterHandler prm;
      Parameters       parameters;
      parameters.read(file, prm);
      if (validate)
        {
          if (is_root)
            std::cout << "meshtie: '" << file << "' is valid (" << parameters.bodies.size()
                      << " bod" << (parameters.bodies.size() == 1 ? "y" : "ies") << ")\n";
          return 0;
        }
      Simulator simulator(parameters, prm, comm);
      simulator.run();
    }
  catch (const InputError &e)
    {
      if (is_root)
        {
          const std::string what = e.what();
          std::cerr << "meshtie: error" << (what.rfind("in ", 0) == 0 ? " " : ": ") << what
                    << std::endl;
        }
      return 1;
    }
  catch (const ComputationError &e)
    {
      if (is_root)
        std::cerr << "meshtie: error: " << e.what() << std::endl;
      return 1;
    }
  catch (const PhaseError &e)
    {
      // met by one rank, which says so; the others may wait in a collective call
      std::cerr << "meshtie: error on MPI rank " << Utilities::MPI::this_mpi_process(comm) << " "
                << e.what() << std::endl;
      if (Utilities::MPI::n_mpi_processes(comm) > 1)
        MPI_Abort(comm, 4);
      return 4;
    }
  catch (const std::exception &e)
    {
      std::cerr << "meshtie: internal error on MPI rank "
                << Utilities::MPI::this_mpi_process(comm) << ":\n"
                << e.what() << std::endl;
      MPI_Abort(comm, 3);
    }
  catch (...)
    {
      std::cerr << "meshtie: unknown internal error on MPI rank "
                << Utilities::MPI::this_mpi_process(comm) << std::endl;
      MPI_Abort(comm, 3);
    }
  return 0;
}
