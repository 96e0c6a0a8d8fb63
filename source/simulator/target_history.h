#ifndef meshtie_simulator_target_history_h
#define meshtie_simulator_target_history_h

// The target-accuracy mode's history (private to simulator/): one row a
// step, and its plot.
#include <meshtie/base/json.h>

#include <sstream>
#include <string>
#include <vector>

namespace meshtie
{
  /** One step of the target mode: its cost, the estimate and what it refined.
   */
  struct HistoryRow
  {
    unsigned int       step = 0;
    unsigned long long dofs = 0, enriched_dofs = 0, cells = 0;
    std::string        degrees;
    double wall = 0, step_time = 0, estimate = 0, energy = 0, raw = 0,
           calibration     = 1;
    double      true_error = -1;
    std::string action;
  };

  /** A log-log plot of the estimate (and the true error) against the DoFs, as
   * SVG. */
  std::string
  history_svg(const std::vector<HistoryRow> &rows,
              const double                   target,
              const std::string             &quantity);

  /** The history as the log's table, as CSV and as JSON (summary.json). */
  struct HistoryTexts
  {
    std::ostringstream table, csv;
    Json               json = Json::array();
  };

  /** The texts of @p history of the @p quantity (no wall times in test mode:
   * they change from run to run). */
  HistoryTexts
  history_texts(const std::vector<HistoryRow> &history,
                const std::string             &quantity,
                bool                           test_mode);
} // namespace meshtie

#endif
