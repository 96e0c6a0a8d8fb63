// The cards of a CalculiX/Abaqus deck and the helpers that read their values
// (numbers, ids, element faces, shortest number text).
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "abaqus_deck_model.h"

namespace meshtie
{
  namespace abaqus
  {
    std::string
    upper(std::string s)
    {
      for (auto &c : s)
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      return s;
    }

    std::string
    trim(const std::string &s)
    {
      const auto b = s.find_first_not_of(" \t\r\n");
      if (b == std::string::npos)
        return "";
      const auto e = s.find_last_not_of(" \t\r\n");
      return s.substr(b, e - b + 1);
    }

    std::string
    normalized(const std::string &s)
    {
      std::string out;
      bool        blank = false;
      for (const char c : trim(s))
        if (c == ' ' || c == '\t')
          blank = true;
        else
          {
            if (blank && !out.empty())
              out += ' ';
            blank = false;
            out +=
              static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
          }
      return out;
    }

    std::vector<std::string>
    split_commas(const std::string &line)
    {
      std::vector<std::string> fields;
      std::string              f;
      std::istringstream       in(line);
      while (std::getline(in, f, ','))
        fields.push_back(trim(f));
      if (!line.empty() && line.back() == ',')
        fields.push_back("");
      while (!fields.empty() && fields.back().empty())
        fields.pop_back();
      return fields;
    }

    void
    read_cards(const std::string        &file,
               std::vector<Card>        &cards,
               std::vector<std::string> &stack)
    {
      MESHTIE_REQUIRE(
        stack.size() < 20,
        "the *INCLUDE files of the deck nest more than 20 deep (from '" +
          stack.front() + "'); is a file including itself?");
      for (const auto &s : stack)
        MESHTIE_REQUIRE(std::filesystem::weakly_canonical(s) !=
                          std::filesystem::weakly_canonical(file),
                        "the deck file '" + file +
                          "' includes itself (through *INCLUDE); "
                          "remove the cycle.");
      std::ifstream in(file, std::ios::binary);
      MESHTIE_REQUIRE(
        in.good(),
        stack.empty() ?
          "cannot open the deck '" + file +
            "'. Check its path and permissions." :
          "cannot open the file '" + file + "' of an *INCLUDE in '" +
            stack.back() +
            "'. Check INPUT= (a relative path starts at the including file's folder).");
      stack.push_back(file);
      std::vector<std::string> lines;
      for (std::string l; std::getline(in, l);)
        {
          if (!l.empty() && l.back() == '\r')
            l.pop_back();
          lines.push_back(l);
        }
      for (unsigned int i = 0; i < lines.size(); ++i)
        {
          const std::string raw = lines[i];
          const Where       where{file, i + 1};
          MESHTIE_REQUIRE(
            raw.find('\0') == std::string::npos &&
              std::all_of(raw.begin(),
                          raw.end(),
                          [](const char c) {
                            return c == '\t' ||
                                   static_cast<unsigned char>(c) >= 32;
                          }),
            where.text() +
              ": the line holds control characters or binary data; "
              "a deck is a text file.");
          std::string line = trim(raw);
          if (line.empty() || line.rfind("**", 0) == 0)
            continue;
          if (line[0] == '*')
            {
              // a keyword line ending in a comma continues on the next line
              while (!line.empty() && line.back() == ',' &&
                     i + 1 < lines.size() && !trim(lines[i + 1]).empty() &&
                     trim(lines[i + 1])[0] != '*')
                line += trim(lines[++i]);
              std::vector<std::string> f = split_commas(line.substr(1));
              MESHTIE_REQUIRE(!f.empty() && !f[0].empty(),
                              where.text() + ": '" + raw +
                                "' is a '*' without a keyword.");
              Card c;
              c.keyword = normalized(f[0]);
              c.where   = where;
              for (unsigned int k = 1; k < f.size(); ++k)
                {
                  if (f[k].empty())
                    continue;
                  const auto eq = f[k].find('=');
                  if (eq == std::string::npos)
                    c.params.emplace_back(normalized(f[k]), "");
                  else
                    c.params.emplace_back(normalized(f[k].substr(0, eq)),
                                          trim(f[k].substr(eq + 1)));
                }
              if (c.keyword == "INCLUDE")
                {
                  c.allow({"INPUT"});
                  std::string name = c.required("INPUT");
                  if (name.size() >= 2 &&
                      (name.front() == '"' || name.front() == '\'') &&
                      name.back() == name.front())
                    name = name.substr(1, name.size() - 2);
                  std::filesystem::path p(name);
                  if (p.is_relative())
                    p = std::filesystem::path(file).parent_path() / p;
                  read_cards(p.string(), cards, stack);
                  continue;
                }
              cards.push_back(c);
            }
          else
            {
              MESHTIE_REQUIRE(
                !cards.empty(),
                where.text() + ": the data line '" + raw +
                  "' comes before the first keyword; a deck starts with a "
                  "keyword line (*HEADING, *NODE, ...).");
              Where w     = where;
              w.comma_end = line.back() == ',';
              cards.back().data.emplace_back(split_commas(line), w);
            }
        }
      stack.pop_back();
    }

