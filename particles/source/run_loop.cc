#include <shearzone/common/errors.h>
#include <shearzone/common/files.h>
#include <shearzone/common/revision.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/run_loop.h>

#include <algorithm>
#include <filesystem>

namespace shearzone::particles
{
  namespace
  {
    double seconds_since(const RunLoop::Clock::time_point &t)
    {
      return std::chrono::duration<double>(RunLoop::Clock::now() - t).count();
    }
  } // namespace

  RunLoop::RunLoop(Engine &engine, const RunSchedule &schedule,
                   const std::uint64_t hash, std::string file,
                   std::function<std::string()> state,
                   std::function<void(const std::string &)> log)
    : engine_(engine), schedule_(schedule), hash_(hash),
      file_(std::move(file)), state_(std::move(state)), log_(std::move(log)),
      t0_(Clock::now()), phase_t0_(t0_), last_progress_(t0_),
      first_step_(engine.steps())
  {}

  PhaseEnd RunLoop::run(const RunPhase &phase)
  {
    if (!started_)
      {
        // a restart reads its state after the loop was made
        first_step_ = engine_.steps();
        started_ = true;
      }
    phase_t0_ = Clock::now();
    last_progress_ = phase_t0_;
    while (!(phase.finished && phase.finished()))
      {
        const std::uint64_t n =
          phase.steps ? phase.steps(engine_.steps()) : 1;
        if (phase.advance)
          phase.advance(n);
        else
          engine_.run(n);
        const StepOutcome outcome = phase.after ? phase.after() :
                                                  StepOutcome::go_on;
        if (outcome == StepOutcome::done)
          return PhaseEnd::finished;
        if (outcome == StepOutcome::stop)
          {
            save();
            return PhaseEnd::interrupted;
          }
        if (phase.checkpoints)
          {
            if (schedule_.checkpoint_steps > 0 &&
                engine_.steps() % schedule_.checkpoint_steps == 0)
              save();
            if (elapsed() - last_checkpoint_ > schedule_.checkpoint_seconds)
              {
                last_checkpoint_ = elapsed();
                save();
              }
          }
        if (phase.progress &&
            seconds_since(last_progress_) > schedule_.progress_seconds)
          {
            last_progress_ = Clock::now();
            log_(phase.progress());
          }
      }
    return PhaseEnd::finished;
  }

  void RunLoop::save()
  {
    save_to(file_, hash_);
  }

  void RunLoop::save_to(const std::string &file, const std::uint64_t hash)
  {
    write_checkpoint(engine_, hash, state_(), file);
    if (saved)
      saved();
  }

  std::string RunLoop::restore(Engine &engine, const std::string &file,
                               const std::uint64_t hash,
                               const std::string &prefix)
  {
    try
      {
        return read_checkpoint(engine, hash, file);
      }
    catch (const CheckpointError &e)
      {
        throw InputError(prefix + e.what());
      }
  }

  double RunLoop::elapsed() const
  {
    return seconds_since(t0_);
  }

  double RunLoop::phase_elapsed() const
  {
    return seconds_since(phase_t0_);
  }

  std::uint64_t RunLoop::steps_done() const
  {
    return engine_.steps() - first_step_;
  }

  double RunLoop::particle_steps_per_second() const
  {
    const double wall = elapsed();
    return wall > 0. ? steps_done() *
                         static_cast<double>(engine_.particles().size()) / wall :
                       0.;
  }

  double RunLoop::time_to_go(const double fraction, const double fraction_start,
                             const double seconds)
  {
    return fraction > fraction_start ?
             seconds * (1. - fraction) / (fraction - fraction_start) :
             0.;
  }

  RunOutput::RunOutput(const OutputParameters &output, const bool restarted)
    : continued_(restarted &&
                 std::filesystem::is_directory(
                   output_directory_name(output.directory) + ".partial")),
      out_(output.directory, MPI_COMM_SELF, restarted)
  {}

  void RunOutput::write_parameters(const std::string &complete)
  {
    // what an interrupted run left that this one writes anew
    std::error_code ec;
    std::filesystem::remove(path() + "/summary.json", ec);
    write_file_atomically(path() + "/parameters.prm", complete);
  }

  nlohmann::json RunOutput::write_summary(const RunLoop &loop,
                                          const nlohmann::json &scene)
  {
    nlohmann::json j;
    j["revision"] = revision();
    j["steps"] = loop.steps();
    j["wall_seconds"] = loop.elapsed();
    j["particle_steps_per_second"] = loop.particle_steps_per_second();
    j.update(scene);
    write_file_atomically(path() + "/summary.json", j.dump(2) + "\n");
    return j;
  }

  std::string checkpoint_file_name(const OutputParameters &output)
  {
    return output.checkpoint_file.empty() ?
             output_directory_name(output.directory) + ".checkpoint" :
             output.checkpoint_file;
  }

  std::uint64_t steps_to_next_stop(const std::uint64_t step,
                                   const std::uint64_t last,
                                   const std::uint64_t cap,
                                   std::initializer_list<std::uint64_t> intervals)
  {
    std::uint64_t next = std::min<std::uint64_t>(last, step + cap);
    for (const std::uint64_t every : intervals)
      if (every > 0)
        next = std::min(next, (step / every + 1) * every);
    return next - step;
  }
} // namespace shearzone::particles
