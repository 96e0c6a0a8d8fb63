// meshtie: command line only. Parses the arguments, reads and checks the
// parameter file, runs the simulator and reports errors once.
#include <deal.II/base/mpi.h>
#include <deal.II/base/revision.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/exit_status.h>
#include <meshtie/base/log.h>
#include <meshtie/simulator/parameters.h>
#include <meshtie/simulator/simulator.h>

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>

namespace
{
  void
  print_help(std::ostream &out)
  {
    out
      << "meshtie " << MESHTIE_VERSION
      << ": linear elastic analysis of assemblies of independently meshed "
         "bodies\n\n"
         "Usage:\n"
         "  meshtie FILE.prm                  run the scene described in FILE.prm\n"
         "  meshtie - < FILE.prm              the same, the parameters from standard input\n"
         "  meshtie DECK.inp                  run a CalculiX/Abaqus deck (translated; the\n"
         "                                    translation kept as <deck>-results/deck.prm)\n"
         "  mpirun -np N meshtie FILE.prm     the same on N MPI ranks\n"
         "  meshtie --validate FILE.prm       parse and cross-check FILE.prm, then exit\n"
         "  meshtie --dry-run FILE.prm        build and check the meshes, DoFs, ties and\n"
         "                                    supports, print the cells, DoFs and tie rows\n"
         "                                    per rank and the solver, solve nothing\n"
         "  meshtie --print-parameters [FILE] print every entry with its documentation\n"
         "                                    and default (for the names in FILE, if given);\n"
         "                                    with --json as JSON (value, default, pattern, text)\n"
         "  meshtie --help                    this text\n"
         "  meshtie --version                 version of meshtie and deal.II\n"
         "A run, --validate and --print-parameters FILE take overrides after FILE,\n"
         "applied after the file (several allowed):\n"
         "  --set \"Subsection/Entry=value\"   e.g. --set \"Body beam/Polynomial degree=4\",\n"
         "                                    --set \"Analysis=modal\" (top level)\n";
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
    if (auto f = reinterpret_cast<setter>(
          dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
      f(1);
  }

  /**
   * The rank of this process under mpirun, from the launcher's environment
   * (Open MPI, PMIx, MPICH), without initializing MPI; 0 when run alone.
   */
  const char *
  launcher_rank_variable()
  {
    for (const char *name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
      if (const char *v = std::getenv(name))
        return v;
    return nullptr;
  }

  unsigned int
  launcher_rank()
  {
    const char *v = launcher_rank_variable();
    return v ? static_cast<unsigned int>(std::atoi(v)) : 0;
  }

  /**
   * A process started without mpirun (an Open MPI singleton) needs no
   * launcher daemon and no network transport: asking for neither, unless the
   * user has chosen, takes MPI's start-up from about 0.3 s to 0.05 s, most of
   * what a small run spends (measured). Under mpirun the launcher decides.
   */
  void
  start_mpi_quickly()
  {
#ifdef OMPI_MAJOR_VERSION
    if (launcher_rank_variable() != nullptr)
      return;
    setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
    setenv("OMPI_MCA_pml", "ob1", 0);
    setenv("OMPI_MCA_btl", "self,vader", 0);
    // Isolated singletons share one session directory
    // (/tmp/ompi.<host>.<uid>/jf.0): the first of several meshtie runs on one
    // machine to end removes it, and the others' MPI-IO graphics writes fail in
    // the shared-file-pointer component that keeps its files there (measured: 5
    // of 6 concurrent runs). meshtie writes no shared-pointer files; the other
    // components need no session files.
    setenv("OMPI_MCA_sharedfp", "^sm", 0);
    // ... and its removal can also meet another run in MPI_Init, which then
    // fails ("ompi_rte_init failed"; seen when several runs start and end at
    // once). Each singleton gets a session directory of its own, removed at
    // exit.
    if (std::getenv("OMPI_MCA_orte_tmpdir_base") == nullptr)
      {
        std::error_code       ec;
        std::filesystem::path base = std::filesystem::temp_directory_path(ec);
        if (ec)
          return;
        static std::string own;
        own = (base / ("meshtie-mpi-" + std::to_string(getpid()))).string();
        if (!std::filesystem::create_directory(own, ec) || ec)
          return;
        setenv("OMPI_MCA_orte_tmpdir_base", own.c_str(), 1);
        std::atexit([] {
          std::error_code e;
          std::filesystem::remove_all(own, e);
        });
      }
#endif
  }

  /**
   * The command line split into its words and the '--set' overrides
   * (`--set "A/B=v"` or `--set=A/B=v`, anywhere after the command).
   */
  struct CommandLine
  {
    std::vector<std::string> words, overrides;
    std::string              error;
  };

  CommandLine
  split_command_line(const std::vector<std::string> &args)
  {
    CommandLine c;
    for (unsigned int i = 0; i < args.size(); ++i)
      if (args[i] == "--set")
        {
          if (i + 1 >= args.size())
            c.error =
              "'--set' needs an override after it (--set \"Subsection/Entry=value\")";
          else
            c.overrides.push_back(args[++i]);
        }
      else if (args[i].rfind("--set=", 0) == 0)
        c.overrides.push_back(args[i].substr(6));
      else
        c.words.push_back(args[i]);
    return c;
  }

  /** The name under which a parameter text read from standard input ('-') is
   * reported. */
  const std::string standard_input = "standard input";

  /** All of standard input (a parameter file given as '-'). */
  std::string
  read_standard_input()
  {
    std::ostringstream text;
    text << std::cin.rdbuf();
    return text.str();
  }

  /** Read the parameters of @p file, which may be '-' (standard input, read on
   * this process). */
  void
  read_parameters(meshtie::Parameters            &p,
                  const std::string              &file,
                  dealii::ParameterHandler       &prm,
                  const std::vector<std::string> &overrides)
  {
    if (file == "-")
      {
        const std::string text = read_standard_input();
        p.read(standard_input, prm, overrides, &text);
      }
    else
      p.read(file, prm, overrides);
  }

  /** What went wrong in the input, once (rank 0), as 'meshtie: error ...'. */
  void
  report_input_error(const meshtie::InputError &e, const bool is_root)
  {
    if (!is_root)
      return;
    const std::string what = e.what();
    std::cerr << "meshtie: error" << (what.rfind("in ", 0) == 0 ? " " : ": ")
              << what << std::endl;
  }

  /**
   * The commands that need neither MPI nor a solver (help, version, the
   * parameter listing, validation): answered without starting MPI, which is
   * most of what a small run spends before its work. Returns -1 for a run.
   */
  int
  answer_without_mpi(const std::vector<std::string> &command_line)
  {
    using namespace meshtie;
    const bool        is_root = launcher_rank() == 0;
    const CommandLine cl      = split_command_line(command_line);
    const auto       &args    = cl.words;
    try
      {
        if (!cl.error.empty() || (!cl.overrides.empty() && args.empty()))
          {
            if (is_root)
              {
                std::cerr
                  << "meshtie: error: "
                  << (cl.error.empty() ?
                        "'--set' overrides a parameter file's entries; give "
                        "the file first (meshtie FILE.prm --set ...)" :
                        cl.error)
                  << "\n\n";
                print_help(std::cerr);
              }
            return 2;
          }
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
            // [--json] [FILE]
            bool        json = false;
            std::string file;
            for (unsigned int i = 1; i < args.size(); ++i)
              if (args[i] == "--json" && !json)
                json = true;
              else
                {
                  MESHTIE_REQUIRE(
                    file.empty() && (args[i][0] != '-' || args[i] == "-"),
                    "'--print-parameters' takes '--json' and one parameter file; '" +
                      args[i] +
                      "' is neither (meshtie --print-parameters [--json] [FILE.prm] [--set ...]).");
                  file = args[i];
                }
            MESHTIE_REQUIRE(
              !file.empty() || cl.overrides.empty(),
              "'--print-parameters --set ...' needs the parameter file the overrides "
              "apply to: meshtie --print-parameters FILE.prm --set ...");
            ParameterHandler prm;
            if (!file.empty())
              {
                Parameters p;
                read_parameters(p, file, prm, cl.overrides);
              }
            else
              Parameters::declare_parameters(prm,
                                             {"<name>"},
                                             {"<name>"},
                                             {{"<name>"}});
            if (is_root)
              {
                prm.print_parameters(std::cout,
                                     json ? ParameterHandler::JSON :
                                            ParameterHandler::PRM);
                if (json)
                  std::cout << '\n';
              }
            return 0;
          }
        const bool validate = args[0] == "--validate";
        if (!validate && args.size() == 1 &&
            (args[0][0] != '-' || args[0] == "-"))
          return -1; // a run
        if (args[0] == "--dry-run" && args.size() == 2 &&
            (args[1][0] != '-' || args[1] == "-"))
          return -1; // a run that stops before the assembly
        const std::string file =
          validate ? (args.size() > 1 ? args[1] : "") : args[0];
        if (file.empty() || (file[0] == '-' && file != "-") ||
            args.size() > (validate ? 2u : 1u))
          {
            if (is_root)
              {
                std::cerr
                  << "meshtie: error: cannot understand the command line";
                for (const auto &a : args)
                  std::cerr << ' ' << a;
                std::cerr << "\n\n";
                print_help(std::cerr);
              }
            return 2;
          }

        ParameterHandler prm;
        Parameters       parameters;
        read_parameters(parameters, file, prm, cl.overrides);
        if (is_root)
          std::cout << "meshtie: '" << (file == "-" ? standard_input : file)
                    << "'"
                    << (cl.overrides.empty() ? "" : " with its overrides")
                    << " is valid (" << parameters.bodies.size() << " bod"
                    << (parameters.bodies.size() == 1 ? "y" : "ies") << ")\n";
        return 0;
      }
    catch (const InputError &e)
      {
        report_input_error(e, is_root);
        return 1;
      }
    catch (const std::exception &e)
      {
        std::cerr << "meshtie: internal error:\n" << e.what() << std::endl;
        return 3;
      }
  }
} // namespace

int
main(int argc, char **argv)
{
  using namespace meshtie;
  {
    const int code =
      answer_without_mpi(std::vector<std::string>(argv + 1, argv + argc));
    if (code >= 0)
      return code;
  }
  start_mpi_quickly();
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const MPI_Comm                   comm = MPI_COMM_WORLD;
  const bool is_root = Utilities::MPI::this_mpi_process(comm) == 0;
  limit_blas_threads();
  // a library that calls exit() itself is named as such (base/exit_status.h)
  arm_exit_guard(Utilities::MPI::this_mpi_process(comm));
  // lines reach a redirected stdout as they are printed; the output folder's
  // log.txt gets them all (the root's: only it prints)
  if (is_root)
    start_log();

  const std::vector<std::string> args(argv + 1, argv + argc);
  try
    {
      ParameterHandler prm;
      Parameters       parameters;
      CommandLine      cl      = split_command_line(args);
      const bool       dry_run = cl.words[0] == "--dry-run";
      if (dry_run)
        cl.words.erase(cl.words.begin());
      if (cl.words[0] == "-")
        {
          // standard input reaches rank 0 only (mpirun forwards it there)
          std::string text = is_root ? read_standard_input() : std::string();
          unsigned long long size = text.size();
          MPI_Bcast(&size, 1, MPI_UNSIGNED_LONG_LONG, 0, comm);
          text.resize(size);
          if (size > 0)
            MPI_Bcast(&text[0], static_cast<int>(size), MPI_CHAR, 0, comm);
          parameters.read(standard_input, prm, cl.overrides, &text);
        }
      else
        parameters.read(cl.words[0], prm, cl.overrides);
      parameters.dry_run = dry_run;
      Simulator simulator(parameters, prm, comm);
      simulator.run();
    }
  catch (const InputError &e)
    {
      report_input_error(e, is_root);
      disarm_exit_guard();
      return exit_input_error;
    }
  catch (const VerificationError &e)
    {
      if (is_root)
        std::cerr << "meshtie: error: " << e.what() << std::endl;
      disarm_exit_guard();
      return exit_failed_verification;
    }
  catch (const ComputationError &e)
    {
      if (is_root)
        std::cerr << "meshtie: error: " << e.what() << std::endl;
      disarm_exit_guard();
      return exit_failed_computation;
    }
  catch (const PhaseError &e)
    {
      // met by one rank, which says so; the others may wait in a collective
      // call
      std::cerr << "meshtie: error on MPI rank "
                << Utilities::MPI::this_mpi_process(comm) << " " << e.what()
                << std::endl;
      const int status = dynamic_cast<const OutOfMemoryError *>(&e) ?
                           exit_out_of_memory :
                           exit_internal_error;
      disarm_exit_guard();
      if (Utilities::MPI::n_mpi_processes(comm) > 1)
        MPI_Abort(comm, status);
      return status;
    }
  catch (const std::exception &e)
    {
      std::cerr << "meshtie: internal error on MPI rank "
                << Utilities::MPI::this_mpi_process(comm) << ":\n"
                << e.what() << std::endl;
      disarm_exit_guard();
      MPI_Abort(comm, exit_internal_error);
    }
  catch (...)
    {
      std::cerr << "meshtie: unknown internal error on MPI rank "
                << Utilities::MPI::this_mpi_process(comm) << std::endl;
      disarm_exit_guard();
      MPI_Abort(comm, exit_internal_error);
    }
  disarm_exit_guard();
  return 0;
}
