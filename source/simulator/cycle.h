/**
 * What one refinement cycle of a run builds, phase by phase (private to the
 * simulator's translation units): the bodies, the elastic system and the
 * ties, the cycle's record in the summary and its phase timings.
 */
#ifndef meshtie_simulator_cycle_h
#define meshtie_simulator_cycle_h

#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>

#include <meshtie/base/json.h>
#include <meshtie/output/error_estimate.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/scene/body.h>
#include <meshtie/simulator/simulator.h>
#include <meshtie/solvers/solver_plan.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/rigid_modes.h>
#include <meshtie/ties/ties.h>

#include <cmath>
#include <memory>
#include <vector>

namespace meshtie
{
  /**
   * What the p-hierarchical error estimate of a static solve found
   * (relative figures; see Simulator::estimate_static_error).
   */
  struct StaticEstimate
  {
    bool   available = false;
    double energy = 0, strain_energy = 0;
    /** Below this the relative energy estimate is the solve's noise (printed as
     * a bound). */
    double energy_floor = 0;
    /** Per probe (NaN where the probe is in no body); per reaction,
     * "body/condition". */
    std::vector<double>      probes;
    std::vector<std::string> reaction_names;
    std::vector<double>      reactions;
    unsigned long long       enriched_dofs = 0;
    double                   time          = 0;
    /** The values themselves, at p and at p + 1: strain energy, probes,
     * reactions. */
    double                    strain_energy_value = 0, strain_energy_fine = 0;
    std::vector<Tensor<1, 3>> probe_value, probe_fine, reaction_value,
      reaction_fine;
    /** Per probe the exact displacement where 'Exact displacement' gives one
     * (probe_known). */
    std::vector<Tensor<1, 3>> probe_exact;
    std::vector<bool>         probe_known;
  };

  /**
   * What the p-hierarchical error estimate of a modal analysis found, per
   * mode (NaN for rigid-body modes and where there is no estimate; see
   * Simulator::estimate_modal_error).
   */
  struct ModalEstimate
  {
    bool available = false;
    /** Relative error of the frequency, |f - f+| / f+; and of the mode shape in
     * energy. */
    std::vector<double> frequency, shape;
    /** The frequencies f and the enriched ones f+ (Hz). */
    std::vector<double> value, enriched;
    unsigned long long  enriched_dofs = 0;
    /** The enriched eigen-problem: "subspace iteration" (and its steps) or the
     * eigen-solver's name. */
    std::string  solve;
    unsigned int subspace_steps = 0;
    double       time           = 0;
    /**
     * Relative eigenvalue differences below this are the eigen-solves' noise
     * (frequencies: half of it, mode shapes: its square root).
     */
    double floor = 0;
  };

  /** The rigid-body modes among the computed ones: zero up to the
   * round-off of the shifted operator (1e-12 of the largest eigenvalue). */
  struct RigidModes
  {
    double lambda_max = 0, threshold = 0;
    /** The first elastic mode (0-based: the supports' count of free rigid
     * motions) and its frequency. */
    unsigned int e         = 0;
    double       f_elastic = 0;
    /** Modes at zero, and modes below mode e above zero (spurious). */
    unsigned int n_zero = 0, n_near = 0;

    bool
    is_rigid(const double lambda) const
    {
      return std::abs(lambda) <= threshold;
    }
  };

  /** The frequency (Hz) of eigenvalue @p lambda, negative for a negative
   * one. */
  double
  modal_frequency(double lambda);

  /** The rigid-body modes of @p res, where the supports leave
   * @p expected_rigid_modes rigid motions free. */
  RigidModes
  count_rigid_modes(const ModalResults &res, unsigned int expected_rigid_modes);

  /** The mode table's figures: per mode its JSON, the graphics' labels, the
   * sum of the effective masses, the largest eigen-residual. */
  struct ModeTable
  {
    Json                     modes = Json::array();
    std::vector<std::string> labels;
    Tensor<1, 3>             effective_sum;
    double                   max_residual = 0;
  };

  /** The scales a static run's figures are judged by: what is round-off. */
  struct StaticScales
  {
    /** The largest Young's modulus, the assembly's size. */
    double e_max = 0, length = 0;
    /** E max|u| L, and the larger of it and the loads' scale. */
    double stiff_force = 0, force_scale = 0;
    /** Stresses below this (1e-8 E max|u| / L) are round-off. */
    double stress_zero = 0;
    /** No strain energy (below 1e-12 E max|u|^2 L): a rigid motion. */
    bool no_strain = false;
  };

