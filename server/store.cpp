#include "store.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "aggregate_projection.hpp"
#include "json/spec_json.hpp"
#include "migrations.hpp"
#include "projector.hpp"
#include "sample_rows.hpp"
#include "schema_migrator.hpp"
#include "sha256.hpp"
#include "simulation.hpp"
#include "store_errors.hpp"
#include "sweep_expansion.hpp"
#include "upload_checks.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxReasonLength = 2000;
constexpr std::size_t kMaxWorkerLength = 200;
// Read-only connections for the GET routes: enough for the aggregate routes of a few
// dashboards at once on a small machine; more readers wait for one to come back.
constexpr std::size_t kReaderConnections = 4;

// The bytes of the job's latest checkpoint, if it has one.
std::optional<std::vector<std::uint8_t>> latest_checkpoint_bytes(SqliteDatabase& db,
                                                                 const std::string& job_id) {
  auto row = db.prepare(
      "SELECT b.data FROM latest_checkpoints c JOIN checkpoint_blobs b ON b.sha256 = c.sha256 "
      "WHERE c.job_id = ?");
  row.bind_all(job_id);
  if (!row.step()) return std::nullopt;
  return row.column_blob(0);
}

const char* kJobColumns =
    "j.job_id, j.state, j.attempt, j.failed_attempts, j.worker, j.lease_expires_at, j.spec, "
    "j.seed, j.t_end, j.total_steps, j.samples_expected, j.samples_stored, j.progress_step, "
    "j.progress_time, j.last_error, j.created_at, j.updated_at, j.finished_at, "
    "c.step, c.time, c.samples_done, c.bytes, c.sha256, c.attempt, c.stored_at "
    "FROM jobs j LEFT JOIN latest_checkpoints c ON c.job_id = j.job_id ";

JobRecord read_job_row(const SqliteStatement& row) {
  JobRecord job;
  job.id = row.column_text(0);
  job.state = parse_job_state(row.column_text(1));
  job.attempt = row.column_int(2);
  job.failed_attempts = row.column_int(3);
  job.worker = row.column_optional_text(4);
  job.lease_expires_at = row.column_optional_double(5);
  job.spec = json::parse(row.column_text(6));
  job.seed = static_cast<std::uint64_t>(row.column_int(7));
  job.t_end = row.column_double(8);
  job.total_steps = static_cast<std::uint64_t>(row.column_int(9));
  job.samples_expected = static_cast<std::uint64_t>(row.column_int(10));
  job.samples_stored = static_cast<std::uint64_t>(row.column_int(11));
  job.progress_step = static_cast<std::uint64_t>(row.column_int(12));
  job.progress_time = row.column_double(13);
  job.last_error = row.column_optional_text(14);
  job.created_at = row.column_double(15);
  job.updated_at = row.column_double(16);
  job.finished_at = row.column_optional_double(17);
  if (!row.is_null(18)) {
    CheckpointRecord checkpoint;
    checkpoint.step = static_cast<std::uint64_t>(row.column_int(18));
    checkpoint.time = row.column_double(19);
    checkpoint.samples_done = static_cast<std::uint64_t>(row.column_int(20));
    checkpoint.bytes = static_cast<std::uint64_t>(row.column_int(21));
    checkpoint.sha256 = row.column_text(22);
    checkpoint.attempt = row.column_int(23);
    checkpoint.stored_at = row.column_double(24);
    job.checkpoint = checkpoint;
  }
  return job;
}

std::string format_time(double seconds) {
  std::ostringstream out;
  out.precision(15);
  out << seconds;
  return out.str();
}

std::string clipped(const std::string& text, std::size_t limit) {
  return text.size() <= limit ? text : text.substr(0, limit) + "...";
}

}  // namespace

double Store::wall_clock() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

Store::Store(const std::string& path, StoreOptions options, Clock clock)
    : options_(options),
      clock_(std::move(clock)),
      db_(path),
      writes_(db_),
      readers_(path, kReaderConnections, [](SqliteDatabase& reader) {
        reader.exec("PRAGMA cache_size = -65536; PRAGMA mmap_size = 1073741824");
      }) {
  if (!(options_.lease_seconds > 0.0) || !std::isfinite(options_.lease_seconds)) {
    throw std::invalid_argument("lease seconds = " + format_time(options_.lease_seconds) +
                                " must be positive");
  }
  if (options_.max_attempts < 1) {
    throw std::invalid_argument("max attempts = " + std::to_string(options_.max_attempts) +
                                " must be at least 1");
  }
  const int before = shearflow::schema_version(db_);
  migrate_schema(db_, embedded_migrations());
  // Version 2 added the aggregate projections, version 3 counts each seed once in
  // them, version 4 adds the strain of each yield run: fill them anew from the events.
  // Version 5 counts an attempt that stored something new as progress, not a failure.
  if (before >= 1 && before <= 4) rebuild_projections();
  // The aggregate routes read thousands of rows a request: keep them in memory (64 MiB
  // page cache, the file memory-mapped) rather than pread page by page.
  db_.exec("PRAGMA cache_size = -65536; PRAGMA mmap_size = 1073741824");
  // Temporary tables and indices (sorts of the aggregate queries) in memory.
  db_.exec("PRAGMA temp_store = MEMORY");
  load_running_leases();
}

