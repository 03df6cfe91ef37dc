// The terminal's text copied into the output directories' log.txt.
#include <shearzone/common/log.h>

#include <algorithm>
#include <iostream>
#include <mutex>
#include <streambuf>
#include <vector>

namespace shearzone
{
  namespace
  {
    /**
     * What the terminal showed since the TerminalLog started, line by
     * line, and the open log files. A carriage return starts the line
     * anew (progress displays redraw their line), so the logs hold each
     * line as it was last shown.
     */
    struct Registry
    {
      std::mutex mutex;
      bool active = false;
      std::string history, pending;
      std::vector<std::FILE *> files;

      void put(const char *s, const std::streamsize n)
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (std::streamsize i = 0; i < n; ++i)
          {
            const char c = s[i];
            if (c == '\r')
              pending.clear();
            else if (c != '\n')
              pending += c;
            else
              {
                pending += '\n';
                history += pending;
                for (std::FILE *f : files)
                  {
                    std::fwrite(pending.data(), 1, pending.size(), f);
                    std::fflush(f);
                  }
                pending.clear();
              }
          }
      }
    };

    Registry &registry()
    {
      static Registry r;
      return r;
    }

    /// A stream buffer that writes to the terminal's and to the registry.
    class TeeBuffer : public std::streambuf
    {
    public:
      explicit TeeBuffer(std::streambuf *terminal)
        : terminal(terminal)
      {}
      std::streambuf *terminal;

    protected:
      int overflow(const int c) override
      {
        if (c == traits_type::eof())
          return traits_type::not_eof(c);
        const char ch = traits_type::to_char_type(c);
        registry().put(&ch, 1);
        return terminal->sputc(ch);
      }
      std::streamsize xsputn(const char *s, const std::streamsize n) override
      {
        registry().put(s, n);
        return terminal->sputn(s, n);
      }
      int sync() override { return terminal->pubsync(); }
    };
  } // namespace

  struct TerminalLog::Streams
  {
    TeeBuffer out, err;
    Streams()
      : out(std::cout.rdbuf())
      , err(std::cerr.rdbuf())
    {}
  };

  TerminalLog::TerminalLog()
    : streams(std::make_unique<Streams>())
  {
    std::lock_guard<std::mutex> lock(registry().mutex);
    registry().active = true;
    std::cout.rdbuf(&streams->out);
    std::cerr.rdbuf(&streams->err);
  }

  TerminalLog::~TerminalLog()
  {
    std::cout.flush();
    std::cerr.flush();
    std::lock_guard<std::mutex> lock(registry().mutex);
    std::cout.rdbuf(streams->out.terminal);
    std::cerr.rdbuf(streams->err.terminal);
    registry().active = false;
  }

  bool TerminalLog::active()
  {
    std::lock_guard<std::mutex> lock(registry().mutex);
    return registry().active;
  }

  LogFile::LogFile(const std::string &name, const bool append)
  {
    Registry &r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    if (!r.active)
      return;
    file = std::fopen(name.c_str(), append ? "ab" : "wb");
    if (!file)
      return; // a missing log never stops a run
    std::fwrite(r.history.data(), 1, r.history.size(), file);
    std::fflush(file);
    r.files.push_back(file);
  }

  void LogFile::flush()
  {
    std::cout.flush();
    std::cerr.flush();
    if (file)
      std::fflush(file);
  }

  LogFile::~LogFile()
  {
    if (!file)
      return;
    std::cout.flush();
    std::cerr.flush();
    Registry &r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.files.erase(std::remove(r.files.begin(), r.files.end(), file),
                  r.files.end());
    std::fclose(file);
  }
} // namespace shearzone
