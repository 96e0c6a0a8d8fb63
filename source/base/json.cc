#include <meshtie/base/json.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace meshtie
{
  Json::Json(bool b_)
    : kind(Kind::boolean)
    , b(b_)
  {}
  Json::Json(double x_)
    : kind(Kind::number)
    , x(x_)
  {}
  Json::Json(int x_)
    : Json(static_cast<double>(x_))
  {}
  Json::Json(unsigned int x_)
    : Json(static_cast<double>(x_))
  {}
  Json::Json(unsigned long x_)
    : Json(static_cast<double>(x_))
  {}
  Json::Json(unsigned long long x_)
    : Json(static_cast<double>(x_))
  {}
  Json::Json(long long x_)
    : Json(static_cast<double>(x_))
  {}
  Json::Json(const char *s_)
    : kind(Kind::string)
    , s(s_)
  {}
  Json::Json(const std::string &s_)
    : kind(Kind::string)
    , s(s_)
  {}

  Json
  Json::array()
  {
    Json j;
    j.kind = Kind::array;
    return j;
  }

  Json
  Json::object()
  {
    Json j;
    j.kind = Kind::object;
    return j;
  }

  Json &
  Json::operator[](const std::string &key)
  {
    if (kind == Kind::null)
      kind = Kind::object;
    for (auto &m : members)
      if (m.first == key)
        return m.second;
    members.emplace_back(key, Json());
    return members.back().second;
  }

  void
  Json::push_back(const Json &value)
  {
    if (kind == Kind::null)
      kind = Kind::array;
    items.push_back(value);
  }

  namespace
  {
    /**
     * The length of the valid UTF-8 sequence at @p i of @p s (1 to 4), or
     * 0 if the bytes there are not one (a Latin-1 name, a cut sequence, an
     * overlong form, a surrogate).
     */
    unsigned int
    utf8_length(const std::string &s, const std::size_t i)
    {
      const auto         byte = [&](const std::size_t k) { return static_cast<unsigned char>(s[k]); };
      const unsigned int b0   = byte(i);
      const unsigned int n    = b0 < 0x80 ? 1 : (b0 >> 5) == 0x6 ? 2 : (b0 >> 4) == 0xe ? 3 : (b0 >> 3) == 0x1e ? 4 : 0;
      if (n <= 1 || i + n > s.size())
        return n == 1 ? 1 : 0;
      unsigned long cp = b0 & (0xff >> (n + 1));
      for (unsigned int k = 1; k < n; ++k)
        {
          if ((byte(i + k) >> 6) != 0x2)
            return 0;
          cp = (cp << 6) | (byte(i + k) & 0x3f);
        }
      const unsigned long smallest[5] = {0, 0, 0x80, 0x800, 0x10000};
      if (cp < smallest[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
        return 0;
      return n;
    }

    void
    write_string(std::ostream &out, const std::string &s)
    {
      out << '"';
      for (std::size_t i = 0; i < s.size();)
        {
          const char c = s[i];
          switch (c)
            {
              case '"':
                out << "\\\"";
                break;
              case '\\':
                out << "\\\\";
                break;
              case '\n':
                out << "\\n";
                break;
              case '\t':
                out << "\\t";
                break;
              default:
                if (static_cast<unsigned char>(c) < 0x20)
                  out << "\\u" << std::hex << std::setw(4) << std::setfill('0')
                      << static_cast<int>(c) << std::dec;
                else if (const unsigned int n = utf8_length(s, i); n > 1)
                  {
                    out << s.substr(i, n);
                    i += n;
                    continue;
                  }
                else if (n == 0)
                  // not UTF-8: the byte read as Latin-1, so that the file
                  // stays valid JSON (and valid UTF-8)
                  out << "\\u" << std::hex << std::setw(4) << std::setfill('0')
                      << static_cast<int>(static_cast<unsigned char>(c)) << std::dec;
                else
                  out << c;
            }
          ++i;
        }
      out << '"';
    }
  } // namespace

  void
  Json::write(std::ostream &out, const unsigned int indent) const
  {
    const std::string pad(indent, ' '), pad2(indent + 2, ' ');
    switch (kind)
      {
        case Kind::null:
          out << "null";
          break;
        case Kind::boolean:
          out << (b ? "true" : "false");
          break;
        case Kind::number:
          if (!std::isfinite(x))
            out << "null";
          else if (x == std::floor(x) && std::abs(x) < 1e15)
            out << static_cast<long long>(x);
          else
            {
              std::ostringstream o;
              o << std::setprecision(std::numeric_limits<double>::max_digits10)
                << x;
              out << o.str();
            }
          break;
        case Kind::string:
          write_string(out, s);
          break;
        case Kind::array:
          if (items.empty())
            {
              out << "[]";
              break;
            }
          out << "[\n";
          for (unsigned int i = 0; i < items.size(); ++i)
            {
              out << pad2;
              items[i].write(out, indent + 2);
              out << (i + 1 < items.size() ? ",\n" : "\n");
            }
          out << pad << ']';
          break;
        case Kind::object:
          if (members.empty())
            {
              out << "{}";
              break;
            }
          out << "{\n";
          for (unsigned int i = 0; i < members.size(); ++i)
            {
              out << pad2;
              write_string(out, members[i].first);
              out << ": ";
              members[i].second.write(out, indent + 2);
              out << (i + 1 < members.size() ? ",\n" : "\n");
            }
          out << pad << '}';
          break;
      }
  }
} // namespace meshtie
