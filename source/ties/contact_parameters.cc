#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/ties/contact_parameters.h>

#include <algorithm>

namespace meshtie
{
  void
  ContactParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Contact");
    prm.declare_entry(
      "Automatic detection",
      "true",
      Patterns::Bool(),
      "Tie every pair of bodies whose boundaries meet, found "
      "automatically (node-to-face pairs by the criteria of "
      "Kukushkin et al. 2019). Only bodies whose bounding boxes, "
      "inflated by the search distance, overlap are searched. "
      "false: tie only the pairs in 'Tie pairs'.");
    prm.declare_entry(
      "Tie pairs",
      "",
      Patterns::Anything(),
      "Body pairs to tie, 'a:b' separated by commas. When not "
      "empty, only these pairs are tied, and a listed pair that "
      "finds no node-to-face pair is an error.");
    prm.declare_entry(
      "Excluded pairs",
      "",
      Patterns::Anything(),
      "Body pairs 'a:b', separated by commas, that are never tied.");
    prm.declare_entry(
      "Contact surfaces",
      "",
      Patterns::Anything(),
      "Restrict the ties of some bodies to some of their boundary "
      "ids or names: 'body: id, id; body: id', e.g. 'frame: 3, 4; "
      "panel: 0' or 'bracket: x0; panel: top'. "
      "Bodies not listed take part with their whole boundary.");
    prm.declare_entry(
      "Slave side",
      "denser",
      Patterns::Selection("denser|first listed"),
      "Which body of a pair carries the slave nodes. 'denser': "
      "the body with more face DoFs per length on the contact "
      "region (finer mesh or higher order), which gives the "
      "smaller error for node-to-face ties. 'first listed': the "
      "first body of each entry of 'Tie pairs'.");
    prm.declare_entry(
      "Coarser slave limit",
      "4",
      Patterns::Double(0),
      "Node-to-face ties with a slave side coarser than its master do "
      "not converge (the master's finer field is sampled at the slave's "
      "few nodes). A run warns when a slave has fewer than half the face "
      "DoFs per length of its master, and stops when 'Slave side = first "
      "listed' makes it coarser by more than this factor. 0: no limit "
      "(you mean it).");
    prm.declare_entry("Tolerance type",
                      "relative",
                      Patterns::Selection("relative|absolute"),
                      "'relative': 'Gap tolerance' and 'Search distance' are "
                      "fractions of the diameter of the master face; "
                      "'absolute': lengths.");
    prm.declare_entry(
      "Gap tolerance",
      "0.05",
      Patterns::Double(0),
      "Largest distance from a slave node to its projection on "
      "the master surface that is still tied (gaps and overlaps "
      "alike).");
    prm.declare_entry("Search distance",
                      "1.0",
                      Patterns::Double(0),
                      "A master face is a candidate for a slave node when its "
                      "centre lies closer than this (plus the gap tolerance).");
    prm.declare_entry(
      "Inside tolerance",
      "0.01",
      Patterns::Double(0, 0.5),
      "How far outside the master face, in reference coordinates "
      "of the face, a projection may fall and still count as inside.");
    prm.declare_entry(
      "Normal angle",
      "30",
      Patterns::Double(0, 90),
      "Largest angle, in degrees, between the slave normal at the "
      "node and the reversed master normal at the projection.");
    prm.declare_entry(
      "Rigid-body correction",
      "offset",
      Patterns::Selection("offset|adjust|none"),
      "'offset': u_s = u_m(x_p) + W_m(x_p) (x_s - x_p), with W_m the "
      "skew part of the master displacement gradient, so that all "
      "six rigid motions stay exact across gaps and overlaps, "
      "nodes stay where they are. 'adjust': move every tied slave "
      "node onto its projection on the master surface (the slave "
      "body's geometry changes near the joint), then tie with "
      "u_s = u_m(x_p). 'none': the plain node-to-face tie "
      "u_s = u_m(x_p) with the nodes where they are (rigid "
      "rotations are not exact across gaps).");
    prm.declare_entry(
      "Tie method",
      "mortar",
      Patterns::Selection("node-to-face|mortar"),
      "'node-to-face': every slave node follows the master surface "
      "at its projection, u_s = sum_j N_j(xi) u_j (Kukushkin et al. "
      "2019, eq. 8); fails the patch test across non-matching "
      "meshes and caps the convergence rate across a joint near "
      "h^0.5. 'mortar': dual (biorthogonal) mortar, u_s,i = "
      "(1/D_i) sum_j M_ij u_j with D_i the integral of the slave "
      "shape function and M_ij the integral of the dual basis "
      "function times the master shape function over the slave "
      "surface (segment-based integration: master faces clipped "
      "against each slave face); passes the patch test and keeps "
      "the rate of every order (the default). Both are eliminated "
      "through the same constraints, with the same detection, "
      "slave choice and 'Rigid-body correction'.");
    prm.declare_entry(
      "Pair tie methods",
      "",
      Patterns::Anything(),
      "The tie method of particular body pairs, overriding 'Tie "
      "method' for them: 'a:b: mortar; c:d: node-to-face' (either "
      "order of the two bodies).");
    prm.declare_entry(
      "Mortar integration",
      "segments",
      Patterns::Selection("segments|element-based"),
      "Mortar ties: 'segments' clips the master faces against each "
      "slave face and integrates every overlap (exact for flat "
      "interfaces: the patch test holds to round-off). "
      "'element-based' projects the Gauss points of the whole slave "
      "face onto the master faces, without clipping: cheaper, but "
      "the master's edges inside a slave face are not resolved, so "
      "the patch test is only approximate (measured in the README).");
    prm.declare_entry(
      "Mortar edge subdivisions",
      "0",
      Patterns::Integer(0, 256),
      "Mortar ties: straight pieces per master face edge when "
      "master faces are clipped against a slave face. Where both "
      "faces are parallelograms the integration is exact with one "
      "piece; otherwise (distorted or curved faces) a master edge "
      "is a curve in the slave face's coordinates and the "
      "integration error falls about like n^-4 (distorted patch "
      "test: 3e-9 at n = 4, 2e-11 at 16, 1e-12 at 32). 0: "
      "automatic (1 for parallelograms, 16 otherwise).");
    prm.declare_entry(
      "Mortar integration error estimate",
      "true",
      Patterns::Bool(),
      "Mortar ties on curved or distorted faces: integrate every "
      "such slave face a second time with half the pieces per "
      "master edge and report the change of the tie coefficients "
      "(the integration error estimate; it costs about half the "
      "integration of those faces again).");
    prm.declare_entry(
      "Mortar integration tolerance",
      "1e-5",
      Patterns::Double(0),
      "Mortar ties on curved or distorted faces: every such slave "
      "face is integrated a second time with half the pieces per "
      "master edge, and the largest change of a tie coefficient "
      "over 15 (the error falls like n^-4) is reported as the "
      "integration error; above this value the run warns. "
      "Measured on the distorted patch test (the error of its "
      "linear field in energy): estimate 1.3e-4 at 4 pieces "
      "(7.6e-7), 1.9e-5 at 8 (1.3e-7), 2.7e-6 at 16 (< 1e-8).");
    prm.leave_subsection();
  }

  namespace
  {
    std::vector<std::pair<std::string, std::string>>
    parse_pairs(const std::string &text, const std::string &entry)
    {
      std::vector<std::pair<std::string, std::string>> result;
      for (const auto &item : Utilities::split_string_list(text, ','))
        {
          const auto ab = Utilities::split_string_list(item, ':');
          MESHTIE_REQUIRE(
            ab.size() == 2 && !ab[0].empty() && !ab[1].empty() &&
              ab[0] != ab[1],
            "Subsection Contact, entry '" + entry + "': '" + item +
              "' is not a pair of two different body names 'a:b'.");
          result.emplace_back(ab[0], ab[1]);
        }
      return result;
    }
  } // namespace

  void
  ContactParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Contact");
    automatic       = prm.get_bool("Automatic detection");
    pairs           = parse_pairs(prm.get("Tie pairs"), "Tie pairs");
    excluded        = parse_pairs(prm.get("Excluded pairs"), "Excluded pairs");
    slave_as_listed = prm.get("Slave side") == "first listed";
    coarser_slave_limit = prm.get_double("Coarser slave limit");
    surfaces.clear();
    surface_names.clear();
    for (const auto &item :
         Utilities::split_string_list(prm.get("Contact surfaces"), ';'))
      {
        const auto parts = Utilities::split_string_list(item, ':');
        MESHTIE_REQUIRE(parts.size() == 2 && !parts[0].empty() &&
                          !parts[1].empty(),
                        "Subsection Contact, entry 'Contact surfaces': '" +
                          item + "' is not of the form 'body: id, id'.");
        for (const auto &token : Utilities::split_string_list(parts[1]))
          {
            if (token.empty() ||
                token.find_first_not_of("0123456789") != std::string::npos)
              {
                // a boundary name, resolved against the body's mesh later
                surface_names[parts[0]].push_back(token);
                continue;
              }
            const int id = Utilities::string_to_int(token);
            MESHTIE_REQUIRE(
              id >= 0 && id < 255,
              "Subsection Contact, entry 'Contact surfaces': boundary "
              "id " +
                std::to_string(id) + " is outside 0..254.");
            surfaces[parts[0]].push_back(static_cast<types::boundary_id>(id));
          }
      }
    absolute_tolerances = prm.get("Tolerance type") == "absolute";
    gap_tolerance       = prm.get_double("Gap tolerance");
    search_distance     = prm.get_double("Search distance");
    inside_tolerance    = prm.get_double("Inside tolerance");
    normal_angle        = prm.get_double("Normal angle");
    rigid_correction    = prm.get("Rigid-body correction") == "offset";
    adjust_slave_nodes  = prm.get("Rigid-body correction") == "adjust";
    method =
      prm.get("Tie method") == "mortar" ? Method::mortar : Method::node_to_face;
    mortar_edge_subdivisions = prm.get_integer("Mortar edge subdivisions");
    mortar_element_based     = prm.get("Mortar integration") == "element-based";
    mortar_integration_tolerance =
      prm.get_double("Mortar integration tolerance");
    mortar_error_estimate = prm.get_bool("Mortar integration error estimate");
    pair_methods.clear();
    for (const auto &item :
         Utilities::split_string_list(prm.get("Pair tie methods"), ';'))
      {
        const auto parts = Utilities::split_string_list(item, ':');
        MESHTIE_REQUIRE(
          parts.size() == 3 && !parts[0].empty() && !parts[1].empty() &&
            parts[0] != parts[1] &&
            (parts[2] == "mortar" || parts[2] == "node-to-face"),
          "Subsection Contact, entry 'Pair tie methods': '" + item +
            "' is not of the form 'a:b: mortar' or 'a:b: node-to-face' (two "
            "different body names and a method).");
        const auto key = std::minmax(parts[0], parts[1]);
        MESHTIE_REQUIRE(
          pair_methods.count(key) == 0,
          "Subsection Contact, entry 'Pair tie methods': the pair '" +
            parts[0] + ":" + parts[1] + "' is listed twice.");
        pair_methods[key] =
          parts[2] == "mortar" ? Method::mortar : Method::node_to_face;
      }
    bool any_mortar = method == Method::mortar;
    for (const auto &pm : pair_methods)
      any_mortar = any_mortar || pm.second == Method::mortar;
    MESHTIE_REQUIRE(
      !(any_mortar && adjust_slave_nodes),
      "Subsection Contact: 'Rigid-body correction = adjust' moves the slave "
      "nodes after the ties are built, which 'Tie method = mortar' (the "
      "default) does not support (its integrals follow the slave geometry). "
      "Use 'offset', which keeps all rigid motions exact across gaps, or "
      "'none'; or set 'Tie method = node-to-face' to move the nodes.");
    prm.leave_subsection();
  }

  ContactParameters::Method
  ContactParameters::method_of(const std::string &a, const std::string &b) const
  {
    const auto it = pair_methods.find(std::minmax(a, b));
    return it != pair_methods.end() ? it->second : method;
  }
} // namespace meshtie
