/**
 * Subsection `Target accuracy`: the run refines its own discretisation
 * (the order of a body, or its cells where the error is singular) until the
 * estimated error of a named quantity meets a relative target, or a budget
 * (DoFs, wall time, steps) ends it (source/simulator/run_target.cc).
 */
#ifndef meshtie_simulator_target_parameters_h
#define meshtie_simulator_target_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <string>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Target accuracy`. */
  struct TargetAccuracyParameters
  {
    enum class Quantity
    {
      /** The target mode is off. */
      none,
      /** The energy norm of the whole assembly. */
      energy,
      strain_energy,
      /** The displacement of probe `probe` (subsection Output, 'Probe points').
       */
      probe,
      /** The total reaction of condition `reaction` ("body/condition"). */
      reaction,
      /** The frequency of mode `mode` (0-based) of the modal analysis. */
      frequency
    };
    Quantity     quantity = Quantity::none;
    unsigned int probe    = 0;
    unsigned int mode     = 0;
    std::string  reaction;
    /** The relative accuracy asked for. */
    double relative_accuracy = 1e-3;

    enum class Refinement
    {
      /** hp: the order of a body where its error is smooth, its cells where it
         is singular. */
      automatic,
      p,
      h
    };
    Refinement refinement = Refinement::automatic;
    /** Doerfler marking: the cells that hold this fraction of the squared error
     * estimate. */
    double marking_fraction = 0.5;
    /** Budgets (0: none): DoFs of a step, wall time of the run (s), steps. */
    unsigned long long max_dofs  = 0;
    double             max_time  = 0;
    unsigned int       max_steps = 12;
    /** Whether a target not met ends the run with an error (exit status 1). */
    bool fail_if_not_met = true;

    bool
    enabled() const
    {
      return quantity != Quantity::none;
    }
    /** The quantity as the log names it ("probe 1", "reaction base/clamp",
     * ...). */
    std::string
    quantity_name() const;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
  };
} // namespace meshtie

#endif
