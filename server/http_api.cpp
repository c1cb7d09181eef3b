#include "http_api.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "aggregate_routes.hpp"
#include "api_json.hpp"
#include "configuration_route.hpp"
#include "json/spec_json.hpp"
#include "keep_alive_server.hpp"
#include "progress_meter.hpp"
#include "request_metrics.hpp"
#include "sample_upload.hpp"
#include "status_report.hpp"
#include "store.hpp"
#include "store_errors.hpp"
#include "sweep_expansion.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

constexpr const char* kJson = "application/json";
constexpr const char* kIdPattern = "([A-Za-z0-9_-]{1,64})";

// An error that already knows its HTTP status (authentication).
struct HttpError : std::runtime_error {
  HttpError(int status_code, std::string error_code, const std::string& message)
      : std::runtime_error(message), status(status_code), code(std::move(error_code)) {}
  int status;
  std::string code;
};

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), kJson);
}

void send_error(httplib::Response& res, int status, const std::string& code,
                const std::string& message) {
  send_json(res, status, json{{"error", {{"code", code}, {"message", message}}}});
}

json parse_body(const httplib::Request& req) {
  if (req.body.empty()) return json::object();
  json body;
  try {
    body = json::parse(req.body);
  } catch (const json::exception& error) {
    // The parser's message names the position and the offending token (e.g. 1e999,
    // which would be infinite).
    throw std::invalid_argument("body: not valid JSON (" + std::string(error.what()) +
                                "): " + req.body.substr(0, 100));
  }
  if (!body.is_object()) {
    throw std::invalid_argument("body: must be a JSON object, got " + body.dump().substr(0, 100));
  }
  return body;
}

std::int64_t read_attempt_value(const json& value) {
  if (!value.is_number_integer() || value.get<std::int64_t>() < 1) {
    throw std::invalid_argument("'attempt' = " + value.dump().substr(0, 60) +
                                " must be a positive integer");
  }
  return value.get<std::int64_t>();
}

std::int64_t require_attempt(const json& body) {
  if (!body.contains("attempt")) throw std::invalid_argument("'attempt' is required");
  return read_attempt_value(body.at("attempt"));
}

std::uint64_t require_count(const json& body, const std::string& key) {
  if (!body.contains(key)) throw std::invalid_argument("'" + key + "' is required");
  const json& value = body.at(key);
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_integer() && value.get<std::int64_t>() >= 0) {
    return static_cast<std::uint64_t>(value.get<std::int64_t>());
  }
  throw std::invalid_argument("'" + key + "' = " + value.dump().substr(0, 60) +
                              " must be a non-negative integer");
}

double require_number(const json& body, const std::string& key) {
  if (!body.contains(key)) throw std::invalid_argument("'" + key + "' is required");
  const json& value = body.at(key);
  if (!value.is_number() || !std::isfinite(value.get<double>())) {
    throw std::invalid_argument("'" + key + "' = " + value.dump().substr(0, 60) +
                                " must be a finite number");
  }
  return value.get<double>();
}

std::string require_string(const json& body, const std::string& key) {
  if (!body.contains(key)) throw std::invalid_argument("'" + key + "' is required");
  const json& value = body.at(key);
  if (!value.is_string()) {
    throw std::invalid_argument("'" + key + "' = " + value.dump().substr(0, 60) +
                                " must be a string");
  }
  return value.get<std::string>();
}

std::string optional_string(const json& body, const std::string& key) {
  return body.contains(key) ? require_string(body, key) : std::string();
}

// The jobs a retry names: {"sweep": ID} and/or {"job_ids": [ID, ...]}.
RetryRequest read_retry_request(const json& body) {
  RetryRequest request;
  if (body.contains("sweep")) request.sweep_id = require_string(body, "sweep");
  if (!body.contains("job_ids")) return request;
  const json& ids = body.at("job_ids");
  if (!ids.is_array()) {
    throw std::invalid_argument("'job_ids' = " + ids.dump().substr(0, 60) +
                                " must be a list of job ids");
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (!ids[i].is_string()) {
      throw std::invalid_argument("'job_ids'[" + std::to_string(i) +
                                  "] = " + ids[i].dump().substr(0, 60) + " must be a string");
    }
    request.job_ids.push_back(ids[i].get<std::string>());
  }
  return request;
}

