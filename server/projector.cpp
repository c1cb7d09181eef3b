#include "projector.hpp"

#include <stdexcept>

#include "aggregate_projection.hpp"
#include "sqlite_db.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

const std::string& job_of(const Event& event) {
  if (!event.job_id) {
    throw std::runtime_error("event " + std::to_string(event.seq) + " (" + event.type +
                             ") has no job id");
  }
  return *event.job_id;
}

void touch(SqliteDatabase& db, const Event& event) {
  db.prepare("UPDATE jobs SET updated_at = ? WHERE job_id = ?")
      .bind_all(event.time, job_of(event))
      .run();
}

// The event stored something new for the job (samples, a checkpoint): its attempt
// advanced the job, so losing that attempt's lease is not a failure.
void mark_progress(SqliteDatabase& db, const Event& event) {
  if (!event.attempt) return;
  db.prepare("UPDATE jobs SET progress_attempt = MAX(progress_attempt, ?) WHERE job_id = ?")
      .bind_all(*event.attempt, job_of(event))
      .run();
}

void apply_sweep_submitted(SqliteDatabase& db, const Event& event) {
  const json& payload = event.payload;
  db.prepare(
        "INSERT INTO sweeps (sweep_id, name, request, created_seq, created_at) "
        "VALUES (?, ?, ?, ?, ?)")
      .bind_all(*event.sweep_id, payload.at("name").get<std::string>(),
                payload.at("request").dump(), event.seq, event.time)
      .run();
  auto member =
      db.prepare("INSERT OR IGNORE INTO sweep_jobs (sweep_id, job_id, position) VALUES (?, ?, ?)");
  std::int64_t position = 0;
  for (const auto& job_id : payload.at("job_ids")) {
    member.bind_all(*event.sweep_id, job_id.get<std::string>(), position++).run();
    member.reset();
  }
}

void apply_job_created(SqliteDatabase& db, const Event& event) {
  const json& payload = event.payload;
  db.prepare(
        "INSERT INTO jobs (job_id, created_seq, created_at, updated_at, spec, canonical, seed, "
        "state, t_end, total_steps, samples_expected) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, 'queued', ?, ?, ?)")
      .bind_all(job_of(event), event.seq, event.time, event.time, payload.at("spec").dump(),
                payload.at("canonical").get<std::string>(), payload.at("seed").get<std::uint64_t>(),
                payload.at("t_end").get<double>(), payload.at("total_steps").get<std::uint64_t>(),
                payload.at("samples_expected").get<std::uint64_t>())
      .run();
}

// A later t_end for the same trajectory: a completed job runs on from where it stopped.
void apply_job_extended(SqliteDatabase& db, const Event& event) {
  const json& payload = event.payload;
  db.prepare(
        "UPDATE jobs SET spec = ?, canonical = ?, t_end = ?, total_steps = ?, "
        "samples_expected = ?, updated_at = ?, finished_at = CASE WHEN state = 'completed' "
        "THEN NULL ELSE finished_at END, state = CASE WHEN state = 'completed' THEN 'queued' "
        "ELSE state END WHERE job_id = ?")
      .bind_all(payload.at("spec").dump(), payload.at("canonical").get<std::string>(),
                payload.at("t_end").get<double>(), payload.at("total_steps").get<std::uint64_t>(),
                payload.at("samples_expected").get<std::uint64_t>(), event.time, job_of(event))
      .run();
}

void apply_job_leased(SqliteDatabase& db, const Event& event) {
  db.prepare(
        "UPDATE jobs SET state = 'running', attempt = ?, worker = ?, lease_expires_at = ?, "
        "updated_at = ? WHERE job_id = ?")
      .bind_all(*event.attempt, event.payload.at("worker").get<std::string>(),
                event.payload.at("lease_expires_at").get<double>(), event.time, job_of(event))
      .run();
}

void apply_heartbeat(SqliteDatabase& db, const Event& event) {
  db.prepare(
        "UPDATE jobs SET lease_expires_at = ?, progress_step = ?, progress_time = ?, "
        "updated_at = ? WHERE job_id = ?")
      .bind_all(event.payload.at("lease_expires_at").get<double>(),
                event.payload.at("step").get<std::uint64_t>(),
                event.payload.at("time").get<double>(), event.time, job_of(event))
      .run();
}

void apply_samples_stored(SqliteDatabase& db, const Event& event) {
  const json& samples = event.payload.at("samples");
  auto insert = db.prepare(
      "INSERT INTO samples (job_id, sample_index, step, time, data) VALUES (?, ?, ?, ?, ?)");
  for (const auto& sample : samples) {
    insert
        .bind_all(job_of(event), sample.at("index").get<std::uint64_t>(),
                  sample.at("step").get<std::uint64_t>(), sample.at("time").get<double>(),
                  sample.dump())
        .run();
    insert.reset();
  }
  if (samples.empty()) return touch(db, event);
  const json& last = samples.back();
  db.prepare(
        "UPDATE jobs SET samples_stored = ?, "
        "progress_time = CASE WHEN ? > progress_step THEN ? ELSE progress_time END, "
        "progress_step = MAX(progress_step, ?), updated_at = ? WHERE job_id = ?")
      .bind_all(last.at("index").get<std::uint64_t>() + 1, last.at("step").get<std::uint64_t>(),
                last.at("time").get<double>(), last.at("step").get<std::uint64_t>(), event.time,
                job_of(event))
      .run();
  mark_progress(db, event);
}

