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
#include <meshtie/scene/body.h>
#include <meshtie/simulator/simulator.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/rigid_modes.h>
#include <meshtie/ties/ties.h>

#include <memory>
#include <vector>

namespace meshtie
{
  struct Simulator::Cycle
  {
    Cycle(const unsigned int index, const MPI_Comm comm)
      : index(index)
      , timer(comm, true)
    {}

    const unsigned int                 index;
    /** Added to every body's order: 1 for the enriched scene of the p-hierarchical error estimate. */
    unsigned int                       degree_increment = 0;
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
    /** The groups of bodies that the supports leave free, and their free motions. */
    std::vector<UnsupportedGroup> free_groups;
    /**
     * How accurately the static solve determined reactions and interface
     * forces, relative to the loads: 10 x max('Tolerance', the reached
     * relative residual). Forces below it print as 0 (solver noise).
     */
    double force_accuracy = 1e-9;
    /** Per tie pair: how well it held after the solve (filled by the static phase). */
    Json tie_results = Json::array();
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