// A non-negative integer from the query string, or `fallback` when absent.
std::int64_t query_int(const httplib::Request& req, const std::string& key, std::int64_t fallback) {
  if (!req.has_param(key.c_str())) return fallback;
  const std::string text = req.get_param_value(key.c_str());
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < 0) {
    throw std::invalid_argument("query '" + key + "' = \"" + text.substr(0, 60) +
                                "\" must be a non-negative integer");
  }
  return value;
}

// cpp-httplib serves each connection on one thread of its task queue until the client
// closes it or it idles past the keep-alive timeout: with keep-alive workers, a fixed
// pool of 8 threads (the default on 2 cores) leaves every other connection waiting.
// This queue starts a thread whenever a connection arrives and none is idle, up to
// `max_threads` (then connections wait for one); threads stay for the next connection.
class GrowingThreadPool : public httplib::TaskQueue {
 public:
  explicit GrowingThreadPool(std::size_t max_threads) : max_threads_(max_threads) {}
  ~GrowingThreadPool() override = default;

  void enqueue(std::function<void()> task) override {
    std::lock_guard lock(mutex_);
    tasks_.push_back(std::move(task));
    if (idle_ < tasks_.size() && threads_.size() < max_threads_) {
      threads_.emplace_back([this] { work(); });
    } else {
      ready_.notify_one();
    }
  }

  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    ready_.notify_all();
    for (std::thread& thread : threads_) thread.join();  // enqueue() no longer runs
  }

 private:
  void work() {
    std::unique_lock lock(mutex_);
    while (true) {
      ++idle_;
      ready_.wait(lock, [this] { return stopping_ || !tasks_.empty(); });
      --idle_;
      if (tasks_.empty()) return;  // stopping, nothing left
      std::function<void()> task = std::move(tasks_.front());
      tasks_.pop_front();
      lock.unlock();
      task();
      lock.lock();
    }
  }

  const std::size_t max_threads_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> tasks_;
  std::vector<std::thread> threads_;
  std::size_t idle_ = 0;
  bool stopping_ = false;
};

// When the request this thread serves was routed (each connection is served by one
// thread, one request at a time); read by the logger after the response.
thread_local std::optional<std::chrono::steady_clock::time_point> request_started;

// Connections served at once (one thread each); more wait to be served.
constexpr std::size_t kMaxConnectionThreads = 1024;
// Requests one keep-alive connection may carry before the server closes it (httplib's
// default is 5, which makes a busy worker reconnect every fifth request).
constexpr std::size_t kKeepAliveMaxRequests = 10000;

}  // namespace

struct HttpApi::Impl {
  Impl(Store& store_in, ProgressMeter& meter_in, TokenAuth auth_in, HttpApiOptions options_in)
      : store(store_in),
        meter(meter_in),
        auth(std::move(auth_in)),
        options(std::move(options_in)),
        owned_server(make_server(options.tls)),
        server(*owned_server),
        plain_server(dynamic_cast<KeepAliveServer*>(owned_server.get())) {}

  // An HTTPS server (TLS 1.2 or later) when `tls` is given, else plain HTTP.
  static std::unique_ptr<httplib::Server> make_server(const std::optional<TlsFiles>& tls) {
    if (!tls) return std::make_unique<KeepAliveServer>();
    auto secure = std::make_unique<httplib::SSLServer>(tls->certificate_file.c_str(),
                                                       tls->private_key_file.c_str());
    if (!secure->is_valid()) {
      throw std::runtime_error("OpenSSL refused --tls-cert '" + tls->certificate_file +
                               "' with --tls-key '" + tls->private_key_file + "'");
    }
    SSL_CTX_set_min_proto_version(secure->ssl_context(), TLS1_2_VERSION);
    return secure;
  }

