#pragma once

#include <span>
#include <string_view>

namespace shearflow {

// One numbered schema migration, embedded from schema/NNNN_name.sql at build time.
struct Migration {
  int version;            // NNNN: 1, 2, 3, ... with no gaps
  std::string_view name;  // file name, for messages
  std::string_view sql;   // statements applied in one transaction
};

// Every migration in schema/, in version order.
std::span<const Migration> embedded_migrations();

}  // namespace shearflow
