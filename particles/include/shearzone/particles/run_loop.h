#pragma once
/**
 * @file run_loop.h
 * The driver loop shared by the DEM scenes (the free `dem` box, the split
 * cylinder, the calibration's plane-shear point): stepping the engine in
 * phases, the scene's samples after each chunk of steps, checkpoints at a
 * step or wall-time interval, progress lines with the time to go, and the
 * wall time and speed of the run for its summary. The physics and the
 * output formats stay with each scene; the loop only decides when its
 * callbacks run, in one fixed order per chunk:
 *
 *   while (!phase.finished())
 *     advance(steps(current step));      // the engine
 *     outcome = after();                 // samples, stopping rules
 *     done: leave the phase (no checkpoint at this step)
 *     stop: checkpoint, return interrupted
 *     checkpoint if due (phase.checkpoints)
 *     progress line if due
 *
 * RunOutput beside it is the output directory of a `dem` run (the box and
 * the split cylinder): staged, with its parameters.prm and, at the end,
 * summary.json (the loop's common keys merged with the scene's).
 */

#include <shearzone/common/files.h>
#include <shearzone/particles/engine.h>
#include <shearzone/particles/parameters.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace shearzone::particles
{
  /// What a phase's after() asks of the loop.
  enum class StepOutcome
  {
    /// go on with the phase
    go_on,
    /// the phase is over (no checkpoint or progress line at this step)
    done,
    /// stop the run with a checkpoint (interruption)
    stop
  };

  /// How a phase ended.
  enum class PhaseEnd
  {
    /// finished() held, or after() said done
    finished,
    /// after() said stop; the checkpoint is written
    interrupted
  };

  /// One phase of a run (compression, shear, ...).
  struct RunPhase
  {
    /// checked before every chunk: true ends the phase (the while
    /// condition; empty: never)
    std::function<bool()> finished;
    /// steps of the next chunk, from the current step (empty: 1)
    std::function<std::uint64_t(std::uint64_t step)> steps;
    /// advance the engine by that many steps (empty: Engine::run)
    std::function<void(std::uint64_t n)> advance;
    /// after each chunk: the scene's samples and stopping rules (empty:
    /// go on)
    std::function<StepOutcome()> after;
    /// the progress line (empty: none in this phase)
    std::function<std::string()> progress;
    /// whether the loop's checkpoint schedule applies in this phase
    bool checkpoints = true;
  };

  /// When the loop writes checkpoints and progress lines.
  struct RunSchedule
  {
    /// a checkpoint at every multiple of this step (0: none by steps)
    std::uint64_t checkpoint_steps = 0;
    /// a checkpoint when this many wall seconds passed since the last
    /// (infinite: none by time)
    double checkpoint_seconds = HUGE_VAL;
    /// wall seconds between progress lines
    double progress_seconds = 10.;
  };

  /**
   * The loop of a run: its clock (started at construction), its checkpoint
   * and progress schedule, and the phases run one after the other with
   * run(). The checkpoint holds the engine and the scene's state text
   * (state(), often a JSON document); restore() reads one back.
   */
  class RunLoop
  {
  public:
    using Clock = std::chrono::steady_clock;

    /**
     * @p state gives the scene's state for a checkpoint; @p hash and
     * @p file are the default checkpoint's; @p log prints a progress line.
     */
    RunLoop(Engine &engine, const RunSchedule &schedule, std::uint64_t hash,
            std::string file, std::function<std::string()> state,
            std::function<void(const std::string &)> log);

    /// Run @p phase to its end (the order of the file comment).
    PhaseEnd run(const RunPhase &phase);

    /// Write the checkpoint: the default file and hash, or others (a
    /// shared compressed state). Calls the saved() hook afterwards.
    void save();
    void save_to(const std::string &file, std::uint64_t hash);
    /// called after each checkpoint (e.g. to write a companion file)
    std::function<void()> saved;

    /**
     * Read the checkpoint @p file of @p hash into the engine and return
     * the scene's state text; a CheckpointError becomes the InputError of
     * bad input, its message prefixed with @p prefix.
     */
    static std::string restore(Engine &engine, const std::string &file,
                               std::uint64_t hash,
                               const std::string &prefix = "");

    /// wall seconds since construction, and since the current (or last)
    /// phase started
    double elapsed() const;
    double phase_elapsed() const;
    /// steps this loop has run: since its first run(), so that the steps
    /// of a checkpoint or compressed state read before it do not count
    std::uint64_t steps_done() const;
    /// the engine's steps (those before a restart included)
    std::uint64_t steps() const { return engine_.steps(); }
    /// particle-steps per wall second: steps_done() over elapsed() (0
    /// before any time has passed)
    double particle_steps_per_second() const;

    /**
     * The time to go of a run that has reached @p fraction of its work,
     * having been at @p fraction_start when @p seconds ago this session's
     * part of it began (0 if no progress was made yet).
     */
    static double time_to_go(double fraction, double fraction_start,
                             double seconds);

  private:
    Engine &engine_;
    RunSchedule schedule_;
    std::uint64_t hash_;
    std::string file_;
    std::function<std::string()> state_;
    std::function<void(const std::string &)> log_;
    Clock::time_point t0_, phase_t0_, last_progress_;
    double last_checkpoint_ = 0.;
    std::uint64_t first_step_;
    bool started_ = false;
  };

  /**
   * The output directory of a `dem` run, staged (common/files.h): opened
   * empty, or on a restart keeping the interrupted run's DIR.partial; its
   * parameters.prm; summary.json with the keys every run writes (revision,
   * steps, wall_seconds, particle_steps_per_second) and the scene's own;
   * then the commit.
   */
  class RunOutput
  {
  public:
    /// Open the staged directory of @p output (keep_partial if
    /// @p restarted).
    RunOutput(const OutputParameters &output, bool restarted);

    /// Where the files are written (DIR.partial).
    const std::string &path() const { return out_.path(); }
    /// Whether a restart found the interrupted run's DIR.partial and
    /// continues in it.
    bool continued() const { return continued_; }

    /// parameters.prm (the complete parameters @p complete); a summary.json
    /// left by an interrupted run is removed (written anew at the end).
    void write_parameters(const std::string &complete);

    /**
     * summary.json: the common keys of @p loop's run (revision, the
     * engine's steps, wall seconds and particle-steps per second so far)
     * and the scene's keys @p scene (a scene key of the same name wins);
     * returns the document written.
     */
    nlohmann::json write_summary(const RunLoop &loop,
                                 const nlohmann::json &scene);

    /// Rename DIR.partial to DIR.
    void commit() { out_.commit(); }
    /// Remove DIR.partial (refused input).
    void discard() { out_.discard(); }

  private:
    bool continued_;
    StagedDirectory out_;
  };

  /// The checkpoint file of a `dem` run: Output/Checkpoint file, or
  /// DIR.checkpoint beside the output directory.
  std::string checkpoint_file_name(const OutputParameters &output);

  /// Steps to the next multiple of any nonzero @p intervals after @p step,
  /// at most @p cap and not beyond @p last (the chunk of a run whose
  /// outputs fall on those multiples).
  std::uint64_t steps_to_next_stop(std::uint64_t step, std::uint64_t last,
                                   std::uint64_t cap,
                                   std::initializer_list<std::uint64_t> intervals);
} // namespace shearzone::particles
