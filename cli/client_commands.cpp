// shearflow submit / status / jobs: the client side of the server's HTTP API.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "net/http_client.hpp"
#include "progress_reporter.hpp"

namespace shearflow::cli {
namespace {

using net::HttpClient;
using net::HttpResponse;
using nlohmann::json;

struct ClientOptions {
  std::string server_url;
  std::string ca_cert_file;          // --ca-cert: PEM CAs trusted for https:// ("": the system's)
  std::string sweep_id;              // jobs --sweep
  std::string state;                 // jobs --state
  std::string sweep_file;            // submit's positional argument
  std::vector<std::string> job_ids;  // retry's positional arguments
  int seeds = 0;          // submit --seeds N: replaces the file's seed count (0: keep it)
  bool raw_json = false;  // --json: print the server's answer as it came
};

// Parses the flags the client commands share; `positional` names the one positional
// argument a command takes ("" when none).
ClientOptions parse_client_options(int argc, char** argv, const std::string& positional) {
  ClientOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("flag " + flag + " needs a value");
      return argv[++i];
    };
    if (flag == "--server")
      options.server_url = value();
    else if (flag == "--ca-cert")
      options.ca_cert_file = value();
    else if (flag == "--sweep")
      options.sweep_id = value();
    else if (flag == "--state")
      options.state = value();
    else if (flag == "--json")
      options.raw_json = true;
    else if (flag == "--seeds") {
      const std::string text = value();
      std::size_t used = 0;
      int seeds = 0;
      try {
        seeds = std::stoi(text, &used);
      } catch (const std::exception&) {
      }
      if (used != text.size() || seeds < 1) {
        throw std::invalid_argument("--seeds '" + text + "' must be a positive integer");
      }
      options.seeds = seeds;
    } else if (!flag.starts_with("-") && positional == "JOB_ID")
      options.job_ids.push_back(flag);
    else if (!flag.starts_with("-") && !positional.empty() && options.sweep_file.empty())
      options.sweep_file = flag;
    else
      throw std::invalid_argument("unknown argument '" + flag + "'");
  }
  if (options.server_url.empty()) {
    if (const char* url = std::getenv("SHEARFLOW_SERVER")) options.server_url = url;
  }
  if (options.server_url.empty()) {
    throw std::invalid_argument("--server URL is required (or set SHEARFLOW_SERVER)");
  }
  if (!positional.empty() && positional != "JOB_ID" && options.sweep_file.empty()) {
    throw std::invalid_argument(positional + " is required");
  }
  return options;
}

// The parsed JSON answer of a successful request; throws with the server's message.
json expect_json(const HttpResponse& response, const std::string& what) {
  if (!response.ok()) {
    throw std::runtime_error(what + ": server answered " + std::to_string(response.status) + ": " +
                             net::error_message(response));
  }
  auto parsed = json::parse(response.body, nullptr, false);
  if (parsed.is_discarded()) throw std::runtime_error(what + ": answer is not JSON");
  return parsed;
}

std::string text_of(const json& object, const std::string& key, const std::string& fallback = "-") {
  if (!object.is_object() || !object.contains(key) || object[key].is_null()) return fallback;
  const json& value = object[key];
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", value.get<double>());
    return buffer;
  }
  return value.dump();
}

double number_of(const json& object, const std::string& key, double fallback = 0.0) {
  if (!object.is_object() || !object.contains(key) || !object[key].is_number()) return fallback;
  return object[key].get<double>();
}

// A list from an answer that is either the list itself or {"KEY": [...]}.
json list_of(const json& answer, const std::string& key) {
  if (answer.is_array()) return answer;
  if (answer.is_object() && answer.contains(key) && answer[key].is_array()) return answer[key];
  return json::array();
}

// Prints rows as a left-aligned table with a header.
void print_table(const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) widths[c] = header[c].size();
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size() && c < widths.size(); ++c) {
      widths[c] = std::max(widths[c], row[c].size());
    }
  }
  auto print_row = [&](const std::vector<std::string>& row) {
    std::string line;
    for (std::size_t c = 0; c < widths.size(); ++c) {
      const std::string cell = c < row.size() ? row[c] : "";
      line += cell;
      if (c + 1 < widths.size()) line += std::string(widths[c] - cell.size() + 2, ' ');
    }
    std::printf("%s\n", line.c_str());
  };
  print_row(header);
  for (const auto& row : rows) print_row(row);
}

