#include "routes/routes.hpp"
#include "store.hpp"

namespace shearflow {

using nlohmann::json;

// Every point (of one sweep) matching the spec keys given; the CSV adds a column per key.
Answer points_route(Store& store, const PointQuery& query) {
  std::optional<std::string> sweep;
  if (query.options.contains("sweep")) sweep = query.options.at("sweep");
  const auto points = store.read([&](SqliteDatabase& db) { return read_points(db, sweep); });
  Answer answer;
  answer.body["points"] = json::array();
  answer.table = Table({"key", "seeds", "completed", "in_progress"});
  std::vector<std::string> spec_keys;
  for (const auto& item : query.values.items()) {
    spec_keys.push_back(item.key());
    answer.table.add_column(item.key());
  }
  for (const auto& point : points) {
    if (!point_matches(point.spec, query.given, {})) continue;
    const json entry = {{"key", point.key},
                        {"spec", point.spec},
                        {"seeds", point.jobs},
                        {"completed", point.completed},
                        {"in_progress", point.in_progress}};
    json row = entry;
    for (const auto& key : spec_keys) row[key] = point.spec.value(key, json(nullptr));
    answer.table.add_row(row);
    answer.body["points"].push_back(entry);
  }
  return answer;
}

}  // namespace shearflow