void Store::load_running_leases() {
  const double now = clock_();
  auto rows = db_.prepare(
      "SELECT job_id, attempt, worker, spec, total_steps FROM jobs WHERE state = 'running'");
  while (rows.step()) {
    HeldLease lease;
    lease.attempt = rows.column_int(1);
    lease.worker = rows.column_optional_text(2).value_or("");
    lease.expires_at = now + options_.lease_seconds;
    lease.spec =
        std::make_shared<const ExperimentSpec>(spec_from_json(json::parse(rows.column_text(3))));
    lease.total_steps = static_cast<std::uint64_t>(rows.column_int(4));
    leases_.grant(rows.column_text(0), std::move(lease));
  }
}

int Store::schema_version() {
  auto reader = readers_.borrow();
  return shearflow::schema_version(reader.db());
}

// ---------------------------------------------------------------------------------
// Event log

namespace {

Event read_event(SqliteDatabase& db, std::int64_t seq) {
  auto row = db.prepare(
      "SELECT seq, time, type, sweep_id, job_id, attempt, payload FROM events WHERE seq = ?");
  row.bind_all(seq);
  if (!row.step()) throw std::runtime_error("event " + std::to_string(seq) + " vanished");
  Event event;
  event.seq = row.column_int(0);
  event.time = row.column_double(1);
  event.sweep_id = row.column_optional_text(3);
  event.job_id = row.column_optional_text(4);
  if (!row.is_null(5)) event.attempt = row.column_int(5);
  try {
    event.payload =
        payload_from_json(parse_event_type(row.column_text(2)), json::parse(row.column_text(6)));
  } catch (const std::exception& error) {
    throw std::runtime_error("event " + std::to_string(seq) + ": " + error.what());
  }
  return event;
}

std::optional<JobRecord> find_job(SqliteDatabase& db, const std::string& job_id) {
  auto row = db.prepare(std::string("SELECT ") + kJobColumns + "WHERE j.job_id = ?");
  row.bind_all(job_id);
  if (!row.step()) return std::nullopt;
  return read_job_row(row);
}

JobRecord require_job(SqliteDatabase& db, const std::string& job_id) {
  auto job = find_job(db, job_id);
  if (!job) throw NotFoundError("job '" + job_id + "' does not exist");
  return *job;
}

}  // namespace

std::int64_t Store::append(EventDraft draft, double time) {
  Event event;
  event.time = time;
  event.sweep_id = std::move(draft.sweep_id);
  event.job_id = std::move(draft.job_id);
  event.attempt = draft.attempt;
  event.payload = std::move(draft.payload);
  db_.prepare(
         "INSERT INTO events (time, type, sweep_id, job_id, attempt, payload) "
         "VALUES (?, ?, ?, ?, ?, ?)")
      .bind_all(time, to_string(event.type()), event.sweep_id, event.job_id, event.attempt,
                payload_to_json(event.payload).dump())
      .run();
  event.seq = db_.last_insert_rowid();
  // Apply the event as a replay will read it back: the payload's text round-trips
  // (nlohmann::json writes each double in the shortest form that parses to it), and so
  // do the samples rows a samples_stored event names.
  Projector::apply(db_, event);
  return event.seq;
}

std::int64_t Store::rebuild_projections() {
  return writes_.run([&]() -> std::int64_t {
    Projector::clear(db_);
    auto rows = db_.prepare("SELECT seq FROM events ORDER BY seq");
    std::vector<std::int64_t> seqs;
    while (rows.step()) seqs.push_back(rows.column_int(0));
    for (std::int64_t seq : seqs) Projector::apply(db_, read_event(db_, seq));
    return static_cast<std::int64_t>(seqs.size());
  });
}

std::string Store::projection_dump() {
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  static const std::vector<std::pair<std::string, std::string>> order = [] {
    std::vector<std::pair<std::string, std::string>> all = {{"sweeps", "sweep_id"},
                                                            {"sweep_jobs", "sweep_id, job_id"},
                                                            {"jobs", "job_id"},
                                                            {"samples", "job_id, sample_index"},
                                                            {"latest_checkpoints", "job_id"}};
    for (const auto& entry : AggregateProjection::dump_order()) all.push_back(entry);
    return all;
  }();
  std::string dump;
  for (const auto& [table, key] : order) {
    dump += "[" + table + "]\n";
    auto rows = db.prepare("SELECT * FROM " + table + " ORDER BY " + key);
    while (rows.step()) {
      for (int column = 0; column < rows.column_count(); ++column) {
        if (column) dump += '|';
        dump += rows.column_dump(column);
      }
      dump += "\n";
    }
  }
  return dump;
}

