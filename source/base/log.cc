#include <meshtie/base/log.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <streambuf>

namespace meshtie
{
  namespace
  {
    /** A stream buffer that passes everything to @p a and to @p b. */
    class TeeBuffer : public std::streambuf
    {
    public:
      TeeBuffer(std::streambuf *a_, std::streambuf *b_)
        : a(a_)
        , b(b_)
      {}
      void
      set_second(std::streambuf *b_)
      {
        b = b_;
      }

    protected:
      int
      overflow(int c) override
      {
        if (c == traits_type::eof())
          return traits_type::not_eof(c);
        const int ra = a->sputc(static_cast<char>(c));
        b->sputc(static_cast<char>(c));
        return ra == traits_type::eof() ? traits_type::eof() : c;
      }
      std::streamsize
      xsputn(const char *s, std::streamsize n) override
      {
        const std::streamsize ra = a->sputn(s, n);
        b->sputn(s, n);
        return ra;
      }
      int
      sync() override
      {
        const int ra = a->pubsync();
        b->pubsync();
        return ra;
      }

    private:
      std::streambuf *a, *b;
    };

    struct Log
    {
      std::stringbuf             memory;
      std::ofstream              file;
      std::unique_ptr<TeeBuffer> out, err;
      std::streambuf *cout_original = nullptr, *cerr_original = nullptr;

      ~Log()
      {
        // the streams outlive this object: give them their own buffers back
        if (cout_original != nullptr)
          {
            std::cout.flush();
            std::cout.rdbuf(cout_original);
            std::cerr.rdbuf(cerr_original);
          }
      }
    };

    Log &
    log()
    {
      static Log l;
      return l;
    }
  } // namespace

  void
  start_log()
  {
    Log &l = log();
    if (l.cout_original != nullptr)
      return;
    l.cout_original = std::cout.rdbuf();
    l.cerr_original = std::cerr.rdbuf();
    l.out           = std::make_unique<TeeBuffer>(l.cout_original, &l.memory);
    l.err           = std::make_unique<TeeBuffer>(l.cerr_original, &l.memory);
    std::cout.rdbuf(l.out.get());
    std::cerr.rdbuf(l.err.get());
    std::cout << std::unitbuf;
    std::cerr << std::unitbuf;
  }

  bool
  log_to_file(const std::string &path)
  {
    Log &l = log();
    if (l.cout_original == nullptr)
      return false;
    l.file.open(path, std::ios::out | std::ios::trunc);
    if (!l.file)
      return false;
    l.file << l.memory.str();
    l.file.flush();
    l.out->set_second(l.file.rdbuf());
    l.err->set_second(l.file.rdbuf());
    l.memory.str("");
    return true;
  }
} // namespace meshtie
