/**
 * CG's estimate of its own algebraic error in the energy norm, and a
 * SolverControl that stops on it (the automatic tolerance of the static
 * solve, static_solver.cc).
 */
#ifndef meshtie_solvers_energy_error_control_h
#define meshtie_solvers_energy_error_control_h

#include <deal.II/lac/solver_control.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /**
   * CG's own estimate of its error in the energy norm, and a stop on it.
   * For CG, |x* - x_k|_K^2 = sum_{j >= k} alpha_j (r_j, z_j) (Hestenes and
   * Stiefel; z = P^-1 r): the last `delay` terms estimate the error of the
   * iterate `delay` steps back (Strakos and Tichy 2002), which is above the
   * current iterate's (the energy error of CG decreases monotonically). The
   * coefficients come from SolverCG: at iteration k >= 2, alpha_{k-2} and
   * beta_{k-1} = (r_{k-1}, z_{k-1}) / (r_{k-2}, z_{k-2}), so (r_0, z_0) is
   * computed once before. Relative to |u|_K, with u the solution before
   * this run (0 at the start, the solution being corrected on a restart)
   * plus what this run added.
   */
  class EnergyErrorControl : public SolverControl
  {
  public:
    static constexpr unsigned int delay = 10;

    EnergyErrorControl(const unsigned int max_steps,
                       const double       residual_tolerance,
                       const double       r0_dot_z0,
                       const double       base_energy,
                       const double       target)
      : SolverControl(max_steps, residual_tolerance, false, false)
      , g(r0_dot_z0)
      , base_energy(base_energy)
      , target(target)
    {}

    /** alpha_{k-2} and beta_{k-1} of SolverCG's iteration k. */
    void
    coefficients(const double alpha, const double beta)
    {
      terms.push_back(alpha * g);
      total += alpha * g;
      g *= beta;
    }

    /**
     * The estimated relative energy error of the last iterate (1 before
     * `delay` terms): the terms fall geometrically, by rho per
     * iteration over the last `delay` of them, so the tail after the last
     * known term t is t rho / (1 - rho); never above the window's sum (the
     * error `delay` iterations back), which it is where rho nears 1.
     */
    double
    relative_error() const
    {
      if (terms.size() < delay)
        return 1.;
      double window = 0;
      for (std::size_t j = terms.size() - delay; j < terms.size(); ++j)
        window += terms[j];
      const double last  = terms.back();
      const double first = terms[terms.size() - delay];
      double       tail  = window;
      if (last > 0 && first > 0 && last < first)
        {
          const double rho = std::pow(last / first, 1. / (delay - 1));
          tail             = std::min(window, last * rho / (1 - rho));
        }
      const double reference = base_energy + total;
      return reference > 0 ? std::sqrt(std::max(0., tail) / reference) : 0.;
    }


    State
    check(const unsigned int step, const double value) override
    {
      const State state = SolverControl::check(step, value);
      if (state != iterate || !(target > 0) || relative_error() > target)
        return state;
      lcheck     = success;
      met_target = true;
      return success;
    }

    bool met_target = false;

  private:
    std::vector<double> terms;
    double              g, total = 0, base_energy, target;
  };
} // namespace meshtie

#endif