// ---------------------------------------------------------------------------------
// Lookups used by commands (inside a GroupCommit batch)

Store::LeasedJob Store::require_current_lease(const std::string& job_id, std::int64_t attempt,
                                              double now) {
  const auto held = leases_.find(job_id);
  if (!held || held->attempt != attempt || held->expires_at <= now) {
    refuse_lease(db_, job_id, attempt, now);
  }
  auto row = db_.prepare(
      "SELECT state, attempt, total_steps, samples_expected, samples_stored FROM jobs "
      "WHERE job_id = ?");
  row.bind_all(job_id);
  if (!row.step() || row.column_text(0) != "running" || row.column_int(1) != attempt) {
    row.reset();
    refuse_lease(db_, job_id, attempt, now);
  }
  LeasedJob job;
  job.total_steps = static_cast<std::uint64_t>(row.column_int(2));
  job.samples_expected = static_cast<std::uint64_t>(row.column_int(3));
  job.samples_stored = static_cast<std::uint64_t>(row.column_int(4));
  job.spec = held->spec;
  return job;
}

void Store::refuse_lease(SqliteDatabase& db, const std::string& job_id, std::int64_t attempt,
                         double now) {
  const JobRecord job = require_job(db, job_id);
  if (attempt != job.attempt) {
    throw ConflictError("stale_attempt", "job " + job_id + ": attempt " + std::to_string(attempt) +
                                             " is stale; the current attempt is " +
                                             std::to_string(job.attempt));
  }
  if (job.state != JobState::Running) {
    throw ConflictError("not_running", "job " + job_id + " is " + to_string(job.state) +
                                           ", not running under attempt " +
                                           std::to_string(attempt));
  }
  const auto held = leases_.find(job_id);
  const double expired_at =
      held && held->attempt == attempt ? held->expires_at : job.lease_expires_at.value_or(now);
  if (expired_at <= now || !held) {
    // Without a lease in memory the job is being put back in the queue (its expiry
    // or end is committing): its lease is over either way.
    throw ConflictError("lease_expired", "job " + job_id + ": the lease of attempt " +
                                             std::to_string(attempt) + " expired at " +
                                             format_time(std::min(expired_at, now)));
  }
  throw ConflictError("not_running", "job " + job_id + " is ending: attempt " +
                                         std::to_string(attempt) + " holds no lease");
}

void Store::end_lease(const std::string& job_id) {
  auto held = leases_.remove(job_id);
  if (!held) return;
  GroupCommit::on_outcome(nullptr, [this, job_id, lease = std::move(*held)]() mutable {
    leases_.grant(job_id, std::move(lease));
  });
}

void Store::add_held_lease(JobRecord& job) const {
  if (job.state != JobState::Running) return;
  const auto held = leases_.find(job.id);
  if (!held || held->attempt != job.attempt) return;
  job.lease_expires_at = held->expires_at;
  if (held->progress_step > job.progress_step) {
    job.progress_step = held->progress_step;
    job.progress_time = held->progress_time;
  }
}

void Store::give_up_if_exhausted(const std::string& job_id, const std::string& last_reason,
                                 double now) {
  // The projector has just applied the attempt's end and counted it (or not: an attempt
  // that stored new samples or a checkpoint is progress, not a failure).
  const JobRecord job = require_job(db_, job_id);
  if (job.failed_attempts < options_.max_attempts) return;
  append({std::nullopt, job.id, job.attempt,
          JobFailed{"gave up after " + std::to_string(job.failed_attempts) +
                    " failed attempts without progress (max attempts " +
                    std::to_string(options_.max_attempts) + "); last: " + last_reason}},
         now);
}

void Store::drop_unreferenced_blobs() {
  db_.exec(
      "DELETE FROM checkpoint_blobs WHERE sha256 NOT IN "
      "(SELECT sha256 FROM latest_checkpoints)");
}

// ---------------------------------------------------------------------------------
// Commands

