/**
 * The driver of one meshtie run: builds the bodies of the scene, the
 * elastic system, solves, postprocesses and writes the graphics and the
 * machine-readable summary, once per refinement cycle. Progress goes to
 * rank 0's standard output in fixed, grep-friendly lines.
 */
#ifndef meshtie_simulator_simulator_h
#define meshtie_simulator_simulator_h

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <meshtie/base/json.h>
#include <meshtie/simulator/parameters.h>

#include <functional>
#include <memory>

namespace meshtie
{
  class ElasticSystem;
  class Ties;
  class OutputFolder;
  struct StaticResults;
  struct SolveStatistics;
  struct InterfaceTraction;
  struct ModalResults;
  struct ModalEstimate;
  struct HistoryRow;
  struct StaticScales;
  struct RigidModes;
  struct ModeTable;
  struct ForceBalance;
  struct EstimateScales;
  struct Effectivity;
  struct MemoryBudget;
  class Body;

  class Simulator
  {
  public:
    Simulator(const Parameters &parameters,
              ParameterHandler &prm,
              const MPI_Comm    comm);
    ~Simulator();

    /** Run all cycles; throws InputError or ComputationError on failure. */
    void
    run();

    /** What a cycle leaves for the verification across cycles (errors,
     * rates, probes). */
    struct CycleRecord
    {
      double                             h = 0, l2 = 0, energy = 0, stress = 0;
      unsigned long long                 n_dofs = 0;
      std::vector<Tensor<1, 3>>          probes;
      std::vector<bool>                  probe_found;
      std::vector<SymmetricTensor<2, 3>> probe_stress;
      /** Largest relative deviation of a body's von Mises maximum from the
       * exact one there. */
      double von_mises_deviation = 0;
      /** The relative accuracy of the static solve (Cycle::solve_accuracy). */
      double solve_accuracy = 1e-10;
    };

  private:
    /** What one cycle builds (source/simulator/cycle.h). */
    struct Cycle;
    /** The static estimate's scene at p + 1 and its solution (cycle.h). */
    struct EnrichedScene;

