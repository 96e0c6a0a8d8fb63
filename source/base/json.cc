#include <meshtie/base/json.h>

#include <nlohmann/json.hpp>

#include <cmath>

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
      const auto byte = [&](const std::size_t k) {
        return static_cast<unsigned char>(s[k]);
      };
      const unsigned int b0 = byte(i);
      const unsigned int n  = b0 < 0x80         ? 1 :
                              (b0 >> 5) == 0x6  ? 2 :
                              (b0 >> 4) == 0xe  ? 3 :
                              (b0 >> 3) == 0x1e ? 4 :
                                                  0;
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

    /**
     * @p s as valid UTF-8: a byte that is not part of a UTF-8 sequence is
     * read as Latin-1 (a name from a Latin-1 file keeps its letters), so
     * that the file stays valid JSON.
     */
    std::string
    valid_utf8(const std::string &s)
    {
      std::string out;
      out.reserve(s.size());
      for (std::size_t i = 0; i < s.size();)
        if (const unsigned int n = utf8_length(s, i); n > 0)
          {
            out.append(s, i, n);
            i += n;
          }
        else
          {
            const unsigned char c = static_cast<unsigned char>(s[i++]);
            out += static_cast<char>(0xc0 | (c >> 6));
            out += static_cast<char>(0x80 | (c & 0x3f));
          }
      return out;
    }
  } // namespace

  /** The document as nlohmann::json's ordered value, which writes it. */
  struct JsonAccess
  {
    static nlohmann::ordered_json
    value(const Json &j)
    {
      switch (j.kind)
        {
          case Json::Kind::null:
            return nullptr;
          case Json::Kind::boolean:
            return j.b;
          case Json::Kind::number:
            // JSON has no NaN or infinity: null, as nlohmann::json writes them;
            // whole numbers as integers (counts read as counts)
            if (!std::isfinite(j.x))
              return nullptr;
            if (j.x == std::floor(j.x) && std::abs(j.x) < 1e15)
              return static_cast<long long>(j.x);
            return j.x;
          case Json::Kind::string:
            return valid_utf8(j.s);
          case Json::Kind::array:
            {
              nlohmann::ordered_json a = nlohmann::ordered_json::array();
              for (const auto &item : j.items)
                a.push_back(value(item));
              return a;
            }
          case Json::Kind::object:
            {
              nlohmann::ordered_json o = nlohmann::ordered_json::object();
              for (const auto &m : j.members)
                o[valid_utf8(m.first)] = value(m.second);
              return o;
            }
        }
      return nullptr;
    }
  };

  void
  Json::write(std::ostream &out, const unsigned int indent) const
  {
    // two spaces a level; a value nested at @p indent continues its line
    std::string text = JsonAccess::value(*this).dump(2);
    if (indent > 0)
      {
        const std::string pad(indent, ' ');
        for (std::size_t k = text.find('\n'); k != std::string::npos;
             k             = text.find('\n', k + 1))
          text.insert(k + 1, pad);
      }
    out << text;
  }
} // namespace meshtie