SubmitResult Store::submit_sweep(const json& request) {
  const ExpandedSweep sweep = expand_sweep(request);  // validation before any write
  return writes_.run([&]() -> SubmitResult {
    const double now = clock_();
    SubmitResult result;
    result.sweep_id = sweep.id;
    auto existing = db_.prepare("SELECT spec, t_end, state FROM jobs WHERE job_id = ?");
    std::vector<const SweepJob*> new_jobs;
    std::vector<const SweepJob*> extended_jobs;
    for (const SweepJob& job : sweep.jobs) {
      result.job_ids.push_back(job.id);
      existing.bind_all(job.id);
      if (existing.step()) {
        const ExperimentSpec stored = spec_from_json(json::parse(existing.column_text(0)));
        if (canonical_trajectory(stored) != job.trajectory) {
          throw std::runtime_error("job id collision: " + job.id + " names two different specs");
        }
        // A later t_end continues the stored trajectory; an earlier one is already covered.
        if (job.spec.t_end > existing.column_double(1)) extended_jobs.push_back(&job);
        ++result.existing;
        const JobState state = parse_job_state(existing.column_text(2));
        if (state == JobState::Failed) ++result.failed;
        if (state == JobState::Cancelled) ++result.cancelled;
      } else {
        new_jobs.push_back(&job);
      }
      existing.reset();
    }
    result.created = static_cast<std::int64_t>(new_jobs.size());
    result.extended = static_cast<std::int64_t>(extended_jobs.size());

    auto known = db_.prepare("SELECT 1 FROM sweeps WHERE sweep_id = ?");
    known.bind_all(sweep.id);
    if (!known.step()) {
      result.sweep_created = true;
      append({sweep.id, std::nullopt, std::nullopt,
              SweepSubmitted{sweep.name, sweep.request, result.job_ids}},
             now);
    }
    for (const SweepJob* job : new_jobs) {
      append({sweep.id, job->id, std::nullopt,
              JobCreated{spec_to_json(job->spec), job->canonical, job->spec.seed, job->spec.t_end,
                         job->spec.total_steps(),
                         job->spec.total_steps() / job->spec.steps_per_sample()}},
             now);
    }
    for (const SweepJob* job : extended_jobs) {
      // A running job's lease now reaches the later t_end.
      GroupCommit::on_outcome(
          [this, job_id = job->id, total = job->spec.total_steps()] {
            leases_.visit(job_id, [&](HeldLease* lease) {
              if (lease) lease->total_steps = total;
            });
          },
          nullptr);
      append({sweep.id, job->id, std::nullopt,
              JobExtended{spec_to_json(job->spec), job->canonical, job->spec.t_end,
                          job->spec.total_steps(),
                          job->spec.total_steps() / job->spec.steps_per_sample()}},
             now);
    }
    return result;
  });
}

std::int64_t Store::expire_leases() {
  return writes_.run([&] { return expire_leases_locked(clock_()); });
}

std::int64_t Store::expire_leases_locked(double now) {
  // Taken from the table at once, so that no heartbeat extends a lease whose expiry is
  // being committed; given back if this command is undone.
  auto expired = leases_.take_expired(now);
  if (expired.empty()) return 0;
  GroupCommit::on_outcome(nullptr, [this, expired]() {
    for (const auto& [job_id, lease] : expired) leases_.grant(job_id, lease);
  });
  auto current = db_.prepare("SELECT state, attempt FROM jobs WHERE job_id = ?");
  std::int64_t count = 0;
  for (const auto& [job_id, lease] : expired) {
    current.bind_all(job_id);
    const bool running = current.step() && current.column_text(0) == "running" &&
                         current.column_int(1) == lease.attempt;
    current.reset();
    if (!running) continue;
    const std::string reason = "lease of attempt " + std::to_string(lease.attempt) + " (worker " +
                               (lease.worker.empty() ? "?" : lease.worker) + ") expired at " +
                               format_time(lease.expires_at);
    append({std::nullopt, job_id, lease.attempt, LeaseExpired{reason}}, now);
    give_up_if_exhausted(job_id, reason, now);
    ++count;
  }
  return count;
}

std::optional<LeaseGrant> Store::lease(const std::string& worker) {
  if (worker.empty() || worker.size() > kMaxWorkerLength) {
    throw std::invalid_argument("lease: 'worker' = \"" + clipped(worker, 60) +
                                "\" must be a non-empty string of at most 200 characters");
  }
  return writes_.run([&]() -> std::optional<LeaseGrant> {
    const double now = clock_();
    expire_leases_locked(now);
    auto next =
        db_.prepare("SELECT job_id FROM jobs WHERE state = 'queued' ORDER BY created_seq LIMIT 1");
    if (!next.step()) {
      return std::nullopt;
    }
    const std::string job_id = next.column_text(0);
    JobRecord job = require_job(db_, job_id);
    LeaseGrant grant;
    grant.job_id = job_id;
    grant.attempt = job.attempt + 1;
    grant.lease_seconds = options_.lease_seconds;
    grant.lease_expires_at = now + options_.lease_seconds;
    append({std::nullopt, job_id, grant.attempt, JobLeased{worker, grant.lease_expires_at}}, now);
    HeldLease held;
    held.attempt = grant.attempt;
    held.worker = worker;
    held.expires_at = grant.lease_expires_at;
    held.total_steps = job.total_steps;
    held.spec = std::make_shared<const ExperimentSpec>(spec_from_json(job.spec));
    GroupCommit::on_outcome(
        [this, job_id, held = std::move(held)]() mutable {
          leases_.grant(job_id, std::move(held));
        },
        nullptr);
    grant.spec = job.spec;
    grant.samples_stored = job.samples_stored;
    grant.checkpoint = job.checkpoint;
    return grant;
  });
}