  /** The balance of reactions and loads, and what explains it. */
  struct ForceBalance
  {
    /** The relative imbalance and the limit the solve allows it. */
    double balance = 0, limit = 0;
    /** The largest lambda / (2 mu) of the bodies (1 at least), and its body.
     */
    double      ratio = 1;
    std::string stiffest;
    /** The solve's relative residual (at least its tolerance), and the
     * right-hand side's norm against the balance's scale (1 at least). */
    double residual = 0, f_ratio = 1;
    /** A prescribed rigid motion; its round-off within the limit; a nearly
     * incompressible body's share beyond it. */
    bool rigid_motion = false, rigid_noise = false,
         incompressible_share = false;
  };

  /** The scales the static error estimate's figures are judged by: what
   * is the two solves' noise (Simulator::estimate_scales()). */
  struct EstimateScales
  {
    /** The accuracy of the two solves, 'Tolerance', and the relative figure
     * below which an estimate is their noise (of a reaction: also the
     * balance's accuracy). */
    double accuracy = 0, tolerance = 0, floor = 0, reaction_floor = 0;
    /** CG stopped on an energy target; the run is a test (figures at the
     * round-off floor print without their digits). */
    bool energy_stopped = false, test_mode = false;
    /** The assembly's size; |u_p+1 - u_p| / L; the larger max |u|; the energy
     * norm relative figures take; E max|u| L. */
    double length = 0, strain_unit = 0, u_max = 0, energy_ref = 0,
           stiff_force = 0;

    /** @p x, or the bound it is below (noise). */
    std::string
    figure(const double x, const double bound) const;
  };

  /** A quantity whose estimate and true error are compared (effectivity). */
  struct Effectivity
  {
    std::string name;
    double      estimate, error;
  };

  /**
   * The p-hierarchical estimate's enriched scene and its solution, kept
   * where the automatic tolerance solved it beside the scene
   * (solve_to_estimate()); estimate_static_error() then uses it instead of
   * building and solving it again.
   */
  struct Simulator::EnrichedScene
  {
    std::unique_ptr<Cycle>        cycle;
    TrilinosWrappers::MPI::Vector solution, condensed;
    SolveStatistics               stats;
    /** Its accuracy (as Cycle::solve_accuracy). */
    double accuracy = 1e-10;
    /** Why building or solving it failed (empty: it did not). */
    std::string failure;
    /** Wall time of its build and solves. */
    double time = 0;
    /**
     * The results of both solutions as the automatic tolerance last
     * evaluated them (valid: of the final solutions), for the results and
     * the estimate to use instead of evaluating them again.
     */
    bool                                                    evaluated = false;
    StaticResults                                           res, fres;
    EnergyDifference                                        difference;
    std::vector<LinearAlgebra::distributed::Vector<double>> u_fine;
  };

  struct Simulator::Cycle
  {
    Cycle(const unsigned int index, const MPI_Comm comm)
      : index(index)
      , global_refinements(index)
      , timer(comm, true)
    {}

