/**
 * Subsection `Contact`: how bonded (tied) contact between bodies is found
 * and imposed; declared, parsed and checked next to the ties that use it.
 */
#ifndef meshtie_ties_contact_parameters_h
#define meshtie_ties_contact_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/types.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Contact`: bonded (tied) contact between bodies. */
  struct ContactParameters
  {
    /** Tie every pair of bodies whose surfaces meet (no user pairing). */
    bool automatic = true;
    /** Explicit pairs "slave:master" or "a:b"; when not empty only these are
     * tied. */
    std::vector<std::pair<std::string, std::string>> pairs;
    /** Pairs "a:b" never tied. */
    std::vector<std::pair<std::string, std::string>> excluded;
    /** Per body name: the only boundary ids that take part in ties (absent:
     * all). */
    std::map<std::string, std::vector<types::boundary_id>> surfaces;
    /** Per body name: boundary names given in 'Contact surfaces' (resolved into
     * surfaces). */
    std::map<std::string, std::vector<std::string>> surface_names;
    /** Which side of a pair is slave: the denser one, or the first of a listed
     * pair. */
    bool slave_as_listed = false;
    /** `Coarser slave limit`: largest master/slave face density ratio allowed
     * when the user fixes the slave side (node-to-face; 0: none). */
    double coarser_slave_limit = 4;
    /** Tolerances relative to the master face diameter (or absolute lengths).
     */
    bool   absolute_tolerances = false;
    double gap_tolerance       = 0.05;
    double search_distance     = 1.0;
    double inside_tolerance    = 0.01;
    /** Largest angle (degrees) between -n_master and n_slave. */
    double normal_angle = 30;
    /** Keep rigid rotations exact across gaps by the master's rotation times
     * the offset. */
    bool rigid_correction = true;
    /** Instead, move the tied slave nodes onto the master surface. */
    bool adjust_slave_nodes = false;
    /**
     * Entry 'Tie method': node-to-face collocation (the paper's eq. 8) or dual
     * mortar (u_s,i = D_i^-1 sum_j M_ij u_m,j, segment-based integration).
     */
    enum class Method
    {
      node_to_face,
      mortar
    };
    Method method = Method::node_to_face;
    /**
     * Entry 'Pair tie methods': the method of listed body pairs (either
     * order), overriding 'Tie method' for them.
     */
    std::map<std::pair<std::string, std::string>, Method> pair_methods;
    /** The method of the pair of bodies @p a and @p b (either order). */
    Method
    method_of(const std::string &a, const std::string &b) const;
    /** Entry 'Mortar edge subdivisions': straight pieces per face edge in the
     * clipping. */
    unsigned int mortar_edge_subdivisions = 1;
    /** `Mortar integration = element-based`: slave Gauss points projected, no
     * clipping. */
    bool mortar_element_based = false;
    /** Entry 'Mortar integration tolerance': the estimated integration error on
     * curved faces above which a run warns. */
    double mortar_integration_tolerance = 1e-5;
    /** Entry 'Mortar integration error estimate'. */
    bool mortar_error_estimate = true;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
  };

} // namespace meshtie

#endif
