/**
 * The target-accuracy mode's refinement (private to simulator/; the loop is
 * run_target.cc): every cell's indicator gathered from all ranks, cells
 * found singular or smooth by what the last step did to them, Doerfler
 * marking over the assembly, and per body the choice of a higher order, a
 * grading toward singular faces or split cells (hp).
 */
#ifndef meshtie_simulator_target_refinement_h
#define meshtie_simulator_target_refinement_h

#include <deal.II/lac/vector.h>

#include <meshtie/scene/body.h>
#include <meshtie/simulator/target_parameters.h>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>


namespace meshtie
{
  /** Every body's cells of every rank: CellId and indicator (deterministic
   * order). */
  struct CellIndicators
  {
    std::vector<std::string> ids;
    std::vector<float>       eta;
  };

  /** Every body's cell indicators of cycle @p cy, from all ranks. */
  std::vector<CellIndicators>
  gather_indicators(const std::vector<std::unique_ptr<Body>> &bodies,
                    const std::vector<Vector<float>>         &error_indicator,
                    MPI_Comm                                  comm);

  /**
   * What the target mode has refined so far and what it learnt about the
   * cells: the input of the next step's scene (orders, adaptive steps,
   * gradings) and the memory of the last step's indicators.
   */
  class TargetRefinement
  {
  public:
    TargetRefinement(const TargetAccuracyParameters &tp,
                     unsigned int                    n_bodies,
                     MPI_Comm                        comm);

    /** The next step's scene: per body the order raised by, the adaptive
     * steps, the box gradings ("" = the body's own). */
    std::vector<unsigned int>              degree_increase;
    std::vector<std::vector<AdaptiveStep>> adaptive;
    std::vector<std::string>               grading;
    /** Per body the box's subdivisions ({0, 0, 0}: its own). */
    std::vector<std::array<unsigned int, 3>> subdivisions;

    /**
     * Refine after step @p cy whose cells' indicators are @p cells: classify
     * the cells, mark, and per body choose. Returns what was done (the
     * history's words); @p predicted_dofs is the next step's size.
     */
    std::string
    refine(const std::vector<std::unique_ptr<Body>>     &bodies,
           const std::vector<CellIndicators>            &cells,
           const std::vector<std::vector<unsigned int>> &tied_to,
           double                                       &predicted_dofs);

  private:
    /** The last step's action on a body. */
    enum class Action
    {
      none,
      p,
      h,
      grade
    };

    const TargetAccuracyParameters &tp;
    const MPI_Comm                  comm;
    std::vector<Action>             last_action;
    /** The last step's indicators ("body:cell id" -> eta) and the cells
     * found singular. */
    std::map<std::string, float> eta_before;
    std::map<std::string, bool>  singular;
    /**
     * Per body: the last measurement after its order rose found every one of
     * its cells singular (at least two). That is no singularity, which is
     * local, but an error held elsewhere: at a joint with a body of lower
     * order (refine() raises that one's order instead).
     */
    std::vector<bool> all_cells_singular;

    /** Singular or smooth, where the last step measured it. */
    void
    classify(const std::vector<std::unique_ptr<Body>> &bodies,
             const std::vector<CellIndicators>        &cells);
    /** Whether cell @p id of body @p b (or its nearest classified ancestor)
     * is singular. */
    bool
    is_singular(unsigned int b, std::string id) const;
    /** Doerfler marking over the assembly: per body the marked cells. */
    std::vector<std::vector<unsigned int>>
    mark(const std::vector<CellIndicators> &cells) const;
    /** What was learnt of body @p b's cells (singular or smooth) forgotten.
     */
    void
    forget_cells(unsigned int b);
    /** The body whose order raised would help body @p b: where every cell
     * of @p b kept its error when its order rose (all_cells_singular) and a
     * body tied to it has a lower order, the lowest such; -1 otherwise. */
    int
    joint_partner(const std::vector<std::unique_ptr<Body>>     &bodies,
                  const std::vector<std::vector<unsigned int>> &tied_to,
                  unsigned int                                  b) const;
    /** Body @p b's refinement of its marked cells @p marked; its words. */
    std::string
    refine_body(unsigned int                     b,
                const Body                      &body,
                const CellIndicators            &cells,
                const std::vector<unsigned int> &marked,
                Action                          &choice,
                double                          &predicted_dofs);
  };
} // namespace meshtie

#endif