    double
    number(const std::string &s, const Where &w, const std::string &what)
    {
      std::string t = s;
      for (auto &c : t)
        if (c == 'd' || c == 'D')
          c = 'e'; // Fortran exponents: 1.5D3
      errno             = 0;
      char        *end  = nullptr;
      const double v    = std::strtod(t.c_str(), &end);
      const bool   good = !t.empty() && end == t.c_str() + t.size() &&
                        errno == 0 && std::isfinite(v);
      MESHTIE_REQUIRE(good,
                      w.text() + ": '" + s + "' is not a finite number (" +
                        what + ").");
      return v;
    }

    bool
    is_integer(const std::string &s)
    {
      return !s.empty() && std::all_of(s.begin(), s.end(), [](const char c) {
        return std::isdigit(static_cast<unsigned char>(c)) != 0;
      });
    }

    long
    id(const std::string &s, const Where &w, const std::string &what)
    {
      MESHTIE_REQUIRE(is_integer(s) && s.size() <= 12 && std::stol(s) > 0,
                      w.text() + ": '" + s + "' is not a positive integer (" +
                        what + ").");
      return std::stol(s);
    }

    std::vector<long>
    face_nodes(const Element &e, const unsigned int f)
    {
      std::vector<long> n;
      for (const int c : abaqus_faces[f])
        n.push_back(e.nodes[c]);
      if (e.n_nodes >= 20)
        for (unsigned int k = 0; k < 12; ++k)
          {
            const int *c  = abaqus_faces[f];
            const auto in = [&](const int v) {
              return std::find(c, c + 4, v) != c + 4;
            };
            if (in(abaqus_edges[k][0]) && in(abaqus_edges[k][1]))
              n.push_back(e.nodes[8 + k]);
          }
      if (e.n_nodes == 27)
        n.push_back(e.face_centre[f]);
      return n;
    }

    FaceKey
    face_key(const Element &e, const unsigned int f)
    {
      FaceKey k;
      for (unsigned int i = 0; i < 4; ++i)
        k[i] = e.nodes[abaqus_faces[f][i]];
      std::sort(k.begin(), k.end());
      return k;
    }

    std::string
    fmt(const double v)
    {
      char       buffer[64];
      const auto r = std::to_chars(buffer, buffer + sizeof(buffer), v);
      return std::string(buffer, r.ptr);
    }

    std::string
    fmt3(const Point3 &v, const std::string &sep)
    {
      return fmt(v[0]) + sep + fmt(v[1]) + sep + fmt(v[2]);
    }

  } // namespace abaqus
} // namespace meshtie