double Store::heartbeat(const std::string& job_id, std::int64_t attempt, std::uint64_t step,
                        double time) {
  if (!std::isfinite(time) || time < 0.0) {
    throw std::invalid_argument("heartbeat: 'time' = " + format_time(time) +
                                " must be a finite non-negative number");
  }
  // In memory only (docs/PROTOCOL.md): the extension needs no event, since a restart
  // grants every running job a fresh full lease.
  const double now = clock_();
  const double expires = now + options_.lease_seconds;
  const bool extended = leases_.visit(job_id, [&](HeldLease* lease) {
    if (!lease || lease->attempt != attempt || lease->expires_at <= now) return false;
    if (step > lease->total_steps) {
      throw std::invalid_argument("heartbeat: 'step' = " + std::to_string(step) +
                                  " exceeds the job's " + std::to_string(lease->total_steps) +
                                  " steps");
    }
    lease->expires_at = expires;
    lease->progress_step = step;
    lease->progress_time = time;
    return true;
  });
  if (!extended) {
    auto reader = readers_.borrow();
    refuse_lease(reader.db(), job_id, attempt, now);
  }
  return expires;
}

SampleUploadResult Store::store_samples(const std::string& job_id, std::int64_t attempt,
                                        const json& samples) {
  if (!samples.is_array()) {
    throw std::invalid_argument("samples: 'samples' = " + clipped(samples.dump(), 100) +
                                " must be a list of samples");
  }
  std::vector<Sample> parsed;
  parsed.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    try {
      parsed.push_back(sample_from_json(samples[i]));
    } catch (const std::exception& error) {
      throw std::invalid_argument("samples[" + std::to_string(i) + "]: " + error.what());
    }
  }
  // The rows' texts here, on the caller's thread: the writer, the one serial stage, only
  // copies them.
  std::vector<std::string> texts;
  texts.reserve(parsed.size());
  for (const Sample& sample : parsed) texts.push_back(sample_row_text(sample));
  return store_samples(job_id, attempt, parsed, texts);
}

SampleUploadResult Store::store_samples(const std::string& job_id, std::int64_t attempt,
                                        const std::vector<Sample>& parsed,
                                        const std::vector<std::string>& texts) {
  if (texts.size() != parsed.size()) {
    throw std::logic_error("store_samples: " + std::to_string(texts.size()) + " texts for " +
                           std::to_string(parsed.size()) + " samples");
  }
  return writes_.run([&]() -> SampleUploadResult {
    const double now = clock_();
    const LeasedJob job = require_current_lease(job_id, attempt, now);
    const ExperimentSpec& job_spec = *job.spec;
    SampleUploadResult result;
    std::uint64_t next = job.samples_stored;
    SamplesStored fresh{job.samples_stored, 0, {}};
    std::vector<std::string_view> fresh_texts;
    for (std::size_t i = 0; i < parsed.size(); ++i) {
      const std::uint64_t index = parsed[i].index;
      if (i > 0 && index <= parsed[i - 1].index) {
        throw UnprocessableError("sample_out_of_order",
                                 "samples[" + std::to_string(i) +
                                     "].index = " + std::to_string(index) +
                                     " does not come after samples[" + std::to_string(i - 1) +
                                     "].index = " + std::to_string(parsed[i - 1].index));
      }
      if (index < next) {
        ++result.duplicates;
        continue;
      }
      if (index >= job.samples_expected) {
        throw UnprocessableError(
            "sample_out_of_range",
            "samples[" + std::to_string(i) + "].index = " + std::to_string(index) +
                " is beyond the job's " + std::to_string(job.samples_expected) + " samples");
      }
      if (index != next) {
        throw UnprocessableError(
            "sample_gap", "samples[" + std::to_string(i) + "].index = " + std::to_string(index) +
                              " leaves a gap: the next index expected is " + std::to_string(next));
      }
      check_sample_fits_job(parsed[i], job_spec, i);
      fresh.samples.push_back(parsed[i]);  // a copy: the command may run again
      fresh_texts.push_back(texts[i]);
      ++next;
    }
    fresh.count = fresh.samples.size();
    result.stored = static_cast<std::int64_t>(fresh.count);
    if (fresh.count > 0) {
      // The bytes once, in their rows; the event names them and hands the parsed values
      // to the projector.
      insert_sample_rows(db_, job_id, fresh.samples, fresh_texts);
      append({std::nullopt, job_id, attempt, std::move(fresh)}, now);
    }
    return result;
  });
}

