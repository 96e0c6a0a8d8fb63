/**
 * A small JSON document model used for the machine-readable run summary
 * (`summary.json` in the output directory). Objects keep insertion order so
 * that the file reads in the order of the run's phases. The document is
 * written by nlohmann::json (json.cc only: this header stays light for the
 * many files that fill a summary).
 */
#ifndef meshtie_base_json_h
#define meshtie_base_json_h

#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace meshtie
{
  /**
   * A JSON value: null, boolean, number, string, array or object.
   */
  class Json
  {
  public:
    enum class Kind
    {
      null,
      boolean,
      number,
      string,
      array,
      object
    };

    Json() = default;
    Json(bool b);
    Json(double x);
    Json(int x);
    Json(unsigned int x);
    Json(unsigned long x);
    Json(unsigned long long x);
    Json(long long x);
    Json(const char *s);
    Json(const std::string &s);

    /** An empty array. */
    static Json
    array();
    /** An empty object. */
    static Json
    object();

    /** Object access; converts a null value into an object. */
    Json &
    operator[](const std::string &key);
    /** Array element access. */
    Json &
    operator[](const unsigned int i)
    {
      return items.at(i);
    }
    Json &
    operator[](const int i)
    {
      return items.at(i);
    }
    /** Append to an array; converts a null value into an array. */
    void
    push_back(const Json &value);

    /** Write with two-space indentation. */
    void
    write(std::ostream &out, const unsigned int indent = 0) const;

  private:
    friend struct JsonAccess;

    Kind                                      kind = Kind::null;
    bool                                      b    = false;
    double                                    x    = 0;
    std::string                               s;
    std::vector<Json>                         items;
    std::vector<std::pair<std::string, Json>> members;
  };
} // namespace meshtie

#endif