    /** The number of this cycle (of 'Refinement cycles', or a step of the
     * target mode). */
    const unsigned int index;
    /** Global refinements of every body on top of its own (a cycle's index; 0
     * in the target mode). */
    unsigned int global_refinements;
    /** Added to every body's order: 1 for the enriched scene of the
     * p-hierarchical error estimate. */
    unsigned int degree_increment = 0;
    /** Per body (or empty): its order raised by the target-accuracy mode, and
     * its adaptive steps. */
    std::vector<unsigned int>              degree_increase;
    std::vector<std::vector<AdaptiveStep>> adaptive;
    /** Per body (or empty): a box's 'Grading' as the target-accuracy mode set
     * it ("" = its own). */
    std::vector<std::string> grading;
    /** Per body the box's subdivisions chosen by the target mode ({0, 0, 0}:
     * the body's own). */
    std::vector<std::array<unsigned int, 3>> subdivisions;
    /** The static error estimate (filled by estimate_static_error). */
    StaticEstimate estimate;
    /** The modal error estimate (filled by run_modal). */
    ModalEstimate modal_estimate;
    /** The modal analysis' frequencies (Hz, signed) and which modes are rigid.
     */
    std::vector<double> frequencies;
    std::vector<bool>   rigid;
    /** Whether run_modal leaves the reference-frequency checks to the caller (a
     * target step). */
    bool defer_modal_checks = false;
    /** The mode (0-based) whose shape error makes error_indicator in a modal
     * run, or -1. */
    int indicator_mode = -1;
    /** Per body, per active cell of this rank: the estimate's indicator (energy
     * norm). */
    std::vector<Vector<float>> error_indicator;
    /** This cycle's entry in summary.json, and its phases (time, memory). */
    Json                               json;
    Json                               phases = Json::array();
    Timer                              timer;
    std::vector<std::unique_ptr<Body>> bodies;
    std::unique_ptr<ElasticSystem>     system;
    std::unique_ptr<Ties>              ties;
    /** Largest cell diameter over all bodies. */
    double h_max = 0;
    /** Rigid-body motions the supports leave free (modal runs only). */
    unsigned int expected_rigid_modes = 0;
    /** The groups of bodies that the supports leave free, and their free
     * motions. */
    std::vector<UnsupportedGroup> free_groups;
    /**
     * How accurately the static solve determined reactions and interface
     * forces, relative to the loads: 10 x max('Tolerance', the reached
     * relative residual). Forces below it print as 0 (solver noise).
     */
    double force_accuracy = 1e-9;
    /**
     * Above that, how accurately the reactions balance the loads where a
     * nearly incompressible body amplifies the residual into them (the
     * measured imbalance; 0 otherwise): the floor of their error estimates.
     */
    double reaction_accuracy = 0;
    /** Why the reactions are known only to reaction_accuracy (for the
     * estimate's line). */
    std::string reaction_accuracy_reason;
    /** Largest relative deviation of a body's von Mises maximum from the exact
     * one there. */
    double von_mises_deviation = 0;
    /** Per tie pair: how well it held after the solve (filled by the static
     * phase). */
    Json tie_results = Json::array();
    /** Per tie pair: below this a relative stress difference is round-off
     * (tie_results). */
    std::vector<double> tie_stress_floor;
    /** Per tie pair: the interface traction was above round-off (measured). */
    std::vector<bool> tie_traction_measured;
    /**
     * The relative accuracy the static solution may claim: 'Tolerance' (a
     * relative residual), or with 'Tolerance = automatic' the energy target
     * CG stopped on (solve_to_estimate()). Figures below about 100 x it of
     * their scale are the solve's noise.
     */
    double solve_accuracy = 1e-10;
    /** The static solve was iterative (CG or GMRES), not a factorization. */
    bool iterative_solve = false;
    /** CG stopped on an energy target (not a residual): the automatic tolerance
     * acted. */
    bool energy_stopped = false;
    /** The estimated relative algebraic error of the static solve in energy
     * (-1: none). */
    double algebraic_error = -1;
    /** What set the automatic tolerance's last energy target (for the log). */
    std::string algebraic_target_reason;
    /**
     * The factorization of a direct static solve, kept for the coarse level
     * of the p-hierarchical estimate's solve (released after it).
     */
    std::shared_ptr<DirectFactorization> factorization;
    /** Build the stiffness operator matrix-free whatever 'Type' says (that
     * solve). */
    bool force_matrix_free = false;
    /** The solvers of this cycle's scene, made once its constraints are known
     * (assemble_system()). */
    SolverPlan plan;

    using Enriched = EnrichedScene;
    std::unique_ptr<Enriched> enriched;
    /** The target mode: the estimate's scene at p + 1 and the solution at p,
     * kept for Simulator::target_cancellation(). */
    std::unique_ptr<Enriched>                               target_enriched;
    std::vector<LinearAlgebra::distributed::Vector<double>> target_u;
  };

  inline Json
  json_vec(const Tensor<1, 3> &v)
  {
    Json a = Json::array();
    for (unsigned int d = 0; d < 3; ++d)
      a.push_back(v[d]);
    return a;
  }

  /** Peak resident memory of this process, in MB. */
  inline double
  peak_memory_mb()
  {
    Utilities::System::MemoryStats stats;
    Utilities::System::get_memory_stats(stats);
    return stats.VmHWM / 1024.;
  }
} // namespace meshtie

#endif