CheckpointUploadResult Store::store_checkpoint(const std::string& job_id, std::int64_t attempt,
                                               std::span<const std::uint8_t> bytes) {
  CheckpointInfo info;
  try {
    info = inspect_checkpoint(bytes);
  } catch (const std::exception& error) {
    throw UnprocessableError("bad_checkpoint", std::string("checkpoint: ") + error.what());
  }
  check_checkpoint_decodes(bytes);
  return writes_.run([&]() -> CheckpointUploadResult {
    const double now = clock_();
    const LeasedJob leased = require_current_lease(job_id, attempt, now);
    const ExperimentSpec& job_spec = *leased.spec;
    const JobRecord job = require_job(db_, job_id);
    if (!same_trajectory(info.spec, job_spec)) {
      throw UnprocessableError("checkpoint_mismatch",
                               "checkpoint: its spec " + canonical_spec(info.spec) +
                                   " is not job " + job_id + "'s trajectory");
    }
    if (info.step > job.total_steps) {
      throw UnprocessableError("checkpoint_mismatch",
                               "checkpoint: step " + std::to_string(info.step) +
                                   " is beyond the job's " + std::to_string(job.total_steps) +
                                   " steps");
    }
    if (info.samples_done > job.samples_stored) {
      throw ConflictError("samples_missing",
                          "checkpoint: it follows " + std::to_string(info.samples_done) +
                              " samples but only " + std::to_string(job.samples_stored) +
                              " are stored; upload the samples first");
    }
    if (job.checkpoint && info.step <= job.checkpoint->step) {
      return {false, job.checkpoint->step};
    }
    const std::string digest = sha256_hex(bytes);
    db_.prepare("INSERT OR IGNORE INTO checkpoint_blobs (sha256, data) VALUES (?, ?)")
        .bind(1, digest)
        .bind_blob(2, bytes)
        .run();
    append({std::nullopt, job_id, attempt,
            CheckpointStored{info.step, info.time, info.samples_done, bytes.size(), digest}},
           now);
    drop_unreferenced_blobs();
    return {true, info.step};
  });
}

void Store::complete(const std::string& job_id, std::int64_t attempt) {
  return writes_.run([&] {
    const double now = clock_();
    const LeasedJob job = require_current_lease(job_id, attempt, now);
    if (job.samples_stored < job.samples_expected && extended_during_lease(job_id)) {
      // The worker reached the t_end of its lease, but the job now runs to a later one:
      // it goes back to the queue and continues from its latest checkpoint.
      end_lease(job_id);
      append({std::nullopt, job_id, attempt, LeaseReleased{true}}, now);
      return;
    }
    if (job.samples_stored != job.samples_expected && !ended_decided(job_id, job.samples_stored)) {
      throw ConflictError("samples_missing", "job " + job_id + " has " +
                                                 std::to_string(job.samples_stored) + " of " +
                                                 std::to_string(job.samples_expected) +
                                                 " samples; upload the rest before completing");
    }
    end_lease(job_id);
    append({std::nullopt, job_id, attempt, JobCompleted{}}, now);
  });
}

bool Store::ended_decided(const std::string& job_id, std::uint64_t samples_stored) {
  const auto bytes = latest_checkpoint_bytes(db_, job_id);
  if (!bytes) return false;
  const CheckpointInfo info = inspect_checkpoint(*bytes);
  return info.decision != RunDecision::Open && info.samples_done == samples_stored;
}

bool Store::extended_during_lease(const std::string& job_id) {
  auto row = db_.prepare(
      "SELECT MAX(CASE WHEN type = 'job_extended' THEN seq END) > "
      "MAX(CASE WHEN type = 'job_leased' THEN seq END) FROM events WHERE job_id = ?");
  row.bind_all(job_id);
  return row.step() && row.column_int(0) == 1;
}

void Store::fail(const std::string& job_id, std::int64_t attempt, const std::string& reason) {
  if (reason.empty()) throw std::invalid_argument("fail: 'reason' must be a non-empty string");
  const std::string stated = clipped(reason, kMaxReasonLength);
  return writes_.run([&] {
    const double now = clock_();
    require_current_lease(job_id, attempt, now);
    end_lease(job_id);
    append({std::nullopt, job_id, attempt, AttemptFailed{stated}}, now);
    give_up_if_exhausted(job_id, stated, now);
  });
}

void Store::release(const std::string& job_id, std::int64_t attempt) {
  return writes_.run([&] {
    const double now = clock_();
    require_current_lease(job_id, attempt, now);
    end_lease(job_id);
    append({std::nullopt, job_id, attempt, LeaseReleased{}}, now);
  });
}

void Store::cancel_job(const std::string& job_id, const std::string& reason) {
  return writes_.run([&] {
    const double now = clock_();
    const JobRecord job = require_job(db_, job_id);
    if (is_terminal(job.state)) {
      throw ConflictError("finished", "job " + job_id + " is already " + to_string(job.state));
    }
    end_lease(job_id);
    append({std::nullopt, job_id, job.attempt,
            JobCancelled{clipped(reason.empty() ? "cancelled" : reason, kMaxReasonLength)}},
           now);
  });
}