std::string percent(double done, double total) {
  if (!(total > 0.0)) return "-";
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%.0f%%", 100.0 * std::min(1.0, done / total));
  return buffer;
}

std::string short_id(const std::string& id) {
  return id.substr(0, 12);
}

// "t / t_end" of a job, from the progress fields the server reports.
std::string job_progress(const json& job) {
  const json spec = job.value("spec", json::object());
  double t_end = number_of(job, "t_end", number_of(spec, "t_end"));
  double time = number_of(job, "time");
  if (job.contains("progress") && job["progress"].is_object()) {
    time = number_of(job["progress"], "time", time);
    t_end = number_of(job["progress"], "t_end", t_end);
  }
  if (text_of(job, "state") == "completed") time = t_end;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.0f/%.0f %s", time, t_end, percent(time, t_end).c_str());
  return buffer;
}

std::string job_samples(const json& job) {
  return text_of(job, "samples_stored", "0") + "/" + text_of(job, "samples_expected", "?");
}

}  // namespace

int submit_command(int argc, char** argv) {
  const ClientOptions options = parse_client_options(argc, argv, "SWEEP.json");
  std::ifstream in(options.sweep_file);
  if (!in) throw std::invalid_argument("cannot read sweep file '" + options.sweep_file + "'");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  json sweep = json::parse(text, nullptr, false);
  if (sweep.is_discarded()) {
    throw std::invalid_argument("sweep file '" + options.sweep_file + "' is not valid JSON");
  }
  if (options.seeds > 0 && sweep.is_object()) sweep["seeds"] = options.seeds;
  const char* token = std::getenv("SHEARFLOW_ADMIN_TOKEN");
  if (!token || !*token)
    std::fprintf(stderr, "shearflow submit: warning: SHEARFLOW_ADMIN_TOKEN is not set\n");
  HttpClient client(options.server_url, token ? token : "", options.ca_cert_file);
  const json answer = expect_json(client.post_json("/api/v1/sweeps", sweep.dump()), "submit");
  if (options.raw_json) {
    std::printf("%s\n", answer.dump(2).c_str());
    return 0;
  }
  std::printf("sweep %s: %s jobs created, %s already existed\n",
              text_of(answer, "sweep_id", text_of(answer, "id")).c_str(),
              text_of(answer, "created", "0").c_str(), text_of(answer, "existing", "0").c_str());
  if (answer.contains("hint")) {
    std::string hint = text_of(answer, "hint");
    const std::string placeholder = "--server URL";
    if (const auto at = hint.find(placeholder); at != std::string::npos) {
      hint.replace(at, placeholder.size(), "--server " + options.server_url);
    }
    std::printf("%s\n", hint.c_str());
  }
  return 0;
}

int retry_command(int argc, char** argv) {
  const ClientOptions options = parse_client_options(argc, argv, "JOB_ID");
  if (options.sweep_id.empty() && options.job_ids.empty()) {
    throw std::invalid_argument("name the jobs to retry: --sweep ID or JOB_ID ...");
  }
  json request = json::object();
  if (!options.sweep_id.empty()) request["sweep"] = options.sweep_id;
  if (!options.job_ids.empty()) request["job_ids"] = options.job_ids;
  const char* token = std::getenv("SHEARFLOW_ADMIN_TOKEN");
  if (!token || !*token)
    std::fprintf(stderr, "shearflow retry: warning: SHEARFLOW_ADMIN_TOKEN is not set\n");
  HttpClient client(options.server_url, token ? token : "", options.ca_cert_file);
  const json answer = expect_json(client.post_json("/api/v1/jobs/retry", request.dump()), "retry");
  if (options.raw_json) {
    std::printf("%s\n", answer.dump(2).c_str());
    return 0;
  }
  for (const json& job_id : list_of(answer, "job_ids")) {
    std::printf("%s queued again\n", job_id.get<std::string>().c_str());
  }
  for (const json& job : list_of(answer, "skipped")) {
    std::printf("%s skipped: it is %s, not failed or cancelled\n", text_of(job, "job_id").c_str(),
                text_of(job, "state").c_str());
  }
  std::printf("%s jobs queued again, %zu skipped\n", text_of(answer, "retried", "0").c_str(),
              list_of(answer, "skipped").size());
  return 0;
}

