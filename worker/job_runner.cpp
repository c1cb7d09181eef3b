#include "job_runner.hpp"

#include <algorithm>
#include <future>
#include <thread>

#include "json/spec_json.hpp"
#include "protocol/paths.hpp"
#include "stop_signal.hpp"

namespace shearflow::worker {
namespace {

using nlohmann::json;

double seconds_between(std::chrono::steady_clock::time_point from,
                       std::chrono::steady_clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

// Sleeps at most `seconds`, waking early when a stop signal arrives.
void nap(double seconds) {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(std::max(0.0, seconds)));
  while (!stop_requested() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
        std::chrono::milliseconds(50), until - std::chrono::steady_clock::now()));
  }
}

// Wall-clock time one chunk of steps aims at: short enough to answer signals and
// heartbeats quickly, long enough that the loop's bookkeeping costs nothing.
constexpr double kChunkSeconds = 0.1;

}  // namespace

DrainResult drain_spool(ServerApi& api, JobSpool& spool, Backoff& backoff, std::string& refusal) {
  while (!spool.empty()) {
    if (!backoff.ready()) return DrainResult::Pending;
    const auto entry = spool.front();
    HttpResponse response;
    try {
      response = api.send(entry->method, entry->path, entry->body);
    } catch (const HttpTransportError& error) {
      refusal = error.what();
      backoff.failure();
      return DrainResult::Pending;
    }
    switch (classify(response)) {
      case WriteOutcome::Accepted:
        spool.pop_front();
        backoff.success();
        break;
      case WriteOutcome::Retry:
        refusal =
            entry->kind + ": " + std::to_string(response.status) + " " + error_message(response);
        backoff.failure();
        return DrainResult::Pending;
      case WriteOutcome::LeaseLost:
        refusal = entry->kind + ": 409 " + error_message(response);
        return DrainResult::LeaseLost;
      case WriteOutcome::Unauthorized:
        throw ServerError(response.status, entry->kind + ": " + std::to_string(response.status) +
                                               " " + error_message(response));
      case WriteOutcome::Rejected:
        refusal =
            entry->kind + ": " + std::to_string(response.status) + " " + error_message(response);
        return DrainResult::Rejected;
    }
  }
  return DrainResult::Empty;
}

JobRunner::JobRunner(ServerApi& api, const WorkerOptions& options, const Lease& lease,
                     Backoff& backoff, ProgressReporter& progress)
    : api_(api), options_(options), lease_(lease), backoff_(backoff), progress_(progress) {
  // Three heartbeats per lease period, so one lost heartbeat never costs the lease.
  heartbeat_interval_ = std::clamp(lease_.lease_seconds / 3.0, 0.2, 30.0);
}

void JobRunner::note(const std::string& message) {
  progress_.note("job " + lease_.job_id.substr(0, 12) + ": " + message);
}

JobOutcome JobRunner::run() {
  spool_.emplace(JobSpool::open(options_.spool_directory, lease_.job_id, lease_.attempt));
  progress_.start(lease_.job_id, lease_.attempt, 0);
  try {
    spec_ = spec_from_json(lease_.spec);
  } catch (const std::exception& error) {
    return fail(std::string("invalid spec: ") + error.what());
  }
  last_heartbeat_ = Clock::now();
  try {
    simulation_ = start_simulation();
  } catch (const std::exception& error) {
    return fail(std::string("preparation failed: ") + error.what());
  }
  if (!simulation_) return finish_with(JobOutcome::LeaseLost);
  progress_.start(lease_.job_id, lease_.attempt, simulation_->step());
  last_upload_ = last_checkpoint_ = Clock::now();

  std::uint64_t chunk_steps = 10;
  const SampleSink collect = [this](const Sample& sample) {
    // Samples the server already holds are not sent again (it would count them as
    // duplicates anyway).
    if (sample.index >= lease_.samples_stored) pending_samples_.push_back(sample_to_json(sample));
  };
  while (true) {
    if (stop_requested()) return stop();
    if (simulation_->finished()) {
      spool_samples();
      // The final state too, so that an extension to a later t_end continues from here.
      spool_checkpoint();
      spool_->append("complete", "POST", protocol::job_path(lease_.job_id, "complete"),
                     attempt_body(lease_.attempt));
      progress_.update(simulation_->step(), simulation_->total_steps(), simulation_->time(),
                       spec_.t_end, true, rotations());
      return deliver_all(std::nullopt, JobOutcome::Completed);
    }
    const auto chunk_start = Clock::now();
    std::uint64_t taken = 0;
    try {
      taken = simulation_->advance(chunk_steps, collect);
    } catch (const std::exception& error) {
      spool_samples();
      return fail(std::string("simulation failed at step ") + std::to_string(simulation_->step()) +
                  ": " + error.what());
    }
    const auto now = Clock::now();
    const double chunk_seconds = seconds_between(chunk_start, now);
    if (taken > 0 && chunk_seconds > 0.0) {
      const double rate = static_cast<double>(taken) / chunk_seconds;
      chunk_steps = static_cast<std::uint64_t>(std::clamp(rate * kChunkSeconds, 1.0, 1e6));
    } else if (taken > 0) {
      chunk_steps = std::min<std::uint64_t>(chunk_steps * 2, 1000000);
    }
    if (seconds_between(last_upload_, now) >= options_.upload_interval) spool_samples();
    if (seconds_between(last_checkpoint_, now) >= options_.checkpoint_interval) {
      spool_samples();
      spool_checkpoint();
    }
    if (!drain_once()) return finish_with(outcome_);
    if (!heartbeat_if_due()) return finish_with(JobOutcome::LeaseLost);
    progress_.update(simulation_->step(), simulation_->total_steps(), simulation_->time(),
                     spec_.t_end, false, rotations());
  }
}