    // the phases of a cycle, in order (run_scene.cc, run_static.cc,
    // run_modal.cc)
    void
    build_bodies(Cycle &cycle);
    /** What the memory checks of the bodies assume of the solvers: matrix-free
     * or assembled, a factorization, the modes' vectors. */
    MemoryBudget
    memory_budget() const;
    /** All bodies together against the memory of the run (each alone was
     * checked before its mesh was refined); sets budget.total_dofs. */
    void
    check_total_memory(const std::vector<std::unique_ptr<Body>> &bodies,
                       MemoryBudget                             &budget);
    void
    build_system(Cycle &cycle);
    void
    build_ties(Cycle &cycle);
    /** The tie pairs' counts, gaps, moments and mortar diagnostics, and the
     * totals of DoFs (log and JSON). */
    void
    report_ties(Cycle &cycle);
    void
    check_supports(Cycle &cycle);
    void
    assemble_system(Cycle &cycle);
    CycleRecord
    run_static(Cycle &cycle);
    /** The static solve itself: to the automatic tolerance, or once (a
     * direct solve keeping its factorization for the estimate). */
    void
    solve_static_once(Cycle                         &cycle,
                      TrilinosWrappers::MPI::Vector &solution,
                      SolveStatistics               &stats);
    /** The solver's line (digits only outside test mode), the round-off
     * floor's warning, the iteration bound's verdict. */
    void
    report_static_solve(Cycle &cycle, const SolveStatistics &stats);
    /** The solver's entry in summary.json. */
    Json
    static_solve_json(const Cycle &cycle, const SolveStatistics &stats);
    void
    solve_static_system(Cycle                         &cycle,
                        TrilinosWrappers::MPI::Vector &solution,
                        SolveStatistics               &stats);
    StaticResults
    static_results(Cycle                               &cycle,
                   const TrilinosWrappers::MPI::Vector &solution,
                   const SolveStatistics               &stats,
                   std::vector<LinearAlgebra::distributed::Vector<double>> &u);
    /** Each body's stress extremes (log; summary.json's "stress"), against
     * the exact stress where one is given (report_static.cc). */
    Json
    report_stresses(Cycle               &cycle,
                    const StaticResults &res,
                    const StaticScales  &scales);
    /** The point forces and the bodies that hold them (the first 10 in the
     * log, all in the JSON). */
    Json
    report_point_forces(const Cycle &cycle);
    /** The imbalance of reactions and loads and the limit the solve allows
     * it. */
    ForceBalance
    measure_force_balance(const Cycle           &cycle,
                          const StaticResults   &res,
                          const SolveStatistics &stats,
                          const StaticScales    &scales) const;
    void
    print_force_balance(const Cycle           &cycle,
                        const ForceBalance    &balance,
                        const SolveStatistics &stats);
    /** The balance explained (a warning, and the reactions' accuracy) or
     * failed (a ComputationError naming every reaction). */
    void
    judge_force_balance(Cycle               &cycle,
                        const ForceBalance  &balance,
                        const StaticResults &res,
                        const StaticScales  &scales,
                        Json                &results);
    /** Each probe's displacement and stress, or where it missed. */
    Json
    report_probes(const Cycle         &cycle,
                  const StaticResults &res,
                  const StaticScales  &scales);
    InterfaceTraction
    tie_results(
      Cycle                                                         &cycle,
      const TrilinosWrappers::MPI::Vector                           &solution,
      const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
      const StaticResults                                           &res);
    CycleRecord
    static_record(Cycle &cycle, const StaticResults &res);
    /**
     * Per tie pair, after the error estimate (report_ties.cc): the share of
     * the estimated error that the cells at the joint hold against their
     * share of the volume, and where the largest traction misfits are (on the
     * rim of the joint or inside it): a verdict with what to do.
     */
    void
    tie_verdicts(Cycle &cycle, const InterfaceTraction &traction);
    /**
     * The estimated discretisation error of the static solution @p u
     * (run_estimate.cc): the scene built and solved again with every order
     * raised by one, quietly; the estimates printed and recorded, with their
     * effectivity where an exact answer is known. Returns each body's error
     * indicator per cell (empty if there is no estimate).
     */
    std::vector<Vector<float>>
    estimate_static_error(
      Cycle                                                         &cycle,
      const StaticResults                                           &res,
      const std::vector<LinearAlgebra::distributed::Vector<double>> &u);
    /**
     * The estimate's scene at p + 1 in cycle.enriched, solved and evaluated
     * (run_estimate.cc): kept from the automatic tolerance, or built and
     * solved as the scene was (with a direct solve: two levels, its
     * factorization the coarse one), quietly; its failure recorded there.
     * @p je gets how it was solved.
     */
    void
    complete_enriched(
      Cycle                                                         &cycle,
      const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
      Json                                                          &je);
    /** What is noise among the estimate's figures (run_estimate.cc). */
    EstimateScales
    estimate_scales(const Cycle         &cycle,
                    const StaticResults &res,
                    const EnrichedScene &enriched) const;
    // the estimate's figures printed and recorded (report_estimate.cc): the
    // energy (whole scene, per body, strain energy), the probes (with the
    // true errors where an answer is known), the reactions; the effectivity
    // printed and checked against 'Effectivity range' (throws outside it)
    void
    report_energy_estimates(Cycle                &cycle,
                            const StaticResults  &res,
                            const EnrichedScene  &enriched,
                            const EstimateScales &scales,
                            double                estimate_time,
                            Json                 &je);
    void
    report_probe_estimates(Cycle                    &cycle,
                           const StaticResults      &res,
                           const StaticResults      &fres,
                           const EstimateScales     &scales,
                           std::vector<Effectivity> &effectivity,
                           Json                     &je);
    void
    report_reaction_estimates(Cycle                &cycle,
                              const StaticResults  &res,
                              const StaticResults  &fres,
                              const EstimateScales &scales,
                              Json                 &je);
    void
    report_effectivity(Cycle                          &cycle,
                       const StaticResults            &res,
                       const std::vector<Effectivity> &effectivity,
                       const EstimateScales           &scales,
                       Json                           &je);
    /**
     * The estimate's scene at p + 1 of a direct run (run_estimate.cc):
     * matrix-free CG with two levels, the direct solve's factorization
     * (cycle.factorization) as the coarse one, from the interpolated solution
     * @p u; kept in cycle.enriched. Returns why it failed (empty: it did not).
     */
    std::string
    solve_enriched_two_level(
      Cycle                                                         &cycle,
      const std::vector<LinearAlgebra::distributed::Vector<double>> &u);
    /**
     * Whether the static solve of @p cycle holds its algebraic error below
     * the estimated discretisation error ('Tolerance = automatic' with CG
     * and a p-hierarchical estimate).
     */
    bool
    automatic_algebraic_error(const Cycle &cycle) const;
    /**
     * 'Tolerance = automatic' (run_estimate.cc): the scene and the
     * estimate's enriched scene solved by CG to an energy target, 1e-7
     * first, then 1/20 of the smallest estimated relative error of the
     * energy, the probes and the reactions, warm-started, until both solves
     * meet it; the enriched solve is kept in cycle.enriched.
     */
    void
    solve_to_estimate(Cycle                         &cycle,
                      TrilinosWrappers::MPI::Vector &solution,
                      SolveStatistics               &stats);
    /**
     * The energy target the solves need for the estimate of their
     * solutions (see solve_to_estimate()); @p target: the one they met.
     */
    double
    needed_algebraic_error(Cycle                               &cycle,
                           const TrilinosWrappers::MPI::Vector &solution,
                           const double                         target);
    /**
     * The target-accuracy mode (run_target.cc): steps of solve, estimate and
     * refinement until the estimate meets 'Relative accuracy' or a budget
     * ends it; the history in the log, target-history.csv and .svg.
     */
    void
    run_target(Json &cycles, std::vector<CycleRecord> &records);
    /**
     * Step @p step of the target mode, whose estimate @p raw times @p factor
     * (its calibration) would end the run: the factor to apply, larger where
     * the bodies' shares of the quantity's change at p + 1 (a probe, the
     * strain energy) cancel by more (said in the log); from the scene at
     * p + 1 that estimate_static_error() kept, which it frees
     * (run_estimate.cc).
     */
    double
    target_cancellation(Cycle             &cy,
                        const unsigned int step,
                        const double       raw,
                        const double       factor);
    /** One target step's scene built and analysed (static, and modal for a
     * frequency). */
    void
    run_target_step(Cycle &cy, std::vector<CycleRecord> &records);
    /** The target mode's history (log, target-history.csv and .svg,
     * summary.json) and its verdict. */
    void
    report_target(const std::vector<HistoryRow> &history,
                  bool                           met,
                  const std::string             &stopped);
    /** A target step's row of the history: its cost, the estimate
     * (calibrated and raw), the true error where the run knows it. */
    HistoryRow
    target_history_row(const Cycle                    &cy,
                       unsigned int                    step,
                       double                          estimate,
                       double                          raw,
                       double                          calibration,
                       double                          wall,
                       double                          step_time,
                       const std::vector<CycleRecord> &records) const;
    /** The target mode's verdict when the target was not met (thrown by
     * finish()). */
    std::string target_failure;
    /** A target met by the estimate but not by the known true error. */
    std::string target_verification_failure;
    /**
     * Run @p work with the console silent, keeping the run's figures that
     * the work may set (the enriched scene of an error estimate: its lines,
     * warnings and figures are its own, not the user's). Returns the error
     * message if it threw, else an empty string.
     */
    std::string
    quietly(const std::function<void()> &work);
    /**
     * The scene of @p cycle built again in @p fine with every order raised by
     * one (an estimate's enriched scene), up to its assembled system.
     */
    void
    build_enriched(const Cycle &cycle, Cycle &fine);
    /** A modal analysis of the cycle's scene (after its static one, if any). */
    void
    run_modal_analysis(Cycle &cy);
    /**
     * `--dry-run` (simulator.cc): what the scene of @p cy costs per rank
     * (cells, DoFs, tie rows: min, mean, max), the memory estimate and the
     * static solver the run would use; the summary written, no solve.
     */
    void
    report_dry_run(Cycle &cy);
    void
    report_convergence(const std::vector<CycleRecord> &records);
    /** Verification verdict, then summary.json (last). */
    void
    finish(const std::vector<CycleRecord> &records);

