/**
 * The tie report of a cycle, before the solve: per tied body pair its
 * counts (tied, untied, edge-only nodes, dropped DoFs), gap and overlap, the
 * side rule that chose the slave, a coarse slave, a line of tied nodes that
 * leaves the slave body a mechanism, the untied nodes' positions, the mortar
 * integration; then the pairs without contact, 'Pair tie methods' that name
 * no tied pair, and the mortar rules' warnings. Printed on @p pcout (rank
 * 0), returned for summary.json.
 */
#ifndef meshtie_output_tie_report_h
#define meshtie_output_tie_report_h

#include <deal.II/base/conditional_ostream.h>

#include <meshtie/base/json.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/ties/contact_parameters.h>
#include <meshtie/ties/ties.h>

namespace meshtie
{
  /** What report_tie_pairs() writes into summary.json. */
  struct TieReport
  {
    /** Per reported pair (listed, or with contact nodes). */
    Json pairs = Json::array();
    /** The mortar integration on curved faces, where there are some. */
    bool has_mortar_integration = false;
    Json mortar_integration;
  };

  /**
   * Print and return the tie report. A line of tied slave nodes that is all
   * that holds its body is an error in a static run (@p statics: the solve
   * would return one of infinitely many answers) and a warning otherwise.
   * Collective.
   */
  TieReport
  report_tie_pairs(dealii::ConditionalOStream &pcout,
                   const ElasticSystem        &system,
                   const Ties                 &ties,
                   const ContactParameters    &contact,
                   bool                        statics);
} // namespace meshtie

#endif
