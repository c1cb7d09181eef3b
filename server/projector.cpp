#include "projector.hpp"

#include <stdexcept>

#include "aggregate_projection.hpp"
#include "sample_rows.hpp"
#include "sqlite_db.hpp"

namespace shearflow {
namespace {

const std::string& job_of(const Event& event) {
  if (!event.job_id) {
    throw std::runtime_error("event " + std::to_string(event.seq) + " (" +
                             std::string(to_string(event.type())) + ") has no job id");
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

void project(SqliteDatabase& db, const Event& event, const SweepSubmitted& payload) {
  if (!event.sweep_id) {
    throw std::runtime_error("event " + std::to_string(event.seq) +
                             " (sweep_submitted) has no sweep id");
  }
  db.prepare(
        "INSERT INTO sweeps (sweep_id, name, request, created_seq, created_at) "
        "VALUES (?, ?, ?, ?, ?)")
      .bind_all(*event.sweep_id, payload.name, payload.request.dump(), event.seq, event.time)
      .run();
  auto member =
      db.prepare("INSERT OR IGNORE INTO sweep_jobs (sweep_id, job_id, position) VALUES (?, ?, ?)");
  std::int64_t position = 0;
  for (const auto& job_id : payload.job_ids) {
    member.bind_all(*event.sweep_id, job_id, position++).run();
    member.reset();
  }
}

void project(SqliteDatabase& db, const Event& event, const JobCreated& payload) {
  db.prepare(
        "INSERT INTO jobs (job_id, created_seq, created_at, updated_at, spec, canonical, seed, "
        "state, t_end, total_steps, samples_expected) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, 'queued', ?, ?, ?)")
      .bind_all(job_of(event), event.seq, event.time, event.time, payload.spec.dump(),
                payload.canonical, payload.seed, payload.t_end, payload.total_steps,
                payload.samples_expected)
      .run();
  AggregateProjection::apply_job_created(db, job_of(event), payload);
}

// A later t_end for the same trajectory: a completed job runs on from where it stopped.
void project(SqliteDatabase& db, const Event& event, const JobExtended& payload) {
  db.prepare(
        "UPDATE jobs SET spec = ?, canonical = ?, t_end = ?, total_steps = ?, "
        "samples_expected = ?, updated_at = ?, finished_at = CASE WHEN state = 'completed' "
        "THEN NULL ELSE finished_at END, state = CASE WHEN state = 'completed' THEN 'queued' "
        "ELSE state END WHERE job_id = ?")
      .bind_all(payload.spec.dump(), payload.canonical, payload.t_end, payload.total_steps,
                payload.samples_expected, event.time, job_of(event))
      .run();
  AggregateProjection::apply_job_extended(db, job_of(event), payload);
}

void project(SqliteDatabase& db, const Event& event, const JobLeased& payload) {
  if (!event.attempt) {
    throw std::runtime_error("event " + std::to_string(event.seq) + " (job_leased) has no attempt");
  }
  db.prepare(
        "UPDATE jobs SET state = 'running', attempt = ?, worker = ?, lease_expires_at = ?, "
        "updated_at = ? WHERE job_id = ?")
      .bind_all(*event.attempt, payload.worker, payload.lease_expires_at, event.time, job_of(event))
      .run();
}

void project(SqliteDatabase& db, const Event& event, const Heartbeat& payload) {
  db.prepare(
        "UPDATE jobs SET lease_expires_at = ?, progress_step = ?, progress_time = ?, "
        "updated_at = ? WHERE job_id = ?")
      .bind_all(payload.lease_expires_at, payload.step, payload.time, event.time, job_of(event))
      .run();
}

void project(SqliteDatabase& db, const Event& event, const SamplesStored& payload) {
  if (payload.count == 0) return touch(db, event);
  // The values the store parsed (live), else those of the rows or of a payload of schema
  // 5 and before (a replay).
  std::vector<Sample> loaded;
  const std::vector<Sample>* samples = &payload.samples;
  if (payload.samples.size() != payload.count) {
    loaded = stored_samples(db, job_of(event), payload.first_index, payload.count);
    samples = &loaded;
  }
  const Sample& last = samples->back();
  db.prepare(
        "UPDATE jobs SET samples_stored = ?, "
        "progress_time = CASE WHEN ? > progress_step THEN ? ELSE progress_time END, "
        "progress_step = MAX(progress_step, ?), updated_at = ? WHERE job_id = ?")
      .bind_all(last.index + 1, last.step, last.time, last.step, event.time, job_of(event))
      .run();
  mark_progress(db, event);
  AggregateProjection::apply_samples_stored(db, job_of(event), *samples);
}

void project(SqliteDatabase& db, const Event& event, const CheckpointStored& payload) {
  db.prepare(
        "INSERT INTO latest_checkpoints (job_id, step, time, samples_done, bytes, sha256, "
        "attempt, stored_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?) "
        "ON CONFLICT (job_id) DO UPDATE SET step = excluded.step, time = excluded.time, "
        "samples_done = excluded.samples_done, bytes = excluded.bytes, sha256 = excluded.sha256, "
        "attempt = excluded.attempt, stored_at = excluded.stored_at")
      .bind_all(job_of(event), payload.step, payload.time, payload.samples_done, payload.bytes,
                payload.sha256, event.attempt.value_or(0), event.time)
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
void back_to_queue(SqliteDatabase& db, const Event& event, AttemptCount count,
                   const std::optional<std::string>& reason) {
  db.prepare(
        "UPDATE jobs SET state = 'queued', worker = NULL, lease_expires_at = NULL, "
        "failed_attempts = failed_attempts + CASE ?1 WHEN 2 THEN 1 WHEN 1 THEN "
        "(progress_attempt IS NOT ?2) ELSE 0 END, last_error = COALESCE(?3, last_error), "
        "updated_at = ?4 WHERE job_id = ?5")
      .bind_all(static_cast<int>(count), event.attempt, reason, event.time, job_of(event))
      .run();
}

void project(SqliteDatabase& db, const Event& event, const LeaseReleased&) {
  back_to_queue(db, event, AttemptCount::Never, std::nullopt);
}

void project(SqliteDatabase& db, const Event& event, const LeaseExpired& payload) {
  back_to_queue(db, event, AttemptCount::UnlessProgress, payload.reason);
}

void project(SqliteDatabase& db, const Event& event, const AttemptFailed& payload) {
  back_to_queue(db, event, AttemptCount::Always, payload.reason);
}

// An operator put a failed or cancelled job back in the queue with a fresh count of
// failed attempts; the next lease resumes from its latest checkpoint.
void project(SqliteDatabase& db, const Event& event, const JobRetried&) {
  db.prepare(
        "UPDATE jobs SET state = 'queued', worker = NULL, lease_expires_at = NULL, "
        "failed_attempts = 0, finished_at = NULL, updated_at = ? WHERE job_id = ?")
      .bind_all(event.time, job_of(event))
      .run();
}

void finish(SqliteDatabase& db, const Event& event, const char* state,
            const std::optional<std::string>& reason) {
  db.prepare(
        "UPDATE jobs SET state = ?, worker = NULL, lease_expires_at = NULL, "
        "last_error = COALESCE(?, last_error), finished_at = ?, updated_at = ? WHERE job_id = ?")
      .bind_all(state, reason, event.time, event.time, job_of(event))
      .run();
}

void project(SqliteDatabase& db, const Event& event, const JobCompleted&) {
  finish(db, event, "completed", std::nullopt);
  // A run that ended once decided (end_at decided) completed with fewer samples, at the
  // step of its final checkpoint; every other at its t_end.
  db.prepare(
        "UPDATE jobs SET "
        "progress_step = CASE WHEN samples_stored < samples_expected THEN (SELECT step FROM "
        "latest_checkpoints c WHERE c.job_id = jobs.job_id) ELSE total_steps END, "
        "progress_time = CASE WHEN samples_stored < samples_expected THEN (SELECT time FROM "
        "latest_checkpoints c WHERE c.job_id = jobs.job_id) ELSE t_end END WHERE job_id = ?")
      .bind_all(job_of(event))
      .run();
}

void project(SqliteDatabase& db, const Event& event, const JobFailed& payload) {
  finish(db, event, "failed", payload.reason);
}

void project(SqliteDatabase& db, const Event& event, const JobCancelled& payload) {
  finish(db, event, "cancelled", payload.reason);
}

}  // namespace

const std::vector<std::string>& Projector::projection_tables() {
  static const std::vector<std::string> tables = [] {
    std::vector<std::string> all = {"sweeps", "sweep_jobs", "jobs", "latest_checkpoints"};
    for (const auto& table : AggregateProjection::tables()) all.push_back(table);
    return all;
  }();
  return tables;
}

void Projector::clear(SqliteDatabase& db) {
  for (const auto& table : projection_tables()) db.exec("DELETE FROM " + table);
}

void Projector::apply(SqliteDatabase& db, const Event& event) {
  const EventPayload& p = event.payload;
  switch (event.type()) {
    case EventType::SweepSubmitted:
      return project(db, event, std::get<SweepSubmitted>(p));
    case EventType::JobCreated:
      return project(db, event, std::get<JobCreated>(p));
    case EventType::JobExtended:
      return project(db, event, std::get<JobExtended>(p));
    case EventType::JobLeased:
      return project(db, event, std::get<JobLeased>(p));
    case EventType::Heartbeat:
      return project(db, event, std::get<Heartbeat>(p));
    case EventType::SamplesStored:
      return project(db, event, std::get<SamplesStored>(p));
    case EventType::CheckpointStored:
      return project(db, event, std::get<CheckpointStored>(p));
    case EventType::LeaseReleased:
      return project(db, event, std::get<LeaseReleased>(p));
    case EventType::LeaseExpired:
      return project(db, event, std::get<LeaseExpired>(p));
    case EventType::AttemptFailed:
      return project(db, event, std::get<AttemptFailed>(p));
    case EventType::JobRetried:
      return project(db, event, std::get<JobRetried>(p));
    case EventType::JobCompleted:
      return project(db, event, std::get<JobCompleted>(p));
    case EventType::JobFailed:
      return project(db, event, std::get<JobFailed>(p));
    case EventType::JobCancelled:
      return project(db, event, std::get<JobCancelled>(p));
  }
  throw std::logic_error("event " + std::to_string(event.seq) + " has no type");
}

}  // namespace shearflow