std::optional<double> JobRunner::rotations() const {
  if (spec_.geometry != Geometry::Couette) return std::nullopt;
  return simulation_->rotations();
}

std::optional<Simulation> JobRunner::start_simulation() {
  std::optional<std::vector<std::uint8_t>> checkpoint;
  if (lease_.checkpoint) checkpoint = download_checkpoint();
  // Preparation (an energy minimisation) can take longer than a lease period: run it
  // beside the heartbeats.
  bool resumed = false;
  auto prepared = std::async(std::launch::async, [this, &checkpoint, &resumed]() -> Simulation {
    if (checkpoint) {
      try {
        Simulation simulation = Simulation::resume(spec_, *checkpoint);
        resumed = true;
        return simulation;
      } catch (const std::invalid_argument& error) {
        note(std::string("checkpoint unusable (") + error.what() + "); starting afresh");
      }
    }
    return Simulation(spec_);
  });
  while (prepared.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
    if (!heartbeat_if_due()) {
      prepared.wait();
      return std::nullopt;
    }
  }
  Simulation simulation = prepared.get();
  if (resumed) {
    last_checkpoint_step_ = simulation.step();
    note("resumed from checkpoint at step " + std::to_string(simulation.step()) +
         ", t = " + std::to_string(simulation.time()));
  } else {
    note("prepared " + std::to_string(spec_.total_steps()) + " steps (t_end " +
         std::to_string(spec_.t_end) + ")");
  }
  return simulation;
}

std::optional<std::vector<std::uint8_t>> JobRunner::download_checkpoint() {
  for (int tries = 0; tries < 5 && !stop_requested(); ++tries) {
    try {
      auto bytes = api_.fetch_checkpoint(protocol::checkpoint_url(lease_.job_id));
      if (!bytes) note("checkpoint announced but not found; starting afresh");
      return bytes;
    } catch (const HttpTransportError& error) {
      note(std::string("checkpoint download failed: ") + error.what());
    } catch (const ServerError& error) {
      note(std::string("checkpoint download refused: ") + error.what());
      return std::nullopt;
    }
    nap(0.5 * (1 << tries));
  }
  note("giving up on the checkpoint; starting afresh");
  return std::nullopt;
}

void JobRunner::spool_samples() {
  last_upload_ = Clock::now();
  if (pending_samples_.empty()) return;
  spool_->append("samples", "POST", protocol::job_path(lease_.job_id, "samples"),
                 samples_body(lease_.attempt, pending_samples_));
  pending_samples_ = json::array();
}

void JobRunner::spool_checkpoint() {
  last_checkpoint_ = Clock::now();
  if (last_checkpoint_step_ && *last_checkpoint_step_ == simulation_->step()) return;
  const std::vector<std::uint8_t> bytes = simulation_->checkpoint();
  spool_->append("checkpoint", "PUT",
                 protocol::checkpoint_upload_path(lease_.job_id, lease_.attempt),
                 std::string(bytes.begin(), bytes.end()));
  last_checkpoint_step_ = simulation_->step();
}