std::int64_t Store::cancel_sweep(const std::string& sweep_id, const std::string& reason) {
  return writes_.run([&]() -> std::int64_t {
    const double now = clock_();
    auto known = db_.prepare("SELECT 1 FROM sweeps WHERE sweep_id = ?");
    known.bind_all(sweep_id);
    if (!known.step()) throw NotFoundError("sweep '" + sweep_id + "' does not exist");
    auto rows = db_.prepare(
        "SELECT j.job_id, j.attempt FROM sweep_jobs s JOIN jobs j ON j.job_id = s.job_id "
        "WHERE s.sweep_id = ? AND j.state IN ('queued', 'running') ORDER BY s.position");
    rows.bind_all(sweep_id);
    std::vector<std::pair<std::string, std::int64_t>> open;
    while (rows.step()) open.emplace_back(rows.column_text(0), rows.column_int(1));
    const std::string stated =
        clipped(reason.empty() ? "sweep " + sweep_id + " cancelled" : reason, kMaxReasonLength);
    for (const auto& [job_id, attempt] : open) {
      end_lease(job_id);
      append({sweep_id, job_id, attempt, JobCancelled{stated}}, now);
    }
    return static_cast<std::int64_t>(open.size());
  });
}

RetryResult Store::retry_jobs(const RetryRequest& request) {
  if (!request.sweep_id && request.job_ids.empty()) {
    throw std::invalid_argument("retry: name a 'sweep' or a non-empty list of 'job_ids'");
  }
  return writes_.run([&]() -> RetryResult {
    const double now = clock_();
    std::vector<std::string> named;
    if (request.sweep_id) {
      auto known = db_.prepare("SELECT 1 FROM sweeps WHERE sweep_id = ?");
      known.bind_all(*request.sweep_id);
      if (!known.step()) throw NotFoundError("sweep '" + *request.sweep_id + "' does not exist");
      auto rows = db_.prepare("SELECT job_id FROM sweep_jobs WHERE sweep_id = ? ORDER BY position");
      rows.bind_all(*request.sweep_id);
      while (rows.step()) named.push_back(rows.column_text(0));
    }
    named.insert(named.end(), request.job_ids.begin(), request.job_ids.end());
    std::vector<JobRecord> jobs;
    std::vector<std::string> seen;
    for (const std::string& job_id : named) {
      if (std::find(seen.begin(), seen.end(), job_id) != seen.end()) continue;
      seen.push_back(job_id);
      jobs.push_back(require_job(db_, job_id));  // all ids checked before the first write
    }
    RetryResult result;
    for (const JobRecord& job : jobs) {
      if (job.state != JobState::Failed && job.state != JobState::Cancelled) {
        result.skipped.push_back({job.id, job.state});
        continue;
      }
      append({request.sweep_id, job.id, job.attempt,
              JobRetried{to_string(job.state), job.failed_attempts}},
             now);
      result.retried.push_back(job.id);
    }
    return result;
  });
}

// ---------------------------------------------------------------------------------
// Reads

namespace {

const char* kSweepStats =
    "SELECT j.state, COUNT(*), SUM(j.total_steps), "
    "SUM(CASE WHEN j.state IN ('queued', 'running') "
    "    THEN j.total_steps - MIN(j.progress_step, j.total_steps) ELSE 0 END), "
    "SUM(CASE WHEN j.state = 'completed' THEN j.total_steps "
    "    ELSE MIN(j.progress_step, j.total_steps) END) "
    "FROM sweep_jobs s JOIN jobs j ON j.job_id = s.job_id WHERE s.sweep_id = ? GROUP BY j.state";

}  // namespace

std::vector<SweepRecord> Store::sweeps() {
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  std::vector<SweepRecord> result;
  auto rows =
      db.prepare("SELECT sweep_id, name, request, created_at FROM sweeps ORDER BY created_seq");
  while (rows.step()) {
    SweepRecord sweep;
    sweep.id = rows.column_text(0);
    sweep.name = rows.column_text(1);
    sweep.request = json::parse(rows.column_text(2));
    sweep.created_at = rows.column_double(3);
    result.push_back(std::move(sweep));
  }
  auto stats = db.prepare(kSweepStats);
  for (SweepRecord& sweep : result) {
    for (JobState state : all_job_states()) sweep.jobs_by_state[to_string(state)] = 0;
    stats.bind_all(sweep.id);
    while (stats.step()) {
      sweep.jobs_by_state[stats.column_text(0)] = stats.column_int(1);
      sweep.jobs_total += stats.column_int(1);
      sweep.total_steps += static_cast<std::uint64_t>(stats.column_int(2));
      sweep.remaining_steps += static_cast<std::uint64_t>(stats.column_int(3));
      sweep.done_steps += static_cast<std::uint64_t>(stats.column_int(4));
    }
    stats.reset();
  }
  return result;
}

