// shearflow table: the server's aggregate tables (docs/API.md, "Aggregates") as text or CSV.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "net/http_client.hpp"

namespace shearflow::cli {
namespace {

// Each table's route under /api/v1/ (the Couette profiles are a curve, in long form).
const std::map<std::string, std::string> kTables = {
    {"tl", "tables/tl"},
    {"tl_phi", "tables/tl_phi"},
    {"tl_bn", "tables/tl_bn"},
    {"stress", "tables/stress"},
    {"delta_t", "tables/delta_t"},
    {"ts", "tables/ts"},
    {"tg", "tables/tg"},
    {"couette", "curves/couette"},
    {"couette_band", "tables/couette_band"},
};

std::string url_encoded(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '.' || c == '-' || c == '_' || c == ',') {
      out += static_cast<char>(c);
    } else {
      char buffer[4];
      std::snprintf(buffer, sizeof buffer, "%%%02X", c);
      out += buffer;
    }
  }
  return out;
}

// The cells of CSV text (quoted cells with "" escapes), one vector per line.
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(cell);
      cell.clear();
    } else if (c == '\n') {
      rows.back().push_back(cell);
      cell.clear();
      rows.emplace_back();
    } else {
      cell += c;
    }
  }
  if (!cell.empty() || !rows.back().empty()) rows.back().push_back(cell);
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

// Numbers shortened to 6 significant digits for reading; empty cells shown as "-".
std::string readable(const std::string& cell) {
  if (cell.empty()) return "-";
  char* end = nullptr;
  const double value = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size()) return cell;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

void print_aligned(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width;
  std::vector<std::vector<std::string>> cells;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::vector<std::string> line;
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      line.push_back(r == 0 ? rows[r][c] : readable(rows[r][c]));
      if (width.size() <= c) width.push_back(0);
      width[c] = std::max(width[c], line.back().size());
    }
    cells.push_back(std::move(line));
  }
  for (const auto& line : cells) {
    std::string text;
    for (std::size_t c = 0; c < line.size(); ++c) {
      text += (c ? "  " : "") + std::string(width[c] - line[c].size(), ' ') + line[c];
    }
    std::printf("%s\n", text.c_str());
  }
}

}  // namespace

// shearflow table KIND --server URL [--ca-cert FILE] [--csv] [--KEY VALUE ...]: every
// --KEY VALUE but --server and --ca-cert goes into the query (spec keys such as --phi, --b_n, --u,
// --omega, and route options such as --vary, --threshold, --t_s).
int table_command(int argc, char** argv) {
  std::string kind, server_url, ca_cert_file, query;
  bool csv = false;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--csv") {
      csv = true;
    } else if (flag.starts_with("--") && flag.size() > 2) {
      if (i + 1 >= argc) throw std::invalid_argument("flag " + flag + " needs a value");
      const std::string value = argv[++i];
      if (flag == "--server") {
        server_url = value;
      } else if (flag == "--ca-cert") {
        ca_cert_file = value;
      } else {
        query +=
            (query.empty() ? "" : "&") + url_encoded(flag.substr(2)) + "=" + url_encoded(value);
      }
    } else if (kind.empty() && !flag.starts_with("-")) {
      kind = flag;
    } else {
      throw std::invalid_argument("unknown argument '" + flag + "'");
    }
  }
  if (!kTables.contains(kind)) {
    throw std::invalid_argument(
        "table: the first argument must be one of tl, tl_phi, tl_bn, "
        "stress, delta_t, ts, couette, couette_band (got '" +
        kind + "')");
  }
  if (server_url.empty()) {
    if (const char* url = std::getenv("SHEARFLOW_SERVER")) server_url = url;
  }
  if (server_url.empty())
    throw std::invalid_argument("--server URL is required (or set SHEARFLOW_SERVER)");

  net::HttpClient client(server_url, "", ca_cert_file);
  const std::string path =
      "/api/v1/" + kTables.at(kind) + "?" + query + (query.empty() ? "" : "&") + "format=csv";
  const net::HttpResponse response = client.get(path);
  if (!response.ok()) {
    std::fprintf(stderr, "shearflow table %s: HTTP %d: %s\n", kind.c_str(), response.status,
                 net::error_message(response).c_str());
    return 1;
  }
  if (csv) {
    std::fputs(response.body.c_str(), stdout);
  } else {
    print_aligned(parse_csv(response.body));
  }
  return 0;
}

}  // namespace shearflow::cli