int status_command(int argc, char** argv) {
  const ClientOptions options = parse_client_options(argc, argv, "");
  HttpClient client(options.server_url, "", options.ca_cert_file);
  const json status = expect_json(client.get("/api/v1/status"), "status");
  if (options.raw_json) {
    std::printf("%s\n", status.dump(2).c_str());
    return 0;
  }
  // Jobs by state.
  const json by_state = status.value("jobs_by_state", status.value("jobs", json::object()));
  std::string counts;
  std::int64_t total = 0;
  for (const char* state : {"queued", "running", "completed", "failed", "cancelled"}) {
    const auto count = static_cast<std::int64_t>(number_of(by_state, state));
    total += count;
    counts += std::string(counts.empty() ? "" : ", ") + std::to_string(count) + " " + state;
  }
  std::printf("%s: %lld jobs: %s\n", options.server_url.c_str(), static_cast<long long>(total),
              counts.c_str());
  if (status.contains("throughput") && status["throughput"].is_object()) {
    const json& throughput = status["throughput"];
    std::printf("throughput: %s steps/s\n", text_of(throughput, "steps_per_second").c_str());
  } else if (status.contains("steps_per_second")) {
    std::printf("throughput: %s steps/s\n", text_of(status, "steps_per_second").c_str());
  }

  const json sweeps = list_of(status, "sweeps");
  if (!sweeps.empty()) {
    std::printf("\n");
    std::vector<std::vector<std::string>> rows;
    for (const json& sweep : sweeps) {
      const json jobs = sweep.value("jobs_by_state", json::object());
      const double done = number_of(sweep, "done_steps");
      const double all = number_of(sweep, "total_steps");
      const double eta = number_of(sweep, "eta_seconds", -1.0);
      rows.push_back({short_id(text_of(sweep, "id", text_of(sweep, "sweep_id"))),
                      text_of(sweep, "name"), text_of(sweep, "jobs_total", "?"),
                      text_of(jobs, "completed", "0"), text_of(jobs, "running", "0"),
                      text_of(jobs, "queued", "0"), text_of(jobs, "failed", "0"),
                      percent(done, all), eta >= 0.0 ? worker::format_duration(eta) : "-"});
    }
    print_table({"SWEEP", "NAME", "JOBS", "DONE", "RUNNING", "QUEUED", "FAILED", "PROGRESS", "ETA"},
                rows);
  }

  std::vector<std::vector<std::string>> running;
  for (const json& job : list_of(status, "jobs")) {
    if (text_of(job, "state") != "running") continue;
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.0f", number_of(job, "steps_per_second"));
    running.push_back({short_id(text_of(job, "id", text_of(job, "job_id"))),
                       text_of(job, "attempt"), text_of(job, "worker"), job_progress(job), rate});
  }
  if (!running.empty()) {
    std::printf("\n");
    print_table({"RUNNING JOB", "ATTEMPT", "WORKER", "T/T_END", "STEPS/S"}, running);
  }
  return 0;
}

int jobs_command(int argc, char** argv) {
  const ClientOptions options = parse_client_options(argc, argv, "");
  HttpClient client(options.server_url, "", options.ca_cert_file);
  std::string path = "/api/v1/jobs";
  std::string query;
  if (!options.sweep_id.empty()) query += "sweep=" + options.sweep_id;
  if (!options.state.empty())
    query += std::string(query.empty() ? "" : "&") + "state=" + options.state;
  if (!query.empty()) path += "?" + query;
  const json answer = expect_json(client.get(path), "jobs");
  if (options.raw_json) {
    std::printf("%s\n", answer.dump(2).c_str());
    return 0;
  }
  const json jobs = list_of(answer, "jobs");
  std::vector<std::vector<std::string>> rows;
  for (const json& job : jobs) {
    const json spec = job.value("spec", json::object());
    rows.push_back({short_id(text_of(job, "id", text_of(job, "job_id"))), text_of(job, "state"),
                    text_of(spec, "phi"), text_of(spec, "u"), text_of(spec, "seed"),
                    text_of(job, "attempt"), job_progress(job), job_samples(job),
                    text_of(job, "worker")});
  }
  print_table({"JOB", "STATE", "PHI", "U", "SEED", "ATTEMPT", "T/T_END", "SAMPLES", "WORKER"},
              rows);
  std::printf("%zu jobs\n", rows.size());
  return 0;
}

}  // namespace shearflow::cli
