# Writes OUTPUT: a C++ file holding every schema/NNNN_name.sql as a raw string.
# Run at build time (cmake -P) so that editing a .sql file rebuilds the server.
file(GLOB sql_files "${SCHEMA_DIR}/[0-9][0-9][0-9][0-9]_*.sql")
list(SORT sql_files)
set(entries "")
foreach(sql_file IN LISTS sql_files)
  get_filename_component(file_name "${sql_file}" NAME)
  string(SUBSTRING "${file_name}" 0 4 version_text)
  math(EXPR version "${version_text}")
  file(READ "${sql_file}" sql)
  string(FIND "${sql}" ")shearflow_sql\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${file_name} contains the raw-string delimiter )shearflow_sql\"")
  endif()
  string(APPEND entries
    "    {${version}, \"${file_name}\", R\"shearflow_sql(${sql})shearflow_sql\"},\n")
endforeach()
set(content "// Generated from schema/*.sql by schema/embed_migrations.cmake; do not edit.
#include \"migrations.hpp\"

namespace shearflow {

std::span<const Migration> embedded_migrations() {
  static const Migration migrations[] = {
${entries}  };
  return migrations;
}

}  // namespace shearflow
")
file(WRITE "${OUTPUT}" "${content}")