  Store& store;
  ProgressMeter& meter;
  TokenAuth auth;
  HttpApiOptions options;
  std::unique_ptr<httplib::Server> owned_server;
  httplib::Server& server;        // owned_server, an httplib::SSLServer under TLS
  KeepAliveServer* plain_server;  // owned_server without TLS, else null
  std::atomic<bool> serving{false};
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> serve_returned{false};
  std::mutex responses_mutex;
  std::map<int, std::int64_t> responses;  // by status code, for /metrics
  RequestMetrics request_metrics;         // durations by route, for /metrics
  int listening_socket = -1;              // seen by the socket options hook in bind()

  using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

  // The one wrapper every route goes through: exceptions become the error shape.
  httplib::Server::Handler wrap(Handler handler) {
    return [handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
      try {
        handler(req, res);
      } catch (const HttpError& error) {
        send_error(res, error.status, error.code, error.what());
      } catch (const NotFoundError& error) {
        send_error(res, 404, "not_found", error.what());
      } catch (const ConflictError& error) {
        send_error(res, 409, error.code(), error.what());
      } catch (const LimitExceededError& error) {
        send_error(res, 413, "too_large", error.what());
      } catch (const StorageFullError& error) {
        std::fprintf(stderr, "shearflow-server: %s %s refused: %s\n", req.method.c_str(),
                     req.path.c_str(), error.what());
        res.set_header("Retry-After", "10");
        send_error(res, 503, "storage_full", error.what());
      } catch (const UnprocessableError& error) {
        send_error(res, 422, error.code(), error.what());
      } catch (const std::invalid_argument& error) {
        send_error(res, 400, "bad_request", error.what());
      } catch (const std::exception& error) {
        std::fprintf(stderr, "shearflow-server: %s %s failed: %s\n", req.method.c_str(),
                     req.path.c_str(), error.what());
        send_error(res, 500, "internal", error.what());
      } catch (...) {
        send_error(res, 500, "internal", "unknown error");
      }
    };
  }

  void require(const httplib::Request& req, TokenScope scope) const {
    std::optional<std::string_view> header;
    std::string value;
    if (req.has_header("Authorization")) {
      value = req.get_header_value("Authorization");
      header = value;
    }
    switch (auth.check(header, scope)) {
      case AuthOutcome::Allowed:
        return;
      case AuthOutcome::Missing:
        throw HttpError(401, "unauthorized", "missing 'Authorization: Bearer TOKEN' header");
      case AuthOutcome::Invalid:
        throw HttpError(401, "unauthorized", "invalid token");
      case AuthOutcome::WrongScope:
        throw HttpError(403, "forbidden",
                        std::string("this route needs the ") +
                            (scope == TokenScope::Admin ? "admin" : "worker") + " token");
    }
  }

  // Refuses a request whose size exceeds `limit` (413, naming the limit and its flag).
  static void require_within(std::size_t size, std::size_t limit, const std::string& what,
                             const std::string& flag) {
    if (size > limit) {
      throw LimitExceededError(what + " = " + std::to_string(size) + " exceeds the limit of " +
                               std::to_string(limit) + " (" + flag + ")");
    }
  }

  // With a read token set, every read of the API (not /healthz, not the static web
  // files) needs a token; checked before routing, so no handler can forget it.
  bool refuse_unauthorised_read(const httplib::Request& req, httplib::Response& res) {
    if (!auth.reads_need_token() || (req.method != "GET" && req.method != "HEAD")) return false;
    if (req.path.rfind("/api/", 0) != 0 && req.path != "/metrics") return false;
    try {
      require(req, TokenScope::Read);
      return false;
    } catch (const HttpError& error) {
      send_error(res, error.status, error.code, error.what());
      return true;
    }
  }

