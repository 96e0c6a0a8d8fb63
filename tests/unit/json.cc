// The JSON document of summary.json (base/json.h, written by nlohmann::json):
// insertion order, escapes, integers and doubles (shortest round trip),
// non-finite numbers as null, nesting, bytes that are not UTF-8 (a Latin-1
// body name) read as Latin-1 and written as UTF-8.

#include <meshtie/base/json.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "check.h"

using namespace meshtie;

int
main()
{
  Json doc;
  doc["name"]     = "a \"quoted\" back\\slash\nnew line\ttab \x01 end";
  doc["utf8"]     = "\xce\xbc m, \xc2\xb0";
  doc["latin1"]   = "\xe9t\xe9 \xce"; // not UTF-8: read as Latin-1
  doc["integer"]  = 42;
  doc["big"]      = 123456789012345ull;
  doc["negative"] = -3.;
  doc["tenth"]    = 0.1;
  doc["tiny"]     = 1e-300;
  doc["nan"]      = std::numeric_limits<double>::quiet_NaN();
  doc["inf"]      = std::numeric_limits<double>::infinity();
  doc["flag"]     = true;
  doc["empty"]    = Json::array();
  doc["nothing"]  = Json::object();
  Json list       = Json::array();
  list.push_back(1);
  list.push_back("two");
  Json inner;
  inner["x"] = 0.5;
  list.push_back(inner);
  doc["list"] = list;
  doc["name"] = "replaced"; // an existing key keeps its place

  std::ostringstream out;
  doc.write(out);
  std::cout << out.str() << '\n';

  const std::string expected = "{\n"
                               "  \"name\": \"replaced\",\n"
                               "  \"utf8\": \"\xce\xbc m, \xc2\xb0\",\n"
                               "  \"latin1\": \"\xc3\xa9t\xc3\xa9 \xc3\x8e\",\n"
                               "  \"integer\": 42,\n"
                               "  \"big\": 123456789012345,\n"
                               "  \"negative\": -3,\n"
                               "  \"tenth\": 0.1,\n"
                               "  \"tiny\": 1e-300,\n"
                               "  \"nan\": null,\n"
                               "  \"inf\": null,\n"
                               "  \"flag\": true,\n"
                               "  \"empty\": [],\n"
                               "  \"nothing\": {},\n"
                               "  \"list\": [\n"
                               "    1,\n"
                               "    \"two\",\n"
                               "    {\n"
                               "      \"x\": 0.5\n"
                               "    }\n"
                               "  ]\n"
                               "}";
  unit::check(out.str() == expected, "the document is written as expected");

  Json escapes;
  escapes["s"] = "a \"q\" b\\c\nd\te \x01 f";
  std::ostringstream e;
  escapes.write(e);
  unit::check(
    e.str() == "{\n  \"s\": \"a \\\"q\\\" b\\\\c\\nd\\te \\u0001 f\"\n}",
    "quotes, backslashes, new lines, tabs and control characters are escaped");

  // doubles are written with the fewest digits that read back exactly
  const double       x = 2. / 3.;
  Json               v(x);
  std::ostringstream o;
  v.write(o);
  unit::check(std::stod(o.str()) == x,
              "2/3 reads back exactly from " + o.str());
  return unit::finish();
}