    /** Run @p work; exceptions other than meshtie's become a PhaseError naming
     * @p phase. */
    void
    in_phase(const std::string &phase, const std::function<void()> &work) const;

    /** Leave the current phase: record wall time and peak memory. */
    void
    end_phase(Json &phases, const std::string &name, Timer &timer);
    void
    write_input_copies();
    /** The modal phase of a cycle: mass (or its operator), eigen-solve,
     * results. */
    void
    run_modal(Cycle &cycle);
    /**
     * The eigen-solve of the cycle's system (after its static phases): the
     * operators it needs (matrix-free or assembled, the mass) and the modes.
     * @p talk: the user's scene (its progress line and timing sections).
     * With @p start (approximate modes of this system), the modes are those
     * of a subspace iteration from them (improve_modes()), no eigen-solve.
     */
    ModalResults
    solve_modal_system(
      Cycle                                            &cycle,
      bool                                              talk,
      const std::vector<TrilinosWrappers::MPI::Vector> *start = nullptr);
    /**
     * The estimated errors of the modes @p res (run_modal_estimate.cc): the
     * eigen-problem solved again, quietly, with every order raised by one;
     * the i-th frequency against the enriched i-th. Prints only where it
     * fails; run_modal() prints the figures in its table.
     */
    ModalEstimate
    estimate_modal_error(Cycle &cycle, const ModalResults &res);
    /**
     * The modes of @p cycle against 'Reference frequencies' (subsection
     * Verification), and the effectivity of their estimates: printed, and
     * thrown as a ComputationError where a check fails.
     */
    void
    check_reference_frequencies(Cycle &cycle);
    /** The eigen-solver used, and the entries of subsection Modal analysis
     * it does not use (report_modes.cc). */
    void
    report_eigen_solver(const ModalResults &res);
    /** The rigid-body modes against the supports' count (a warning where
     * they differ). */
    void
    report_rigid_modes(const Cycle        &cycle,
                       const ModalResults &res,
                       const RigidModes   &rigid);
    /** The largest estimated errors of the @p n modes (a warning above 10 %).
     */
    void
    report_modal_estimate(const ModalEstimate &est, unsigned int n);
    /** The mode table (log, JSON), each mode's masses and its graphics. */
    ModeTable
    mode_table(const Cycle        &cycle,
               const ModalResults &res,
               const RigidModes   &rigid,
               double              total_mass);
    /** All modes as one collection of multiblocks (modes.pvd). */
    void
    write_mode_collection(const ElasticSystem            &system,
                          const std::vector<std::string> &labels);
    /** The stress extremes of the mass-normalized elastic shapes. */
    void
    report_mode_stresses(const Cycle        &cycle,
                         const ModalResults &res,
                         const RigidModes   &rigid,
                         Json               &modes);
    void
    check_verification(const std::vector<CycleRecord> &records) const;
    /** Relative deviation of the assembly's volume from 'Exact volume' (last
     * cycle). */
    double volume_deviation = 0;

    const Parameters  &parameters;
    ParameterHandler  &prm;
    const MPI_Comm     comm;
    ConditionalOStream pcout;
    TimerOutput        timer_output;
    Json               summary;
    /** The output folder, owned (locked) from the start of run() to its end. */
    std::unique_ptr<OutputFolder> folder;
  };
} // namespace meshtie

#endif