  void routes() {
    const std::string id = kIdPattern;
    const std::string jobs = "/api/v1/jobs/" + id;
    const std::string sweeps = "/api/v1/sweeps/" + id;

    server.Get(
        "/healthz", wrap([this](const auto&, auto& res) {
          send_json(res, 200, json{{"status", "ok"}, {"schema_version", store.schema_version()}});
        }));
    server.Get("/metrics", wrap([this](const auto&, auto& res) {
                 std::map<int, std::int64_t> counts;
                 {
                   std::lock_guard lock(responses_mutex);
                   counts = responses;
                 }
                 res.set_content(prometheus_metrics(store, meter, counts) +
                                     request_metrics.prometheus_text() +
                                     group_commit_prometheus_text(store.group_commit_stats()),
                                 "text/plain; version=0.0.4");
               }));
    server.Get("/api/v1/status", wrap([this](const auto&, auto& res) {
                 send_json(res, 200, status_report(store, meter));
               }));

    server.Post(
        "/api/v1/sweeps", wrap([this](const auto& req, auto& res) {
          require(req, TokenScope::Admin);
          const json request = parse_body(req);
          require_within(requested_job_count(request), options.limits.max_jobs_per_sweep,
                         "sweep: jobs (grid points x seeds)", "--max-jobs-per-sweep");
          const SubmitResult result = store.submit_sweep(request);
          json answer{{"sweep_id", result.sweep_id},   {"sweep_created", result.sweep_created},
                      {"created", result.created},     {"existing", result.existing},
                      {"extended", result.extended},   {"failed", result.failed},
                      {"cancelled", result.cancelled}, {"jobs", result.job_ids.size()},
                      {"job_ids", result.job_ids}};
          if (result.failed + result.cancelled > 0) {
            // Resubmitting never reruns them (the jobs exist); say what does.
            answer["hint"] = std::to_string(result.failed) + " of the sweep's jobs failed and " +
                             std::to_string(result.cancelled) +
                             " were cancelled; `shearflow retry --server URL --sweep " +
                             result.sweep_id +
                             "` puts them back in the queue, to resume from their last checkpoint";
          }
          send_json(res, result.created > 0 || result.sweep_created ? 201 : 200, answer);
        }));
    server.Get("/api/v1/sweeps", wrap([this](const auto&, auto& res) {
                 json list = json::array();
                 for (const SweepRecord& sweep : store.sweeps())
                   list.push_back(sweep_json(sweep, std::nullopt));
                 send_json(res, 200, json{{"sweeps", list}});
               }));
    server.Get(sweeps, wrap([this](const auto& req, auto& res) {
                 const SweepRecord sweep = store.sweep(req.matches[1]);
                 const auto per_job = meter.per_job(store.now());
                 double rate = 0.0;
                 if (!per_job.empty()) {
                   JobFilter filter;
                   filter.sweep_id = sweep.id;
                   filter.limit = 100000;
                   for (const JobRecord& job : store.jobs(filter)) {
                     auto found = per_job.find(job.id);
                     if (found != per_job.end()) rate += found->second;
                   }
                 }
                 send_json(res, 200, sweep_json(sweep, rate));
               }));
    server.Post(sweeps + "/cancel", wrap([this](const auto& req, auto& res) {
                  require(req, TokenScope::Admin);
                  const json body = parse_body(req);
                  const std::int64_t cancelled =
                      store.cancel_sweep(req.matches[1], optional_string(body, "reason"));
                  send_json(
                      res, 200,
                      json{{"sweep_id", std::string(req.matches[1])}, {"cancelled", cancelled}});
                }));

    server.Get("/api/v1/jobs", wrap([this](const auto& req, auto& res) {
                 JobFilter filter;
                 if (req.has_param("sweep")) filter.sweep_id = req.get_param_value("sweep");
                 if (req.has_param("state"))
                   filter.state = parse_job_state(req.get_param_value("state"));
                 filter.limit = query_int(req, "limit", 1000);
                 filter.offset = query_int(req, "offset", 0);
                 json list = json::array();
                 for (const JobRecord& job : store.jobs(filter))
                   list.push_back(job_summary_json(job));
                 send_json(res, 200, json{{"jobs", list}});
               }));
    server.Get(jobs, wrap([this](const auto& req, auto& res) {
                 send_json(res, 200, job_json(store.job(req.matches[1])));
               }));
    server.Get(
        jobs + "/events", wrap([this](const auto& req, auto& res) {
          json list = json::array();
          for (const Event& event : store.job_events(req.matches[1]))
            list.push_back(event_json(event));
          send_json(res, 200, json{{"job_id", std::string(req.matches[1])}, {"events", list}});
        }));
    server.Get(jobs + "/samples", wrap([this](const auto& req, auto& res) {
                 const auto from = static_cast<std::uint64_t>(query_int(req, "from", 0));
                 const auto to = static_cast<std::uint64_t>(query_int(req, "to", INT64_MAX));
                 const auto samples = store.job_samples(req.matches[1], from, to);
                 std::string body = "{\"job_id\":" + json(std::string(req.matches[1])).dump() +
                                    ",\"count\":" + std::to_string(samples.size()) +
                                    ",\"samples\":[";
                 for (std::size_t i = 0; i < samples.size(); ++i)
                   body += (i ? "," : "") + samples[i];
                 body += "]}";
                 res.set_content(body, kJson);
               }));
    server.Get(
        jobs + "/checkpoint", wrap([this](const auto& req, auto& res) {
          const auto bytes = store.latest_checkpoint(req.matches[1]);
          if (!bytes)
            throw NotFoundError("job '" + std::string(req.matches[1]) + "' has no checkpoint");
          res.set_content(std::string(bytes->begin(), bytes->end()), "application/octet-stream");
        }));
    server.Get(jobs + "/configuration", wrap([this](const auto& req, auto& res) {
                 send_json(res, 200, configuration_json(store, req.matches[1]));
               }));
    server.Post(
        "/api/v1/jobs/retry", wrap([this](const auto& req, auto& res) {
          require(req, TokenScope::Admin);
          const RetryResult result = store.retry_jobs(read_retry_request(parse_body(req)));
          json skipped = json::array();
          for (const RetrySkipped& job : result.skipped) {
            skipped.push_back(json{{"job_id", job.job_id}, {"state", to_string(job.state)}});
          }
          send_json(res, 200,
                    json{{"retried", result.retried.size()},
                         {"job_ids", result.retried},
                         {"skipped", skipped}});
        }));
    server.Post(jobs + "/cancel", wrap([this](const auto& req, auto& res) {
                  require(req, TokenScope::Admin);
                  const json body = parse_body(req);
                  store.cancel_job(req.matches[1], optional_string(body, "reason"));
                  send_json(res, 200,
                            json{{"job_id", std::string(req.matches[1])}, {"state", "cancelled"}});
                }));

    server.Post("/api/v1/leases", wrap([this](const auto& req, auto& res) {
                  require(req, TokenScope::Worker);
                  const json body = parse_body(req);
                  const auto lease = store.lease(require_string(body, "worker"));
                  if (!lease) {
                    res.status = 204;
                    return;
                  }
                  meter.record(lease->job_id, lease->attempt,
                               lease->checkpoint ? lease->checkpoint->step : 0,
                               lease->checkpoint ? lease->checkpoint->time : 0.0, store.now());
                  send_json(res, 200, protocol::lease_to_json(*lease));
                }));
    server.Post(jobs + "/heartbeat", wrap([this](const auto& req, auto& res) {
                  require(req, TokenScope::Worker);
                  const json body = parse_body(req);
                  const std::int64_t attempt = require_attempt(body);
                  const std::uint64_t step = require_count(body, "step");
                  const double time = require_number(body, "time");
                  const double expires = store.heartbeat(req.matches[1], attempt, step, time);
                  meter.record(req.matches[1], attempt, step, time, store.now());
                  send_json(res, 200, json{{"lease_expires_at", expires}});
                }));
    server.Post(
        jobs + "/samples", wrap([this](const auto& req, auto& res) {
          require(req, TokenScope::Worker);
          // What either reader ends with: the progress meter (the last sample's step and
          // time) and the answer.
          using Last = std::optional<std::pair<std::uint64_t, double>>;
          auto answer = [&](std::int64_t attempt, const SampleUploadResult& result, Last last) {
            if (last) meter.record(req.matches[1], attempt, last->first, last->second, store.now());
            send_json(res, 200, json{{"stored", result.stored}, {"duplicates", result.duplicates}});
          };
          // The common upload by the fast reader; anything else, bad input included, by
          // the general one, which names what is wrong.
          if (const auto upload =
                  read_sample_upload(req.body, options.limits.max_samples_per_batch)) {
            const SampleUploadResult result = store.store_samples(req.matches[1], upload->attempt,
                                                                  upload->samples, upload->texts);
            const Sample* last = upload->samples.empty() ? nullptr : &upload->samples.back();
            return answer(upload->attempt, result, last ? Last{{last->step, last->time}} : Last{});
          }
          const json body = parse_body(req);
          const std::int64_t attempt = require_attempt(body);
          if (!body.contains("samples")) throw std::invalid_argument("'samples' is required");
          if (body.at("samples").is_array()) {
            require_within(body.at("samples").size(), options.limits.max_samples_per_batch,
                           "samples: batch size", "--max-samples-per-batch");
          }
          const SampleUploadResult result =
              store.store_samples(req.matches[1], attempt, body.at("samples"));
          const json& samples = body.at("samples");
          const bool timed = !samples.empty() && samples.back().contains("step") &&
                             samples.back().contains("time");
          answer(attempt, result,
                 timed ? Last{{samples.back().at("step").get<std::uint64_t>(),
                               samples.back().at("time").get<double>()}}
                       : Last{});
        }));
    server.Put(jobs + "/checkpoint", wrap([this](const auto& req, auto& res) {
                 require(req, TokenScope::Worker);
                 if (!req.has_param("attempt"))
                   throw std::invalid_argument("query 'attempt' is required");
                 const std::int64_t attempt = query_int(req, "attempt", 0);
                 if (attempt < 1)
                   throw std::invalid_argument("query 'attempt' = 0 must be a positive integer");
                 require_within(req.body.size(), options.limits.max_checkpoint_bytes,
                                "checkpoint: bytes", "--max-checkpoint-bytes");
                 const auto* data = reinterpret_cast<const std::uint8_t*>(req.body.data());
                 const CheckpointUploadResult result = store.store_checkpoint(
                     req.matches[1], attempt, std::span<const std::uint8_t>(data, req.body.size()));
                 send_json(res, 200, json{{"stored", result.stored}, {"step", result.step}});
               }));
    server.Post(jobs + "/complete", wrap([this](const auto& req, auto& res) {
                  require(req, TokenScope::Worker);
                  store.complete(req.matches[1], require_attempt(parse_body(req)));
                  send_json(res, 200,
                            json{{"job_id", std::string(req.matches[1])}, {"state", "completed"}});
                }));
    server.Post(jobs + "/fail", wrap([this](const auto& req, auto& res) {
                  require(req, TokenScope::Worker);
                  const json body = parse_body(req);
                  const std::int64_t attempt = require_attempt(body);
                  store.fail(req.matches[1], attempt, require_string(body, "reason"));
                  send_json(res, 200,
                            json{{"job_id", std::string(req.matches[1])},
                                 {"state", to_string(store.job(req.matches[1]).state)}});
                }));
    server.Post(
        jobs + "/release", wrap([this](const auto& req, auto& res) {
          require(req, TokenScope::Worker);
          store.release(req.matches[1], require_attempt(parse_body(req)));
          send_json(res, 200, json{{"job_id", std::string(req.matches[1])}, {"state", "queued"}});
        }));

    // The spec's keys, kinds and defaults (core/spec_fields.hpp), for the dashboard's form.
    server.Get("/api/v1/spec/fields",
               wrap([](const auto&, auto& res) { send_json(res, 200, spec_fields_to_json()); }));

    // The aggregate curves and tables (aggregate_routes.hpp).
    auto aggregate = [this](const std::string& route, const httplib::Request& req,
                            httplib::Response& res) {
      const QueryParams params(req.params.begin(), req.params.end());
      const AggregateResponse answer = answer_aggregate(store, route, params);
      res.status = 200;
      res.set_content(answer.body, answer.content_type);
    };
    server.Get("/api/v1/points",
               wrap([aggregate](const auto& req, auto& res) { aggregate("points", req, res); }));
    server.Get(
        "/api/v1/(curves|tables)/([a-z_]{1,32})", wrap([aggregate](const auto& req, auto& res) {
          aggregate(std::string(req.matches[1]) + "/" + std::string(req.matches[2]), req, res);
        }));

    if (options.web_root) {
      if (!std::filesystem::is_directory(*options.web_root) ||
          !server.set_mount_point("/", *options.web_root)) {
        throw std::runtime_error("web root '" + *options.web_root + "' is not a directory");
      }
    }
    // Unknown routes and httplib's own refusals get the same error shape.
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      request_started = std::chrono::steady_clock::now();
      return refuse_unauthorised_read(req, res) ? httplib::Server::HandlerResponse::Handled
                                                : httplib::Server::HandlerResponse::Unhandled;
    });
    server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      if (res.status == 413) {
        send_error(res, 413, "too_large",
                   "request body exceeds the limit of " +
                       std::to_string(options.limits.max_body_bytes) + " bytes (--max-body-bytes)");
        return;
      }
      // The HTTP library answers 400 to a POST that has neither Content-Length nor
      // Transfer-Encoding (curl -X POST without -d): say so, rather than "no route".
      if (res.status == 400 && req.method == "POST" && !req.has_header("Content-Length") &&
          !req.has_header("Transfer-Encoding")) {
        send_error(res, 411, "length_required",
                   "POST " + req.path +
                       " has no Content-Length header: send one, with an empty body if there "
                       "is nothing to send (Content-Length: 0, e.g. curl -d '')");
        return;
      }
      const std::string code =
          res.status == 404 ? "not_found" : "http_" + std::to_string(res.status);
      send_error(res, res.status, code, "no route " + req.method + " " + req.path);
    });
    server.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
      if (request_started) {
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - *request_started)
                .count();
        request_started.reset();
        request_metrics.record(route_label(req.method, req.path, res.status), seconds);
      }
      std::lock_guard lock(responses_mutex);
      ++responses[res.status];
    });
    server.set_payload_max_length(options.limits.max_body_bytes);
    server.new_task_queue = [] { return new GrowingThreadPool(kMaxConnectionThreads); };
    server.set_keep_alive_max_count(kKeepAliveMaxRequests);
    // Under TLS a response goes out as two writes (headers, body; KeepAliveServer sends
    // one): without TCP_NODELAY the body would wait for the client's delayed ACK.
    server.set_tcp_nodelay(true);
    server.set_socket_options([this](socket_t socket) {
      // SO_REUSEADDR only: httplib's default also sets SO_REUSEPORT, with which a second
      // server on the same port starts without an error and takes part of the
      // connections (seen: four servers answering on one port).
      const int yes = 1;
      ::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
      listening_socket = socket;
    });
  }
};