SweepRecord Store::sweep(const std::string& sweep_id) {
  for (SweepRecord& sweep : sweeps()) {
    if (sweep.id == sweep_id) return sweep;
  }
  throw NotFoundError("sweep '" + sweep_id + "' does not exist");
}

std::vector<JobRecord> Store::jobs(const JobFilter& filter) {
  if (filter.limit < 1 || filter.limit > 100000) {
    throw std::invalid_argument("limit = " + std::to_string(filter.limit) +
                                " must lie in [1, 100000]");
  }
  if (filter.offset < 0) {
    throw std::invalid_argument("offset = " + std::to_string(filter.offset) +
                                " must be non-negative");
  }
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  std::string sql = std::string("SELECT ") + kJobColumns;
  if (filter.sweep_id) sql += "JOIN sweep_jobs s ON s.job_id = j.job_id AND s.sweep_id = ?1 ";
  sql += "WHERE (?2 IS NULL OR j.state = ?2) ";
  sql += filter.sweep_id ? "ORDER BY s.position " : "ORDER BY j.created_seq ";
  sql += "LIMIT ?3 OFFSET ?4";
  auto rows = db.prepare(sql);
  if (filter.sweep_id) rows.bind(1, *filter.sweep_id);
  rows.bind(2, filter.state ? std::optional(to_string(*filter.state)) : std::nullopt);
  rows.bind(3, filter.limit);
  rows.bind(4, filter.offset);
  std::vector<JobRecord> result;
  while (rows.step()) {
    result.push_back(read_job_row(rows));
    add_held_lease(result.back());
  }
  return result;
}

JobRecord Store::job(const std::string& job_id) {
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  JobRecord job = require_job(db, job_id);
  add_held_lease(job);
  auto rows = db.prepare(
      "SELECT s.sweep_id FROM sweep_jobs s JOIN sweeps w ON w.sweep_id = s.sweep_id "
      "WHERE s.job_id = ? ORDER BY w.created_seq");
  rows.bind_all(job_id);
  while (rows.step()) job.sweep_ids.push_back(rows.column_text(0));
  return job;
}

std::vector<Event> Store::job_events(const std::string& job_id) {
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  require_job(db, job_id);
  auto rows = db.prepare("SELECT seq FROM events WHERE job_id = ? ORDER BY seq");
  rows.bind_all(job_id);
  std::vector<std::int64_t> seqs;
  while (rows.step()) seqs.push_back(rows.column_int(0));
  std::vector<Event> events;
  for (std::int64_t seq : seqs) events.push_back(read_event(db, seq));
  return events;
}

std::vector<std::string> Store::job_samples(const std::string& job_id, std::uint64_t from,
                                            std::uint64_t to) {
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  require_job(db, job_id);
  auto rows = db.prepare(
      "SELECT data FROM samples WHERE job_id = ? AND sample_index >= ? AND sample_index < ? "
      "ORDER BY sample_index");
  rows.bind_all(job_id, static_cast<std::int64_t>(std::min<std::uint64_t>(from, INT64_MAX)),
                static_cast<std::int64_t>(std::min<std::uint64_t>(to, INT64_MAX)));
  std::vector<std::string> samples;
  while (rows.step()) samples.push_back(rows.column_text(0));
  return samples;
}

std::optional<std::vector<std::uint8_t>> Store::latest_checkpoint(const std::string& job_id) {
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  require_job(db, job_id);
  return latest_checkpoint_bytes(db, job_id);
}

std::map<std::string, std::int64_t> Store::jobs_by_state() {
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  std::map<std::string, std::int64_t> counts;
  for (JobState state : all_job_states()) counts[to_string(state)] = 0;
  auto rows = db.prepare("SELECT state, COUNT(*) FROM jobs GROUP BY state");
  while (rows.step()) counts[rows.column_text(0)] = rows.column_int(1);
  return counts;
}

StoreCounters Store::counters() {
  auto reader = readers_.borrow();
  SqliteDatabase& db = reader.db();
  StoreCounters counters;
  counters.events = db.query_int("SELECT COALESCE(MAX(seq), 0) FROM events");
  counters.sweeps = db.query_int("SELECT COUNT(*) FROM sweeps");
  counters.samples = db.query_int("SELECT COUNT(*) FROM samples");
  counters.leases_granted = db.query_int("SELECT COUNT(*) FROM events WHERE type = 'job_leased'");
  counters.leases_expired =
      db.query_int("SELECT COUNT(*) FROM events WHERE type = 'lease_expired'");
  counters.checkpoint_bytes =
      db.query_int("SELECT COALESCE(SUM(bytes), 0) FROM latest_checkpoints");
  return counters;
}

}  // namespace shearflow