bool JobRunner::drain_once() {
  const DrainResult result = drain_spool(api_, *spool_, backoff_, refusal_);
  switch (result) {
    case DrainResult::Empty:
      if (reported_unreachable_) note("server reachable again; spool delivered");
      reported_unreachable_ = false;
      return true;
    case DrainResult::Pending:
      if (backoff_.failing() && !reported_unreachable_) {
        note("server unreachable (" + refusal_ + "); keeping uploads in " +
             spool_->directory().string() + " and retrying");
        reported_unreachable_ = true;
      }
      return true;
    case DrainResult::LeaseLost:
      note("lease lost (" + refusal_ + "); abandoning the job");
      outcome_ = JobOutcome::LeaseLost;
      return false;
    case DrainResult::Rejected:
      note("server refused an upload (" + refusal_ + ")");
      outcome_ = JobOutcome::Failed;
      // Tell the server why; the job goes back to the queue or fails there.
      try {
        api_.send("POST", protocol::job_path(lease_.job_id, "fail"),
                  fail_body(lease_.attempt, "upload refused: " + refusal_));
      } catch (const HttpTransportError&) {
      }
      return false;
  }
  return true;
}

bool JobRunner::heartbeat_if_due() {
  const auto now = Clock::now();
  if (seconds_between(last_heartbeat_, now) < heartbeat_interval_ || !backoff_.ready(now)) {
    return true;
  }
  last_heartbeat_ = now;
  // Before the simulation is ready, the progress is the checkpoint's (or none).
  const std::uint64_t step =
      simulation_ ? simulation_->step() : (lease_.checkpoint ? lease_.checkpoint->step : 0);
  const double time =
      simulation_ ? simulation_->time() : (lease_.checkpoint ? lease_.checkpoint->time : 0.0);
  try {
    const HttpResponse response = api_.heartbeat(lease_.job_id, lease_.attempt, step, time);
    switch (classify(response)) {
      case WriteOutcome::Accepted:
        backoff_.success();
        return true;
      case WriteOutcome::LeaseLost:
        note("lease lost (heartbeat: 409 " + error_message(response) + "); abandoning the job");
        return false;
      case WriteOutcome::Unauthorized:
        throw ServerError(response.status, "heartbeat: " + std::to_string(response.status) + " " +
                                               error_message(response));
      case WriteOutcome::Retry:
        backoff_.failure(now);
        return true;
      case WriteOutcome::Rejected:
        note("heartbeat refused: " + std::to_string(response.status) + " " +
             error_message(response));
        return true;
    }
  } catch (const HttpTransportError&) {
    backoff_.failure(now);
  }
  return true;
}

JobOutcome JobRunner::deliver_all(std::optional<Clock::time_point> deadline,
                                  JobOutcome on_success) {
  while (true) {
    if (!drain_once()) return finish_with(outcome_);
    if (spool_->empty()) return finish_with(on_success);
    if (!heartbeat_if_due()) return finish_with(JobOutcome::LeaseLost);
    if (stop_requested() && !deadline) {
      deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(options_.shutdown_timeout));
    }
    if (deadline && Clock::now() >= *deadline) {
      note(std::to_string(spool_->size()) + " uploads left undelivered in " +
           spool_->directory().string());
      return JobOutcome::Undelivered;
    }
    const double wait = std::min(backoff_.seconds_until_ready(), 0.5);
    std::this_thread::sleep_for(std::chrono::duration<double>(std::max(wait, 0.02)));
  }
}

JobOutcome JobRunner::finish_with(JobOutcome outcome) {
  switch (outcome) {
    case JobOutcome::Completed:
      note("completed");
      break;
    case JobOutcome::Stopped:
      note("checkpointed at step " + std::to_string(simulation_ ? simulation_->step() : 0) +
           " and released");
      break;
    default:
      break;
  }
  // Delivered, or superseded by another attempt: nothing in the spool is needed.
  if (outcome != JobOutcome::Undelivered) spool_->remove_all();
  return outcome;
}

JobOutcome JobRunner::fail(const std::string& reason) {
  note("failing: " + reason);
  spool_->append("fail", "POST", protocol::job_path(lease_.job_id, "fail"),
                 fail_body(lease_.attempt, reason));
  const JobOutcome outcome =
      deliver_all(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(options_.shutdown_timeout)),
                  JobOutcome::Failed);
  return outcome;
}

JobOutcome JobRunner::stop() {
  note("signal " + std::to_string(stop_signal_number()) + ": checkpointing and releasing");
  spool_samples();
  spool_checkpoint();
  spool_->append("release", "POST", protocol::job_path(lease_.job_id, "release"),
                 attempt_body(lease_.attempt));
  return deliver_all(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options_.shutdown_timeout)),
                     JobOutcome::Stopped);
}

}  // namespace shearflow::worker