void apply_checkpoint_stored(SqliteDatabase& db, const Event& event) {
  const json& payload = event.payload;
  db.prepare(
        "INSERT INTO latest_checkpoints (job_id, step, time, samples_done, bytes, sha256, "
        "attempt, stored_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?) "
        "ON CONFLICT (job_id) DO UPDATE SET step = excluded.step, time = excluded.time, "
        "samples_done = excluded.samples_done, bytes = excluded.bytes, sha256 = excluded.sha256, "
        "attempt = excluded.attempt, stored_at = excluded.stored_at")
      .bind_all(job_of(event), payload.at("step").get<std::uint64_t>(),
                payload.at("time").get<double>(), payload.at("samples_done").get<std::uint64_t>(),
                payload.at("bytes").get<std::uint64_t>(), payload.at("sha256").get<std::string>(),
                event.attempt.value_or(0), event.time)
      .run();
  touch(db, event);
  mark_progress(db, event);
}

// When an attempt that ended without finishing the job counts toward --max-attempts.
enum class AttemptCount {
  Never = 0,           // released after a signal or an extension: the worker stopped cleanly
  UnlessProgress = 1,  // the lease expired: counts only if the attempt stored nothing new
  Always = 2,          // the worker reported a failure
};

// The lease ended without the job finishing: back to the queue.
void apply_back_to_queue(SqliteDatabase& db, const Event& event, AttemptCount count) {
  const std::optional<std::string> reason =
      event.payload.contains("reason")
          ? std::optional(event.payload.at("reason").get<std::string>())
          : std::nullopt;
  db.prepare(
        "UPDATE jobs SET state = 'queued', worker = NULL, lease_expires_at = NULL, "
        "failed_attempts = failed_attempts + CASE ?1 WHEN 2 THEN 1 WHEN 1 THEN "
        "(progress_attempt IS NOT ?2) ELSE 0 END, last_error = COALESCE(?3, last_error), "
        "updated_at = ?4 WHERE job_id = ?5")
      .bind_all(static_cast<int>(count), event.attempt, reason, event.time, job_of(event))
      .run();
}

// An operator put a failed or cancelled job back in the queue with a fresh count of
// failed attempts; the next lease resumes from its latest checkpoint.
void apply_job_retried(SqliteDatabase& db, const Event& event) {
  db.prepare(
        "UPDATE jobs SET state = 'queued', worker = NULL, lease_expires_at = NULL, "
        "failed_attempts = 0, finished_at = NULL, updated_at = ? WHERE job_id = ?")
      .bind_all(event.time, job_of(event))
      .run();
}

void apply_finished(SqliteDatabase& db, const Event& event, const char* state) {
  const std::optional<std::string> reason =
      event.payload.contains("reason")
          ? std::optional(event.payload.at("reason").get<std::string>())
          : std::nullopt;
  db.prepare(
        "UPDATE jobs SET state = ?, worker = NULL, lease_expires_at = NULL, "
        "last_error = COALESCE(?, last_error), finished_at = ?, updated_at = ? WHERE job_id = ?")
      .bind_all(state, reason, event.time, event.time, job_of(event))
      .run();
}

void apply_job_completed(SqliteDatabase& db, const Event& event) {
  apply_finished(db, event, "completed");
  db.prepare("UPDATE jobs SET progress_step = total_steps, progress_time = t_end WHERE job_id = ?")
      .bind_all(job_of(event))
      .run();
}

}  // namespace

const std::vector<std::string>& Projector::projection_tables() {
  static const std::vector<std::string> tables = [] {
    std::vector<std::string> all = {"sweeps", "sweep_jobs", "jobs", "samples",
                                    "latest_checkpoints"};
    for (const auto& table : AggregateProjection::tables()) all.push_back(table);
    return all;
  }();
  return tables;
}

void Projector::clear(SqliteDatabase& db) {
  for (const auto& table : projection_tables()) db.exec("DELETE FROM " + table);
}

void Projector::apply(SqliteDatabase& db, const Event& event) {
  const std::string& type = event.type;
  if (type == "sweep_submitted") return apply_sweep_submitted(db, event);
  if (type == "job_created") {
    apply_job_created(db, event);
    return AggregateProjection::apply_job_created(db, event);
  }
  if (type == "job_extended") {
    apply_job_extended(db, event);
    return AggregateProjection::apply_job_extended(db, event);
  }
  if (type == "job_leased") return apply_job_leased(db, event);
  if (type == "heartbeat") return apply_heartbeat(db, event);
  if (type == "samples_stored") {
    apply_samples_stored(db, event);
    return AggregateProjection::apply_samples_stored(db, event);
  }
  if (type == "checkpoint_stored") return apply_checkpoint_stored(db, event);
  if (type == "lease_released") return apply_back_to_queue(db, event, AttemptCount::Never);
  if (type == "lease_expired") return apply_back_to_queue(db, event, AttemptCount::UnlessProgress);
  if (type == "attempt_failed") return apply_back_to_queue(db, event, AttemptCount::Always);
  if (type == "job_retried") return apply_job_retried(db, event);
  if (type == "job_completed") return apply_job_completed(db, event);
  if (type == "job_failed") return apply_finished(db, event, "failed");
  if (type == "job_cancelled") return apply_finished(db, event, "cancelled");
  throw std::runtime_error("event " + std::to_string(event.seq) + " has unknown type '" + type +
                           "'");
}

}  // namespace shearflow
