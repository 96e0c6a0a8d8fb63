#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/simulator/parameter_file.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace meshtie
{
  using namespace dealii;

  /**
   * A relative input path (a mesh file, an include) as the working directory
   * has it, else beside the parameter file @p input_file (a job folder holding
   * its deck and meshes runs from anywhere); unchanged if neither exists
   * (the check that follows names it).
   */
  std::string
  resolve_input_path(const std::string &path, const std::string &input_file)
  {
    namespace fs = std::filesystem;
    if (path.empty() || fs::path(path).is_absolute() ||
        std::ifstream(path).good())
      return path;
    const fs::path beside = fs::path(input_file).parent_path() / path;
    if (std::ifstream(beside).good())
      return beside.string();
    return path;
  }

  namespace
  {
    /**
     * What ParameterHandler lets pass silently: an entry set twice in the same
     * subsection (the last one wins), a subsection opened twice at the same
     * place, an include that includes itself, a byte-order mark. Follows
     * 'include' lines (resolve_input_path(): the working directory, then the
     * including file's folder).
     */
    void
    check_file_structure(const std::string                  &filename,
                         std::vector<std::string>           &stack,
                         std::vector<std::string>           &path,
                         std::map<std::string, std::string> &entries,
                         std::map<std::string, std::string> &subsections,
                         const std::string                  *text = nullptr)
    {
      std::ifstream      file;
      std::istringstream given;
      if (text != nullptr)
        given.str(*text);
      else
        file.open(filename);
      std::istream &in =
        text != nullptr ? static_cast<std::istream &>(given) : file;
      MESHTIE_REQUIRE(in.good(),
                      "cannot open the parameter file '" + filename +
                        "'. Check its path and permissions.");
      stack.push_back(filename);
      std::string  line, logical;
      unsigned int number = 0, start = 0;
      while (std::getline(in, line))
        {
          ++number;
          if (number == 1 && line.size() >= 3 &&
              line.compare(0, 3, "\xEF\xBB\xBF") == 0)
            throw InputError(
              "'" + filename +
              "' starts with a UTF-8 byte-order mark, which the parameter "
              "reader does not accept. Save the file as UTF-8 without BOM.");
          if (logical.empty())
            start = number;
          // comments end a line; a trailing backslash continues it
          const auto hash = line.find('#');
          if (hash != std::string::npos)
            line.erase(hash);
          std::string t = Utilities::trim(line);
          if (!t.empty() && t.back() == '\\')
            {
              logical += t.substr(0, t.size() - 1) + " ";
              continue;
            }
          t       = Utilities::trim(logical + t);
          logical = "";
          if (t.empty())
            continue;
          const std::string where =
            "'" + filename + "' line " + std::to_string(start);
          std::string joined;
          for (const auto &p : path)
            joined += "/" + p;
          auto word_is = [&t](const std::string &w) {
            return t.compare(0, w.size(), w) == 0 &&
                   (t.size() == w.size() ||
                    std::isspace(static_cast<unsigned char>(t[w.size()])));
          };
          if (word_is("subsection"))
            {
              const std::string name = Utilities::trim(t.substr(10));
              const std::string key  = joined + "/" + name;
              const auto        seen = subsections.find(key);
              if (seen != subsections.end())
                throw InputError(
                  where + ": subsection '" + name +
                  "' is opened a second time "
                  "at the same place (first at " +
                  seen->second +
                  "); give each subsection once, with all its entries.");
              subsections[key] = where;
              path.push_back(name);
            }
          else if (t == "end")
            {
              if (!path.empty())
                path.pop_back();
            }
          else if (word_is("set"))
            {
              const auto        eq   = t.find('=');
              const std::string name = Utilities::trim(
                t.substr(3,
                         eq == std::string::npos ? std::string::npos : eq - 3));
              std::string norm;
              for (const char c : name)
                if (!std::isspace(static_cast<unsigned char>(c)) ||
                    (!norm.empty() && norm.back() != ' '))
                  norm += std::isspace(static_cast<unsigned char>(c)) ? ' ' : c;
              const std::string key  = joined + "/" + norm;
              const auto        seen = entries.find(key);
              if (seen != entries.end())
                throw InputError(
                  where + ": entry '" + norm + "'" +
                  (joined.empty() ?
                     std::string(" (top level)") :
                     " of subsection '" + joined.substr(1) + "'") +
                  " is set a second time (first at " + seen->second +
                  "); only the last would count. Remove one of them.");
              entries[key] = where;
            }
          else if (word_is("include"))
            {
              const std::string target =
                resolve_input_path(Utilities::trim(t.substr(7)), filename);
              for (const auto &f : stack)
                if (f == target)
                  {
                    std::string chain;
                    for (const auto &g : stack)
                      chain += g + " -> ";
                    throw InputError(where + ": 'include " + target +
                                     "' closes a cycle of includes (" + chain +
                                     target +
                                     "). Remove the include that leads back.");
                  }
              MESHTIE_REQUIRE(stack.size() < 32,
                              where + ": includes nested more than 32 deep.");
              check_file_structure(target, stack, path, entries, subsections);
            }
        }
      stack.pop_back();
    }
  } // namespace

  void
  check_file_structure(const std::string &filename, const std::string &text)
  {
    std::vector<std::string>           stack, path;
    std::map<std::string, std::string> entries, subsections;
    check_file_structure(filename, stack, path, entries, subsections, &text);
  }

  /**
   * @p text (of the file @p filename) with every 'include' line replaced by
   * the included file's text, recursively, each path resolved as
   * check_file_structure() resolves it (resolve_input_path(): the working
   * directory, then the including file's folder: deal.II's reader looks in
   * the working directory only); @p origin gets every line's file and line,
   * so that the reader's "Line <n>" can be told as the user's file and line.
   * (check_file_structure() has refused cycles and missing files before.)
   */
  std::string
  expand_includes(const std::string       &text,
                  const std::string       &filename,
                  std::vector<LineOrigin> &origin,
                  const unsigned int       depth)
  {
    MESHTIE_REQUIRE(depth < 32,
                    "'" + filename + "': includes nested more than 32 deep.");
    std::istringstream in(text);
    std::string        line, result;
    unsigned int       number = 0;
    while (std::getline(in, line))
      {
        ++number;
        std::string t    = line;
        const auto  hash = t.find('#');
        if (hash != std::string::npos)
          t.erase(hash);
        t = Utilities::trim(t);
        if ((t.compare(0, 7, "include") == 0 ||
             t.compare(0, 7, "INCLUDE") == 0) &&
            t.size() > 7 && std::isspace(static_cast<unsigned char>(t[7])))
          {
            const std::string target =
              resolve_input_path(Utilities::trim(t.substr(7)), filename);
            std::ifstream file(target, std::ios::binary);
            MESHTIE_REQUIRE(file.good(),
                            "'" + filename + "' line " +
                              std::to_string(number) +
                              ": cannot open the "
                              "included file '" +
                              target + "'.");
            std::ostringstream included;
            included << file.rdbuf();
            result +=
              expand_includes(included.str(), target, origin, depth + 1);
            continue;
          }
        result += line + '\n';
        origin.push_back({filename, number});
      }
    return result;
  }

  /** deal.II's "Line <n> of file <name>" of the expanded text told as the
   * user's file and line. */
  std::string
  with_origin(std::string                    message,
              const std::string             &name,
              const std::vector<LineOrigin> &origin)
  {
    const std::string head = "Line <";
    const std::size_t at   = message.find(head);
    if (at == std::string::npos)
      return message;
    const std::size_t close = message.find('>', at);
    const std::string tail  = "> of file <" + name + ">";
    if (close == std::string::npos ||
        message.compare(close, tail.size(), tail) != 0)
      return message;
    unsigned int n = 0;
    try
      {
        n = std::stoul(
          message.substr(at + head.size(), close - at - head.size()));
      }
    catch (const std::exception &)
      {
        return message;
      }
    if (n == 0 || n > origin.size() ||
        (origin[n - 1].file == name && origin[n - 1].line == n))
      return message;
    return message.substr(0, at) + "Line <" +
           std::to_string(origin[n - 1].line) + "> of file <" +
           origin[n - 1].file + ">" + message.substr(close + tail.size());
  }
} // namespace meshtie