HttpApi::HttpApi(Store& store, ProgressMeter& meter, TokenAuth auth, HttpApiOptions options)
    : impl_(std::make_unique<Impl>(store, meter, std::move(auth), std::move(options))) {
  impl_->routes();
}

HttpApi::~HttpApi() {
  stop();
}

// Connections that may wait to be accepted. cpp-httplib 0.11 listens with a backlog of
// 5: with hundreds of workers, connections beyond it were dropped unanswered (seen by
// shearflow-load). Listening again on the bound socket raises it (Linux).
constexpr int kListenBacklog = 1024;

int HttpApi::bind(const std::string& host, int port) {
  if (port < 0 || port > 65535) {
    throw std::invalid_argument("listen: port " + std::to_string(port) + " must lie in [0, 65535]");
  }
  int bound = port;
  if (port == 0) {
    bound = impl_->server.bind_to_any_port(host);
    if (bound <= 0) throw std::runtime_error("cannot bind " + host + " to a free port");
  } else if (!impl_->server.bind_to_port(host, port)) {
    throw std::runtime_error("cannot bind " + host + ":" + std::to_string(port) +
                             " (in use, or not an address of this machine)");
  }
  if (impl_->listening_socket >= 0) ::listen(impl_->listening_socket, kListenBacklog);
  return bound;
}

void HttpApi::serve() {
  impl_->serving = true;
  if (!impl_->stop_requested) impl_->server.listen_after_bind();
  impl_->serve_returned = true;
}

void HttpApi::stop() {
  if (!impl_) return;
  impl_->stop_requested = true;
  if (!impl_->serving) return;  // serve() will see stop_requested and return at once
  if (impl_->plain_server) impl_->plain_server->close_idle_connections();
  // httplib's stop() does nothing before its accept loop runs: repeat until serve() ends.
  while (!impl_->serve_returned) {
    impl_->server.stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace shearflow
