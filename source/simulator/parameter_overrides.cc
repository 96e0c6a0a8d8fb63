#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/simulator/parameter_overrides.h>

#include <algorithm>
#include <sstream>

namespace meshtie
{
  std::vector<ParameterOverride>
  parse_overrides(const std::vector<std::string> &raw)
  {
    std::vector<ParameterOverride> result;
    for (const auto &r : raw)
      {
        const std::string example =
          " Give it as --set \"Subsection/Entry=value\" (for example --set \"Body beam/Polynomial "
          "degree=4\", or --set \"Analysis=modal\" at the top level).";
        const auto eq = r.find('=');
        MESHTIE_REQUIRE(eq != std::string::npos,
                        "--set '" + r +
                          "': no '=' between the entry and its value." +
                          example);
        ParameterOverride o;
        o.value          = Utilities::trim(r.substr(eq + 1));
        const auto parts = Utilities::split_string_list(r.substr(0, eq), '/');
        MESHTIE_REQUIRE(
          !parts.empty() &&
            std::none_of(parts.begin(),
                         parts.end(),
                         [](const std::string &x) { return x.empty(); }),
          "--set '" + r +
            "': the entry's name or one of its subsections is empty." +
            example);
        o.path.assign(parts.begin(), parts.end() - 1);
        o.entry = parts.back();
        for (const auto &p : o.path)
          o.text += p + "/";
        o.text += o.entry + " = " + o.value;
        for (const auto &before : result)
          MESHTIE_REQUIRE(
            before.path != o.path || before.entry != o.entry,
            "--set gives '" + before.text + "' and '" + o.text +
              "'; only the last would count. Give each entry once.");
        result.push_back(o);
      }
    return result;
  }

  void
  apply_overrides(ParameterHandler                     &prm,
                  const std::vector<ParameterOverride> &overrides,
                  const bool                            complete)
  {
    for (const auto &o : overrides)
      {
        if (!prm.subsection_path_exists(o.path))
          {
            if (!complete)
              continue;
            std::string known, at;
            for (unsigned int i = 0; i < o.path.size(); ++i)
              {
                const std::vector<std::string> head(o.path.begin(),
                                                    o.path.begin() + i + 1);
                if (!prm.subsection_path_exists(head))
                  {
                    at = o.path[i];
                    break;
                  }
              }
            throw InputError(
              "--set '" + o.text + "': there is no subsection '" + at +
              "' (a body, material or boundary condition's subsection needs its "
              "name in 'Bodies', 'Materials' or 'Boundary conditions'). "
              "'meshtie --print-parameters FILE.prm' lists every subsection and entry.");
          }
        for (const auto &p : o.path)
          prm.enter_subsection(p);
        std::string problem;
        bool        undeclared = false;
        try
          {
            prm.set(o.entry, o.value);
          }
        catch (const ParameterHandler::ExcEntryUndeclared &)
          {
            undeclared = true;
          }
        catch (const ExceptionBase &e)
          {
            std::ostringstream m;
            e.print_info(m);
            problem = Utilities::trim(m.str());
          }
        for (unsigned int i = 0; i < o.path.size(); ++i)
          prm.leave_subsection();
        if (undeclared && complete)
          throw InputError(
            "--set '" + o.text + "': " +
            (o.path.empty() ? std::string("the top level") :
                              "subsection '" + o.path.back() + "'") +
            " has no entry '" + o.entry +
            "'. 'meshtie --print-parameters FILE.prm' lists every entry.");
        // (a pre-scan declares its entries without a pattern: the full set
        // checks the value)
        if (!problem.empty() && complete)
          throw InputError("--set '" + o.text +
                           "': the value does not fit the entry. " + problem);
      }
  }
} // namespace meshtie
