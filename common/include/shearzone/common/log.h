#pragma once
/**
 * @file log.h
 * What the terminal shows, kept in the output directories: the front-end
 * installs a TerminalLog, which copies everything written to std::cout and
 * std::cerr (and remembers it from the start of the command); each
 * LogFile open at the time receives the text, from the start of the
 * command on. A StagedDirectory opens one as log.txt, so every output
 * directory holds the messages of the run that wrote it, also when the run
 * was interrupted.
 */

#include <cstdio>
#include <memory>
#include <string>

namespace shearzone
{
  /**
   * Copies std::cout and std::cerr into the open LogFiles, for as long as
   * it exists (one at a time; the command front-end makes it). Without a
   * TerminalLog (tests, libraries used alone), LogFiles stay empty.
   */
  class TerminalLog
  {
  public:
    TerminalLog();
    ~TerminalLog();
    TerminalLog(const TerminalLog &) = delete;
    TerminalLog &operator=(const TerminalLog &) = delete;

    /// True while a TerminalLog exists.
    static bool active();

  private:
    struct Streams;
    std::unique_ptr<Streams> streams;
  };

  /**
   * A log file that receives the terminal's text: what was shown since the
   * command started when it opens, then each line as it is written. Closed
   * (and flushed) by its destructor.
   */
  class LogFile
  {
  public:
    /// Open @p file (appending to it with @p append, e.g. a run that
    /// continues from a checkpoint; else replacing it).
    explicit LogFile(const std::string &file, bool append = false);
    ~LogFile();
    LogFile(const LogFile &) = delete;
    LogFile &operator=(const LogFile &) = delete;

    /// Write what is buffered to the file.
    void flush();

  private:
    std::FILE *file = nullptr;
  };
} // namespace shearzone
